// An allocator for the large per-point arrays: resize() leaves new elements uninitialised
// (the sampler overwrites every one, in parallel); big blocks ask the kernel for
// transparent huge pages and are recycled through a small cache, because first-touch page
// faults, not arithmetic, dominate a fresh 80 MB point set on a VM (bench/RESULTS.md).
#pragma once

#include <sys/mman.h>

#include <cstddef>
#include <cstdlib>
#include <new>
#include <type_traits>
#include <utility>

namespace surf4 {

// Huge-page aligned blocks of at least 2 MB, taken from and returned to a process-wide
// cache of recently freed blocks (bounded; thread-safe). Defined in bulk_allocator.cpp.
void* bulk_block_allocate(std::size_t bytes);
void bulk_block_free(void* p, std::size_t bytes) noexcept;
// Returns every cached block to the system.
void bulk_block_release_cache() noexcept;

template <typename T>
struct BulkAllocator {
  static_assert(std::is_trivially_copyable_v<T>);
  using value_type = T;
  static constexpr std::size_t kHugePage = std::size_t{2} << 20;

  BulkAllocator() = default;
  template <typename U>
  BulkAllocator(const BulkAllocator<U>&) noexcept {}  // NOLINT: rebinding

  T* allocate(std::size_t n) {
    const std::size_t bytes = n * sizeof(T);
    if (bytes < kHugePage) {
      if (void* p = std::malloc(bytes ? bytes : 1)) return static_cast<T*>(p);
      throw std::bad_alloc();
    }
    return static_cast<T*>(bulk_block_allocate(bytes));
  }
  void deallocate(T* p, std::size_t n) noexcept {
    const std::size_t bytes = n * sizeof(T);
    if (bytes < kHugePage) std::free(p);
    else bulk_block_free(p, bytes);
  }

  // Value-initialisation (resize) leaves the bytes as they are.
  template <typename U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <typename U, typename... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }

  template <typename U>
  bool operator==(const BulkAllocator<U>&) const noexcept { return true; }
};

}  // namespace surf4
