// How many worker threads a request may start: 0 means all cores, and a larger request than
// any machine can use is cut to a bound (a task arena of ten million threads crashes oneTBB).
// Results never depend on the thread count, so clamping changes only the speed.
#pragma once

#include <algorithm>
#include <thread>

namespace surf4 {

// The most threads any stage starts: four per hardware thread, at least 64.
inline int max_thread_count() {
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  return static_cast<int>(std::max(64u, std::min(4u * hw, 4096u)));
}

// `requested` (0 = automatic, kept as 0; negative counts as 0) within [0, max_thread_count()].
inline int clamp_thread_count(long long requested) {
  if (requested <= 0) return 0;
  return static_cast<int>(std::min<long long>(requested, max_thread_count()));
}

}  // namespace surf4
