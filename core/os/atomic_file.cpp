// AtomicFile: checked writes to a temporary, fsync, rename. Live temporaries sit in a
// lock-free list that a signal handler can walk with unlink() alone; its nodes are reused and
// never freed, so the handler never meets freed memory.
#include "core/os/atomic_file.h"

#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>

namespace surf4 {
namespace {

// --- the list of live temporaries -------------------------------------------------------------

enum NodeState : int { kFree = 0, kClaimed = 1, kLive = 2 };

struct Node {
  std::atomic<int> state{kFree};
  std::size_t capacity = 0;
  char* path = nullptr;  // capacity + 1 bytes
  Node* next = nullptr;
};

std::atomic<Node*> g_nodes{nullptr};
// Threads inside commit_all's renames. A handler on another thread waits for them, so that a
// group of files lands whole or not at all.
std::atomic<int> g_committing{0};
// Set by the signal handler before it walks the list: other threads go on running while it
// does, and a temporary they create after the walk would stay. A creator counts itself in
// g_creating, then checks g_dying before it creates and again after it publishes; the handler
// waits for g_creating to drop to 0 after its walk. All sequentially consistent, so either the
// handler's walk sees a new file or its creator sees g_dying and removes the file itself, and
// nothing is left when the handler goes on to remove the folders (SignalCleanup).
std::atomic<int> g_dying{0};
std::atomic<int> g_creating{0};

// A node holding `path`, not yet live (the file does not exist yet: a signal must not remove
// a file of that name, which may be another process's).
Node* claim_node(const std::string& path) {
  for (Node* n = g_nodes.load(std::memory_order_acquire); n; n = n->next) {
    int expected = kFree;
    if (n->capacity >= path.size() && n->state.compare_exchange_strong(expected, kClaimed, std::memory_order_acq_rel)) {
      std::memcpy(n->path, path.c_str(), path.size() + 1);
      return n;
    }
  }
  Node* n = new Node;
  n->capacity = std::max<std::size_t>(path.size(), 255);
  n->path = new char[n->capacity + 1];
  std::memcpy(n->path, path.c_str(), path.size() + 1);
  n->state.store(kClaimed, std::memory_order_relaxed);
  n->next = g_nodes.load(std::memory_order_relaxed);
  while (!g_nodes.compare_exchange_weak(n->next, n, std::memory_order_release, std::memory_order_relaxed)) {
  }
  return n;
}

constexpr int kSignals[] = {SIGINT, SIGTERM, SIGHUP};

extern "C" void atomic_file_on_signal(int sig) {
  remove_atomic_temporaries();
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  sigaction(sig, &dfl, nullptr);
  raise(sig);  // delivered when the handler returns: the process ends as the signal says
}

// Installs atomic_file_on_signal for each signal whose action is still the default. A signal
// the process ignores (nohup, a background job's SIGINT) stays ignored, and a SignalCleanup's
// handler, which removes these temporaries too, stays in place.
void ensure_handlers() {
  for (int s : kSignals) {
    struct sigaction cur {};
    if (sigaction(s, nullptr, &cur) != 0) continue;
    if ((cur.sa_flags & SA_SIGINFO) || cur.sa_handler != SIG_DFL) continue;
    struct sigaction sa {};
    sa.sa_handler = atomic_file_on_signal;
    sigemptyset(&sa.sa_mask);
    for (int t : kSignals) sigaddset(&sa.sa_mask, t);
    sigaction(s, &sa, nullptr);
  }
}

std::string why_errno(int err) { return std::strerror(err); }

std::string folder_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

// Best effort: makes the rename itself durable. A failure here loses nothing already written.
void sync_folder(const std::string& folder) {
  const int fd = ::open(folder.empty() ? "." : folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

void remove_atomic_temporaries() noexcept {
  g_dying.store(1);
  struct timespec ms {0, 1000000};
  while (g_committing.load() > 0) nanosleep(&ms, nullptr);
  for (Node* n = g_nodes.load(); n; n = n->next)
    if (n->state.load() == kLive) ::unlink(n->path);
  while (g_creating.load() > 0) nanosleep(&ms, nullptr);
}

std::string resolve_output_target(const std::string& path) {
  std::string p = path;
  for (int hops = 0; hops < 40; ++hops) {
    struct stat st {};
    if (::lstat(p.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return p;
    char buf[PATH_MAX];
    const ssize_t n = ::readlink(p.c_str(), buf, sizeof buf - 1);
    if (n < 0) return p;
    const std::string link(buf, static_cast<std::size_t>(n));
    if (!link.empty() && link.front() == '/') p = link;
    else p = folder_of(p).append(link);
  }
  throw OutputFileError("cannot write '" + path + "': " + why_errno(ELOOP));
}

AtomicFile::AtomicFile(const std::string& path) : path_(path) {
  target_ = resolve_output_target(path);
  const std::string folder = folder_of(target_);
  std::string base = target_.substr(folder.size());
  if (base.empty() || base == "." || base == "..") throw OutputFileError("cannot write '" + path + "': not a file name");
  struct stat st {};
  const bool exists = ::stat(target_.c_str(), &st) == 0;
  if (exists && S_ISDIR(st.st_mode)) throw OutputFileError("cannot write '" + path + "': it is a directory");
  // Renaming over a device, a FIFO or a socket would replace it with a plain file.
  if (exists && !S_ISREG(st.st_mode)) throw OutputFileError("cannot write '" + path + "': it exists and is not a regular file");
  // Room for the suffix within NAME_MAX (255).
  if (base.size() > 200) base.resize(200);
  static std::atomic<unsigned> counter{0};
  ensure_handlers();
  for (int attempt = 0; attempt < 100; ++attempt) {
    temp_ = folder;
    temp_ += '.';
    temp_ += base;
    temp_ += ".tmp";
    temp_ += std::to_string(::getpid());
    temp_ += '-';
    temp_ += std::to_string(counter.fetch_add(1));
    Node* node = claim_node(temp_);
    // Held off in this thread between creating the file and making it visible to the handler.
    sigset_t block, old;
    sigemptyset(&block);
    for (int s : kSignals) sigaddset(&block, s);
    pthread_sigmask(SIG_BLOCK, &block, &old);
    g_creating.fetch_add(1);
    // A handler is ending the process (on another thread): create nothing, and wait for the
    // end, which its thread raises.
    auto wait_for_the_end = [] {
      g_creating.fetch_sub(1);
      for (;;) ::pause();
    };
    if (g_dying.load()) wait_for_the_end();
    // 0666: the umask decides the mode, as for any file the user creates.
    fd_ = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    const int err = errno;
    if (fd_ >= 0) node->state.store(kLive);
    if (fd_ >= 0 && g_dying.load()) {
      ::unlink(temp_.c_str());  // the handler's walk may have missed it
      wait_for_the_end();
    }
    g_creating.fetch_sub(1);
    pthread_sigmask(SIG_SETMASK, &old, nullptr);
    if (fd_ >= 0) {
      slot_ = node;
      // A replaced file keeps its permissions.
      if (exists) (void)::fchmod(fd_, st.st_mode & 07777);
      return;
    }
    node->state.store(kFree, std::memory_order_release);
    if (err != EEXIST) throw OutputFileError("cannot write '" + path + "': " + why_errno(err));
  }
  throw OutputFileError("cannot write '" + path + "': no free temporary name in '" + (folder.empty() ? "." : folder) + "'");
}

AtomicFile::~AtomicFile() {
  if (!committed_) discard();
}

void AtomicFile::fail(const std::string& why) {
  discard();
  throw OutputFileError("cannot write '" + path_ + "': " + why);
}

void AtomicFile::write(const void* data, std::size_t bytes) {
  if (fd_ < 0) fail("the file is already closed");
  const char* p = static_cast<const char*>(data);
  while (bytes > 0) {
    const ssize_t n = ::write(fd_, p, bytes);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail(why_errno(n < 0 ? errno : ENOSPC));
    p += n;
    bytes -= static_cast<std::size_t>(n);
  }
}

void AtomicFile::close() {
  if (fd_ < 0) {
    if (!slot_) fail("the file was discarded");
    return;
  }
  const int fd = fd_;
  fd_ = -1;
  // fsync reports the write-back errors a write() cannot (NFS, a full thin volume); close too.
  if (::fsync(fd) != 0 && errno != EINVAL) {
    const int err = errno;
    ::close(fd);
    fail(why_errno(err));
  }
  if (::close(fd) != 0 && errno != EINTR) fail(why_errno(errno));
}

void AtomicFile::commit() {
  if (committed_) return;
  close();
  if (::rename(temp_.c_str(), target_.c_str()) != 0) fail(why_errno(errno));
  committed_ = true;
  static_cast<Node*>(slot_)->state.store(kFree, std::memory_order_release);
  slot_ = nullptr;
  sync_folder(folder_of(target_));
}

void AtomicFile::discard() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (slot_) {
    ::unlink(temp_.c_str());
    static_cast<Node*>(slot_)->state.store(kFree, std::memory_order_release);
    slot_ = nullptr;
  }
}

void commit_all(const std::vector<AtomicFile*>& files) {
  for (AtomicFile* f : files) f->close();  // the slow part, before signals are held off
  sigset_t block, old;
  sigemptyset(&block);
  for (int s : kSignals) sigaddset(&block, s);
  // Held off in this thread; a handler that runs on another one waits for g_committing.
  pthread_sigmask(SIG_BLOCK, &block, &old);
  g_committing.fetch_add(1, std::memory_order_acq_rel);
  try {
    for (AtomicFile* f : files) f->commit();
  } catch (...) {
    for (AtomicFile* f : files) f->discard();
    g_committing.fetch_sub(1, std::memory_order_acq_rel);
    pthread_sigmask(SIG_SETMASK, &old, nullptr);
    throw;
  }
  g_committing.fetch_sub(1, std::memory_order_acq_rel);
  pthread_sigmask(SIG_SETMASK, &old, nullptr);
}

void write_file_atomically(const std::string& path, std::string_view bytes) {
  AtomicFile f(path);
  f.write(bytes);
  f.commit();
}

}  // namespace surf4
