// The block store behind BulkAllocator, BigArray and the program's large operator new: blocks
// are whole 2 MB granules, mapped on transparent huge pages; a freed block is kept, merged with
// its free neighbours, and the next request is cut from the smallest free range that holds it.
// On the reference VM a fresh page costs far more than its computing (bench/RESULTS.md, "Fresh
// memory"): a one-shot render that maps new memory for each stage's arrays faults in about
// twice its peak; recycled ranges are faulted in once.
#include "core/geom/bulk_allocator.h"

#include <sys/mman.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>
#include <iterator>
#include <map>
#include <mutex>
#include <new>

namespace surf4 {
namespace {

constexpr std::size_t kHugePage = std::size_t{2} << 20;

std::size_t rounded(std::size_t bytes) { return (bytes + kHugePage - 1) / kHugePage * kHugePage; }

// bulk_new's blocks and their sizes: a fixed table under its own mutex, which allocates nothing
// (operator delete consults it, and may be called from inside the store, which holds its own
// mutex: a node of the store's map freed while it works may lie on a 2 MB boundary too).
struct Sized {
  struct Entry {
    std::uintptr_t at;
    std::size_t bytes;
  };
  std::mutex mutex;
  std::array<Entry, 1024> entries{};
  std::size_t count = 0;
};

Sized& sized() {
  static Sized* s = new Sized;
  return *s;
}

#ifndef SURF4_BULK_SANITIZED
// Free ranges beyond this many bytes go back to the system (largest first): a long-lived
// process (the viewer, Python) keeps no more than this mapped for reuse.
constexpr std::size_t kMaxFreeBytes = std::size_t{1} << 30;

struct Store {
  std::mutex mutex;
  std::map<std::uintptr_t, std::size_t> free;  // address -> bytes; no two adjacent
  std::size_t free_bytes = 0;
};

// Never destroyed: a PointSet in static storage (a test's or a program's cache of samples) is
// freed by its destructor at exit, which may run after this store's would have (the store is
// made by the first allocation, after such a static). What it holds at exit the process releases.
Store& store() {
  static Store* s = new Store;
  return *s;
}

// `bytes` (a multiple of kHugePage) of fresh memory at a 2 MB boundary.
void* map_fresh(std::size_t bytes) {
  void* raw = mmap(nullptr, bytes + kHugePage, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (raw == MAP_FAILED) throw std::bad_alloc();
  const auto a = reinterpret_cast<std::uintptr_t>(raw);
  const std::uintptr_t at = (a + kHugePage - 1) / kHugePage * kHugePage, end = a + bytes + kHugePage;
  if (at > a) munmap(raw, at - a);
  if (end > at + bytes) munmap(reinterpret_cast<void*>(at + bytes), end - (at + bytes));
  madvise(reinterpret_cast<void*>(at), bytes, MADV_HUGEPAGE);  // advisory: ignored where unsupported
  return reinterpret_cast<void*>(at);
}

// Returns the free ranges to the system, largest first, until at most `keep` bytes are free.
void trim(Store& s, std::size_t keep) {
  while (s.free_bytes > keep && !s.free.empty()) {
    auto largest = s.free.begin();
    for (auto it = s.free.begin(); it != s.free.end(); ++it)
      if (it->second > largest->second) largest = it;
    munmap(reinterpret_cast<void*>(largest->first), largest->second);
    s.free_bytes -= largest->second;
    s.free.erase(largest);
  }
}

// Moves free ranges (their pages, faulted in already: no copy, no fault) into the front of the
// fresh block [at, at + need) that no free range could hold alone, largest first, 2 MB at a time
// where a range spans two mappings; what is left of the block stays fresh.
void gather_free(char* at, std::size_t need) {
  Store& s = store();
  std::lock_guard lock(s.mutex);
  std::size_t filled = 0;
  while (filled < need && !s.free.empty()) {
    auto largest = s.free.begin();
    for (auto it = s.free.begin(); it != s.free.end(); ++it)
      if (it->second > largest->second) largest = it;
    const std::uintptr_t from = largest->first;
    const std::size_t have = largest->second, take = std::min(have, need - filled);
    std::size_t moved = 0;
    if (mremap(reinterpret_cast<void*>(from), take, take, MREMAP_MAYMOVE | MREMAP_FIXED, at + filled) != MAP_FAILED) {
      moved = take;
    } else {
      for (; moved < take; moved += kHugePage)
        if (mremap(reinterpret_cast<void*>(from + moved), kHugePage, kHugePage, MREMAP_MAYMOVE | MREMAP_FIXED,
                   at + filled + moved) == MAP_FAILED)
          break;
    }
    s.free.erase(largest);
    s.free_bytes -= have;
    if (moved < have) s.free.emplace(from + moved, have - moved), s.free_bytes += have - moved;
    filled += moved;
    if (moved < take) break;  // (the system refused: the rest stays fresh)
  }
}
#endif

}  // namespace

void* bulk_block_allocate(std::size_t bytes) {
  const std::size_t need = rounded(bytes ? bytes : 1);
#ifdef SURF4_BULK_SANITIZED
  // The sanitizer sees every block as its own allocation.
  void* p = std::aligned_alloc(kHugePage, need);
  if (!p) throw std::bad_alloc();
  return p;
#else
  {
    Store& s = store();
    std::lock_guard lock(s.mutex);
    auto best = s.free.end();
    for (auto it = s.free.begin(); it != s.free.end(); ++it)
      if (it->second >= need && (best == s.free.end() || it->second < best->second)) best = it;
    if (best != s.free.end()) {
      const std::uintptr_t at = best->first;
      const std::size_t have = best->second;
      s.free.erase(best);
      s.free_bytes -= have;
      if (have > need) s.free.emplace(at + need, have - need), s.free_bytes += have - need;
      return reinterpret_cast<void*>(at);
    }
  }
  void* fresh = map_fresh(need);
  gather_free(static_cast<char*>(fresh), need);
  return fresh;
#endif
}

void bulk_block_free(void* p, std::size_t bytes) noexcept {
  if (!p) return;
#ifdef SURF4_BULK_SANITIZED
  (void)bytes;
  std::free(p);
#else
  std::uintptr_t at = reinterpret_cast<std::uintptr_t>(p);
  std::size_t size = rounded(bytes ? bytes : 1);
  Store& s = store();
  std::lock_guard lock(s.mutex);
  try {
    auto next = s.free.lower_bound(at);
    if (next != s.free.begin()) {
      auto prev = std::prev(next);
      if (prev->first + prev->second == at) at = prev->first, size += prev->second, s.free_bytes -= prev->second, s.free.erase(prev);
    }
    if (next != s.free.end() && at + size == next->first) size += next->second, s.free_bytes -= next->second, s.free.erase(next);
    s.free.emplace(at, size);
    s.free_bytes += size;
  } catch (...) {  // no memory for the map's node: the range goes back to the system
    munmap(reinterpret_cast<void*>(at), size);
    return;
  }
  trim(s, kMaxFreeBytes);
#endif
}

void bulk_block_release_cache() noexcept {
#ifndef SURF4_BULK_SANITIZED
  Store& s = store();
  std::lock_guard lock(s.mutex);
  trim(s, 0);
#endif
}

void* bulk_new(std::size_t bytes) {
  void* p = bulk_block_allocate(bytes);
  {
    Sized& t = sized();
    std::lock_guard lock(t.mutex);
    if (t.count < t.entries.size()) {
      t.entries[t.count++] = {reinterpret_cast<std::uintptr_t>(p), bytes};
      return p;
    }
  }
  // (More live blocks than the table holds: this one is malloc's, which free() releases.)
  bulk_block_free(p, bytes);
  if (void* q = std::aligned_alloc(kHugePage, rounded(bytes))) return q;
  throw std::bad_alloc();
}

bool bulk_delete(void* p) noexcept {
  if (!p || reinterpret_cast<std::uintptr_t>(p) % kHugePage != 0) return false;
  std::size_t bytes = 0;
  {
    Sized& t = sized();
    std::lock_guard lock(t.mutex);
    std::size_t k = 0;
    while (k < t.count && t.entries[k].at != reinterpret_cast<std::uintptr_t>(p)) ++k;
    if (k == t.count) return false;
    bytes = t.entries[k].bytes;
    t.entries[k] = t.entries[--t.count];
  }
  bulk_block_free(p, bytes);
  return true;
}

}  // namespace surf4
