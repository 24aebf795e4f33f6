// The block cache behind BulkAllocator: freed blocks are kept (up to a bound) and handed
// back for requests they can hold, so repeated sampling in one process (benchmarks,
// animations, the profiler) reuses memory whose pages are already mapped.
#include "core/geom/bulk_allocator.h"

#include <mutex>
#include <new>
#include <vector>

namespace surf4 {
namespace {

constexpr std::size_t kHugePage = std::size_t{2} << 20;
constexpr std::size_t kMaxCachedBytes = std::size_t{1} << 30;
constexpr std::size_t kMaxCachedBlocks = 8;

struct Block {
  void* p;
  std::size_t bytes;  // rounded capacity
};

struct Cache {
  std::mutex mutex;
  std::vector<Block> blocks;
  std::size_t bytes = 0;
};

// Never destroyed: a PointSet in static storage (a test's or a program's cache of samples) is
// freed by its destructor at exit, which may run after this cache's would have (the cache is
// made by the first allocation, after such a static). A destroyed cache then freed its blocks
// twice ("double free or corruption" at exit). What it holds at exit the process releases.
Cache& cache() {
  static Cache* c = new Cache;
  return *c;
}

std::size_t rounded(std::size_t bytes) { return (bytes + kHugePage - 1) / kHugePage * kHugePage; }

}  // namespace

void* bulk_block_allocate(std::size_t bytes) {
  const std::size_t need = rounded(bytes);
  {
    Cache& c = cache();
    std::lock_guard lock(c.mutex);
    // The smallest cached block that holds the request without wasting more than half.
    std::size_t best = c.blocks.size();
    for (std::size_t i = 0; i < c.blocks.size(); ++i)
      if (c.blocks[i].bytes >= need && c.blocks[i].bytes <= 2 * need &&
          (best == c.blocks.size() || c.blocks[i].bytes < c.blocks[best].bytes))
        best = i;
    if (best != c.blocks.size()) {
      void* p = c.blocks[best].p;
      c.bytes -= c.blocks[best].bytes;
      c.blocks.erase(c.blocks.begin() + static_cast<std::ptrdiff_t>(best));
      return p;
    }
  }
  void* p = std::aligned_alloc(kHugePage, need);
  if (!p) throw std::bad_alloc();
  madvise(p, need, MADV_HUGEPAGE);  // advisory: ignored where unsupported
  return p;
}

void bulk_block_free(void* p, std::size_t bytes) noexcept {
  if (!p) return;
  const std::size_t have = rounded(bytes);
  Cache& c = cache();
  std::lock_guard lock(c.mutex);
  if (have <= kMaxCachedBytes) {
    while (!c.blocks.empty() && (c.blocks.size() >= kMaxCachedBlocks || c.bytes + have > kMaxCachedBytes)) {
      std::free(c.blocks.front().p);  // oldest first
      c.bytes -= c.blocks.front().bytes;
      c.blocks.erase(c.blocks.begin());
    }
    c.blocks.push_back({p, have});
    c.bytes += have;
    return;
  }
  std::free(p);
}

void bulk_block_release_cache() noexcept {
  Cache& c = cache();
  std::lock_guard lock(c.mutex);
  for (Block& b : c.blocks) std::free(b.p);
  c.blocks.clear();
  c.bytes = 0;
}

}  // namespace surf4
