// The one way surf4 writes an output file: into a unique temporary beside the target, every
// write and the close checked, fsync'ed, then renamed over the target. An existing file is
// replaced only by a complete new one, a failure leaves the old one as it was, and SIGINT,
// SIGTERM or SIGHUP remove the temporaries of every AtomicFile alive (whether or not a
// SignalCleanup is installed).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "core/util/error.h"

namespace surf4 {

// The machine failed to write an output (disk full, I/O error, a folder that went away):
// what() names the file and says why (strerror). A System error: exit status 1.
class OutputFileError : public Error {
 public:
  explicit OutputFileError(const std::string& what) : Error(ErrorCategory::System, what) {}
};

class AtomicFile {
 public:
  // Creates the temporary (O_EXCL, named ".<name>.tmp<pid>-<n>") in the folder of the file
  // that `path` finally names: a symlink at `path` is followed, so it stays a symlink to the
  // new file. Refuses a target that exists and is not a regular file. Throws OutputFileError.
  explicit AtomicFile(const std::string& path);
  ~AtomicFile();  // discard() unless committed
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  // Each throws OutputFileError (and removes the temporary) on failure.
  void write(const void* data, std::size_t bytes);
  void write(std::string_view text) { write(text.data(), text.size()); }
  // Fsyncs and closes the temporary without renaming it: a file that waits for others (the
  // frames of a sequence) holds no descriptor.
  void close();
  // close(), then renames the temporary over the target.
  void commit();
  // Removes the temporary; the target is untouched.
  void discard() noexcept;

  const std::string& path() const { return path_; }        // as given (for messages)
  const std::string& target() const { return target_; }    // the file replaced on commit
  const std::string& temp_path() const { return temp_; }   // for a child that writes it by name

 private:
  [[noreturn]] void fail(const std::string& why);  // discard(), then throw for this file

  std::string path_, target_, temp_;
  int fd_ = -1;
  void* slot_ = nullptr;  // this temporary's entry in the signal handler's list
  bool committed_ = false;
};

// Commits every file, with SIGINT, SIGTERM and SIGHUP held off while the renames run, so that
// a signal finds either none of the new files in place or all of them (it then ends the
// process, after the renames). On an error the files not yet renamed are discarded.
void commit_all(const std::vector<AtomicFile*>& files);

// One call for a whole file held in memory.
void write_file_atomically(const std::string& path, std::string_view bytes);

// The file a write to `path` replaces: symlinks at `path` followed (to a target that may not
// exist yet). Throws OutputFileError for a symlink loop.
std::string resolve_output_target(const std::string& path);

// Async-signal-safe, for a handler that then ends the process: unlinks the temporary of every
// live AtomicFile, and makes any AtomicFile created from now on (on another thread) remove its
// own. SignalCleanup's handler calls it; AtomicFile's own handler (installed where a signal's
// action is the default) too.
void remove_atomic_temporaries() noexcept;

}  // namespace surf4
