// SignalCleanup: a fixed table of paths the handler walks with async-signal-safe calls only
// (unlink, rmdir, kill, sigaction, raise), removing the AtomicFile temporaries too. Slots are
// published with release stores so that a handler running on another thread sees complete paths.
#include "core/os/signal_cleanup.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstring>
#include <memory>
#include <stdexcept>

#include "core/os/atomic_file.h"

namespace surf4 {
namespace {

enum SlotKind : int { kEmpty = 0, kFile = 1, kFolder = 2 };

constexpr int kSignals[] = {SIGINT, SIGTERM, SIGHUP};

struct Table {
  std::size_t capacity = 0, max_path = 0;
  std::unique_ptr<char[]> paths;               // capacity × (max_path + 1)
  std::unique_ptr<std::atomic<int>[]> kinds;   // SlotKind per slot
  std::atomic<std::size_t> used{0};
  std::atomic<pid_t> child{0};
  struct sigaction previous[3];
  struct sigaction previous_pipe;
};

std::atomic<Table*> g_table{nullptr};

void remove_kind(Table* t, int kind) {
  const std::size_t used = t->used.load(std::memory_order_acquire);
  for (std::size_t i = used; i-- > 0;) {
    if (t->kinds[i].load(std::memory_order_acquire) != kind) continue;
    const char* p = t->paths.get() + i * (t->max_path + 1);
    if (kind == kFile)
      unlink(p);
    else
      rmdir(p);
  }
}

extern "C" void on_signal(int sig) {
  Table* t = g_table.exchange(nullptr);
  if (t) {
    if (const pid_t c = t->child.load()) kill(c, SIGKILL);
    remove_kind(t, kFile);
  }
  // The temporaries of the AtomicFiles in flight, before the folders made for them.
  remove_atomic_temporaries();
  if (t) remove_kind(t, kFolder);
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  sigaction(sig, &dfl, nullptr);
  raise(sig);
}

Table& table() {
  Table* t = g_table.load();
  if (!t) throw std::logic_error("SignalCleanup: no live instance");
  return *t;
}

int add(int kind, const std::string& path) {
  Table& t = table();
  if (path.size() > t.max_path) throw std::length_error("SignalCleanup: path too long: " + path);
  const std::size_t i = t.used.load(std::memory_order_relaxed);
  if (i >= t.capacity) throw std::length_error("SignalCleanup: more paths than reserved");
  char* dst = t.paths.get() + i * (t.max_path + 1);
  std::memcpy(dst, path.c_str(), path.size() + 1);
  t.kinds[i].store(kind, std::memory_order_release);
  t.used.store(i + 1, std::memory_order_release);
  return static_cast<int>(i);
}

}  // namespace

SignalCleanup::SignalCleanup(std::size_t capacity, std::size_t max_path) {
  auto t = std::make_unique<Table>();
  t->capacity = capacity;
  t->max_path = max_path;
  t->paths = std::make_unique<char[]>(capacity * (max_path + 1));
  t->kinds = std::make_unique<std::atomic<int>[]>(capacity);
  for (std::size_t i = 0; i < capacity; ++i) t->kinds[i].store(kEmpty);
  Table* expected = nullptr;
  Table* raw = t.get();
  if (!g_table.compare_exchange_strong(expected, raw)) throw std::logic_error("SignalCleanup: one at a time");
  static_cast<void>(t.release());  // g_table owns it now
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  for (int s : kSignals) sigaddset(&sa.sa_mask, s);
  for (int k = 0; k < 3; ++k) sigaction(kSignals[k], &sa, &raw->previous[k]);
  struct sigaction ign {};
  ign.sa_handler = SIG_IGN;
  sigemptyset(&ign.sa_mask);
  sigaction(SIGPIPE, &ign, &raw->previous_pipe);
}

SignalCleanup::~SignalCleanup() {
  // Block the signals while the table goes, so that none lands between the two steps.
  sigset_t block, old;
  sigemptyset(&block);
  for (int s : kSignals) sigaddset(&block, s);
  pthread_sigmask(SIG_BLOCK, &block, &old);
  Table* t = g_table.exchange(nullptr);
  if (t) {
    for (int k = 0; k < 3; ++k) sigaction(kSignals[k], &t->previous[k], nullptr);
    sigaction(SIGPIPE, &t->previous_pipe, nullptr);
  }
  pthread_sigmask(SIG_SETMASK, &old, nullptr);
  delete t;
}

int SignalCleanup::add_file(const std::string& path) { return add(kFile, path); }
int SignalCleanup::add_folder(const std::string& path) { return add(kFolder, path); }

void SignalCleanup::forget(int slot) {
  Table& t = table();
  if (slot >= 0 && static_cast<std::size_t>(slot) < t.used.load()) t.kinds[slot].store(kEmpty, std::memory_order_release);
}

void SignalCleanup::forget_all() {
  Table& t = table();
  for (std::size_t i = 0; i < t.used.load(); ++i) t.kinds[i].store(kEmpty, std::memory_order_release);
}

void SignalCleanup::set_child(pid_t pid) { table().child.store(pid); }

}  // namespace surf4
