// The program's operator new: blocks of 2 MB or more come on transparent huge pages.
//
// The kernel gives a process huge pages only where it asks for them (THP mode `madvise`, the
// Debian default), and a fresh 4 KiB page costs a page fault each: on the reference VM 10-35 µs,
// 3-8 ms per MB, against 0.1-1.6 ms per MB on huge pages (bench/RESULTS.md, "Fresh memory").
// A one-shot render allocates tens of MB through std::vector (transfer values, boundary
// distances, images, PNG strips, the explorer's leaves), and those faults cost it more than
// their computing. The point set and the splat planes have their own huge-page allocators
// (core/geom/bulk_allocator.h, core/render/big_array.h); this covers everything else that
// the program's C++ code allocates. Memory stays malloc's (free() releases it), so any
// operator delete and the C library agree. Not built with the sanitizers, whose own operator
// new checks every allocation.
#include <sys/mman.h>

#include <cstddef>
#include <cstdlib>
#include <new>

namespace {

constexpr std::size_t kHugePage = std::size_t{2} << 20;

void* allocate(std::size_t n) {
  if (n >= kHugePage) {
    const std::size_t bytes = (n + kHugePage - 1) / kHugePage * kHugePage;
    if (void* p = std::aligned_alloc(kHugePage, bytes)) {
      madvise(p, bytes, MADV_HUGEPAGE);  // advice only: a kernel without THP ignores it
      return p;
    }
  } else if (void* p = std::malloc(n ? n : 1)) {
    return p;
  }
  throw std::bad_alloc();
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
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
