// BackgroundOnce: a library's load started on a thread of its own while the caller works on, for
// the loaders that preload one (core/io/oiio_module.h, core/boundary/detail/embree_api.h).
#pragma once

#include <mutex>
#include <system_error>
#include <thread>

#include "core/util/thread_count.h"

namespace surf4 {

class BackgroundOnce {
 public:
  BackgroundOnce() = default;
  BackgroundOnce(const BackgroundOnce&) = delete;
  BackgroundOnce& operator=(const BackgroundOnce&) = delete;
  // Joins the thread at exit (a dlopen cut short by exit could crash in the middle of another
  // library's static initialisers).
  ~BackgroundOnce() {
    if (thread_.joinable()) thread_.join();
  }

  // The first call runs std::call_once(once, load) on a new thread, after oneTBB's workers are
  // started (start_thread_runtime says why); later calls do nothing. Whoever calls
  // std::call_once(once, ...) first, this thread or a real use, loads; the other waits for it.
  // An exception from `load` (out of memory, say) leaves `once` unset, so that the first real
  // use loads, or reports; without a thread the library loads on first use instead.
  template <typename Load>
  void start(std::once_flag& once, Load load) {
    std::call_once(started_, [&] {
      start_thread_runtime();
      try {
        thread_ = std::thread([&once, load] {
          try {
            std::call_once(once, load);
          } catch (...) {
          }
        });
      } catch (const std::system_error&) {
      }
    });
  }

 private:
  std::once_flag started_;
  std::thread thread_;
};

}  // namespace surf4
