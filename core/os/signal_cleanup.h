// Ctrl-C without half-written output: while a SignalCleanup lives, SIGINT, SIGTERM and SIGHUP
// kill a registered child, remove the files registered with it and every AtomicFile's
// temporary (core/os/atomic_file.h), then the folders registered with it, and end the process
// with the signal's own default action (so a calling shell sees the interrupt).
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <string>

namespace surf4 {

// One at a time (the handlers are process-wide). Registration is not thread-safe: call it from
// one thread (the one that writes the output). SIGPIPE is ignored meanwhile, so a child that
// dies while we write to its pipe gives an error, not a silent death that removes nothing.
class SignalCleanup {
 public:
  // Room for `capacity` registered paths of at most `max_path` bytes each, allocated here
  // because a signal handler cannot allocate.
  SignalCleanup(std::size_t capacity, std::size_t max_path);
  ~SignalCleanup();  // restores the previous handlers; removes nothing
  SignalCleanup(const SignalCleanup&) = delete;
  SignalCleanup& operator=(const SignalCleanup&) = delete;

  // Returns a slot for forget(). Files are unlinked first, then folders removed (if empty),
  // latest registered first. Throws std::length_error past capacity or max_path.
  int add_file(const std::string& path);
  int add_folder(const std::string& path);
  void forget(int slot);
  void forget_all();
  // A child process to SIGKILL on a signal (0: none).
  void set_child(pid_t pid);
};

}  // namespace surf4
