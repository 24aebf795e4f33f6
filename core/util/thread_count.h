// How many worker threads a request may start: 0 means all cores, and a request for more
// than the process may run on is cut to that (oneTBB would not start more workers anyway,
// warns when asked to, and a task arena of ten million threads crashes it). Results never
// depend on the thread count, so clamping changes only what --stats reports, truthfully.
#pragma once

#include <tbb/info.h>

#include <algorithm>

namespace surf4 {

// The cores this process may run on (its CPU affinity mask).
inline int max_thread_count() { return std::max(1, static_cast<int>(tbb::info::default_concurrency())); }

// `requested` (0 = automatic, kept as 0; negative counts as 0) within [0, max_thread_count()].
inline int clamp_thread_count(long long requested) {
  if (requested <= 0) return 0;
  return static_cast<int>(std::min<long long>(requested, max_thread_count()));
}

}  // namespace surf4
