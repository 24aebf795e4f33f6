// The one stopwatch: every ms_* figure surf4 reports (--stats, profiles, benches) is wall time
// in milliseconds on the steady clock, so that figures from different stages add up.
#pragma once

#include <chrono>

namespace surf4 {

// Milliseconds of the steady clock since `t0`.
inline double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace surf4
