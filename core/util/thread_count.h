// How many worker threads a request may start: 0 means all cores, and a request for more
// than the process may run on is cut to that (oneTBB would not start more workers anyway,
// warns when asked to, and a task arena of ten million threads crashes it). Results never
// depend on the thread count, so clamping changes only what --stats reports, truthfully.
#pragma once

#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>

namespace surf4 {

// The cores this process may run on (its CPU affinity mask).
inline int max_thread_count() { return std::max(1, static_cast<int>(tbb::info::default_concurrency())); }

// `requested` (0 = automatic, kept as 0; negative counts as 0) within [0, max_thread_count()].
inline int clamp_thread_count(long long requested) {
  if (requested <= 0) return 0;
  return static_cast<int>(std::min<long long>(requested, max_thread_count()));
}

// Starts oneTBB's runtime and all its worker threads now, once. A library loading on another
// thread (core/io/oiio_module.h) holds the dynamic loader's locks while it maps and relocates
// its libraries, and both dlopen (oneTBB's first arena loads libtbbmalloc) and pthread_create
// (which allocates the new thread's TLS under one of those locks) wait for them: a parallel
// stage that started its first workers during the load stalled for most of it (about 0.3 to
// 1.3 s here). Whoever starts such a load calls this first.
inline void start_thread_runtime() {
  static const bool started = [] {
    const int n = max_thread_count();
    tbb::task_arena arena(n);
    // Every worker joins one task each, so that all of them exist when this returns (a worker
    // that fails to come within a second is left to come later).
    std::atomic<int> joined{0};
    arena.execute([&] {
      tbb::parallel_for(
          0, n, [&](int) {
            ++joined;
            const auto t0 = std::chrono::steady_clock::now();
            while (joined.load() < n && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(1)) std::this_thread::yield();
          },
          tbb::static_partitioner());
    });
    return true;
  }();
  (void)started;
}

}  // namespace surf4
