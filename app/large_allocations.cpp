// The program's operator new: blocks of 2 MB or more come on transparent huge pages.
//
// The kernel gives a process huge pages only where it asks for them (THP mode `madvise`, the
// Debian default), and a fresh 4 KiB page costs a page fault each: on the reference VM 10-35 µs,
// 3-8 ms per MB, against 0.1-1.6 ms per MB on huge pages (bench/RESULTS.md, "Fresh memory").
// A one-shot render allocates tens of MB through std::vector (transfer values, boundary
// distances, images, PNG strips, the explorer's leaves), and those faults cost it more than
// their computing. The point set and the splat planes have their own huge-page allocators
// (core/geom/bulk_allocator.h, core/render/big_array.h); this covers everything else that
// the program's C++ code allocates. Those blocks come from the same block store, which reuses
// freed ranges (a freshly mapped page costs its fault; a reused one does not); operator delete
// returns a block there and anything else to free(). Not built with the sanitizers, whose own
// operator new checks every allocation.
#include <malloc.h>

#include <cstddef>
#include <cstdlib>
#include <new>

#include "core/geom/bulk_allocator.h"

namespace {

constexpr std::size_t kHugePage = std::size_t{2} << 20;

// Below 2 MB, malloc's own heaps, kept: glibc maps every request of 128 KiB or more (its
// threshold rises only after such a block is freed) freshly and unmaps it at free, so a PNG's
// strips, its zlib buffers and the file's bytes each faulted in new 4 KiB pages. With the
// threshold at 2 MB and no trimming below 64 MB, freed memory stays in the heaps for the next
// request.
[[maybe_unused]] const bool kMallocTuned = [] {
  mallopt(M_MMAP_THRESHOLD, static_cast<int>(kHugePage));
  mallopt(M_TRIM_THRESHOLD, 64 << 20);
  return true;
}();

void* allocate(std::size_t n) {
  if (n >= kHugePage) return surf4::bulk_new(n);  // (throws std::bad_alloc)
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}

void release(void* p) noexcept {
  if (!surf4::bulk_delete(p)) std::free(p);
}

}  // namespace

void* operator new(std::size_t n) { return allocate(n); }
void* operator new[](std::size_t n) { return allocate(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return allocate(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return allocate(n);
  } catch (...) {
    return nullptr;
  }
}
void operator delete(void* p) noexcept { release(p); }
void operator delete[](void* p) noexcept { release(p); }
void operator delete(void* p, std::size_t) noexcept { release(p); }
void operator delete[](void* p, std::size_t) noexcept { release(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { release(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { release(p); }
