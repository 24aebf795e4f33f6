// A progress bar on stderr, drawn only when stderr is a terminal (so logs and pipes stay
// clean), throttled to a few updates per second.
#pragma once

#include <chrono>
#include <string>

namespace surf4::app {

class ProgressBar {
 public:
  explicit ProgressBar(std::string label);
  ~ProgressBar();  // clears the line
  // fraction in [0,1]; stage is shown after the bar.
  void update(double fraction, const std::string& stage = "");
  void finish();
  // A message of its own line on stderr (a newline is added): the bar's line is cleared first
  // and redrawn by the next update, so that the two never share a line.
  void note(const std::string& line);
  static bool enabled();

 private:
  std::string label_;
  bool active_;
  std::chrono::steady_clock::time_point start_, last_;
  bool drawn_ = false;
};

}  // namespace surf4::app
