// process_start(): the kernel's start time of the process (/proc/self/stat, in clock ticks
// since boot), carried onto the steady clock the first time it is asked for.
#include "app/process_clock.h"

#include <time.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <string>

namespace surf4::app {
namespace {

// Seconds from the process's start (exec) to now, from /proc/self/stat's field 22 and the
// boot-time clock it counts on; 0 when either cannot be read or the figure is implausible.
double seconds_since_exec() {
  std::ifstream in("/proc/self/stat");
  std::string stat;
  std::getline(in, stat);
  const std::size_t close = stat.rfind(')');  // the command name may hold spaces
  if (close == std::string::npos) return 0;
  std::istringstream rest(stat.substr(close + 2));
  std::string field;
  // Fields 3 .. 21, then 22 (starttime).
  for (int i = 3; i <= 21 && rest >> field; ++i) {
  }
  unsigned long long start_ticks = 0;
  if (!(rest >> start_ticks)) return 0;
  const long hz = sysconf(_SC_CLK_TCK);
  timespec now{};
  if (hz <= 0 || clock_gettime(CLOCK_BOOTTIME, &now) != 0) return 0;
  const double s = static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec) -
                   static_cast<double>(start_ticks) / static_cast<double>(hz);
  return s > 0 && s < 60 ? s : 0;
}

}  // namespace

// Read on first use, not during static initialisation (where reading /proc cost every command's
// start, --version's included): the kernel's record of the exec does not change, so the start
// comes out the same whenever it is carried over.
std::chrono::steady_clock::time_point process_start() {
  static const std::chrono::steady_clock::time_point start =
      std::chrono::steady_clock::now() -
      std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(seconds_since_exec()));
  return start;
}

}  // namespace surf4::app
