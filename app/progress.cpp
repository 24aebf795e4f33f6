// ProgressBar: a single redrawn stderr line with percentage, stage and elapsed time.
#include "app/progress.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>

namespace surf4::app {

bool ProgressBar::enabled() { return isatty(STDERR_FILENO) != 0; }

ProgressBar::ProgressBar(std::string label)
    : label_(std::move(label)), active_(enabled()), start_(std::chrono::steady_clock::now()), last_(start_) {}

ProgressBar::~ProgressBar() { finish(); }

void ProgressBar::update(double fraction, const std::string& stage) {
  if (!active_) return;
  auto now = std::chrono::steady_clock::now();
  if (drawn_ && now - last_ < std::chrono::milliseconds(100) && fraction < 1.0) return;
  last_ = now;
  if (fraction < 0) fraction = 0;
  if (fraction > 1) fraction = 1;
  constexpr int kWidth = 30;
  int filled = static_cast<int>(std::lround(fraction * kWidth));
  std::string bar(static_cast<size_t>(filled), '#');
  bar.append(static_cast<size_t>(kWidth - filled), '.');
  double secs = std::chrono::duration<double>(now - start_).count();
  // \033[K: a shorter stage text leaves nothing of the longer one before it.
  std::fprintf(stderr, "\r%s [%s] %3d%% %-10s %6.1fs\033[K", label_.c_str(), bar.c_str(),
               static_cast<int>(std::lround(fraction * 100)), stage.c_str(), secs);
  std::fflush(stderr);
  drawn_ = true;
}

void ProgressBar::note(const std::string& line) {
  finish();
  std::fprintf(stderr, "%s\n", line.c_str());
  std::fflush(stderr);
}

void ProgressBar::finish() {
  if (active_ && drawn_) {
    std::fprintf(stderr, "\r\033[K");
    std::fflush(stderr);
  }
  drawn_ = false;
}

}  // namespace surf4::app
