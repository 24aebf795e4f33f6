// An allocator for the large per-point arrays: resize() leaves new elements uninitialised
// (the sampler overwrites every one, in parallel); big blocks ask the kernel for
// transparent huge pages and are recycled through a process-wide store of freed ranges, because
// first-touch page faults, not arithmetic, dominate a fresh 80 MB point set on a VM
// (bench/RESULTS.md).
#pragma once

#include <cstddef>
#include <cstdlib>
#include <new>
#include <type_traits>
#include <utility>

#if defined(__SANITIZE_ADDRESS__)
#define SURF4_BULK_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SURF4_BULK_SANITIZED 1
#endif
#endif

namespace surf4 {

// Whether freed blocks are kept and reused (not under AddressSanitizer, below).
#ifdef SURF4_BULK_SANITIZED
inline constexpr bool kBulkBlocksReused = false;
#else
inline constexpr bool kBulkBlocksReused = true;
#endif

// Huge-page aligned blocks, whole 2 MB granules, cut from the freed ranges a process-wide store
// keeps (merged with their free neighbours; at most 1 GB of them; thread-safe), else freshly
// mapped. `bytes` at free is the size asked for at allocation. Under AddressSanitizer every
// block is its own aligned_alloc, so that the sanitizer sees it. Defined in bulk_allocator.cpp.
void* bulk_block_allocate(std::size_t bytes);
void bulk_block_free(void* p, std::size_t bytes) noexcept;
// Returns every free range to the system.
void bulk_block_release_cache() noexcept;
// A block for an allocation whose free does not know its size (operator new): bulk_delete(p)
// frees it and returns true for a block bulk_new made, and returns false (touching nothing) for
// any other pointer.
void* bulk_new(std::size_t bytes);
bool bulk_delete(void* p) noexcept;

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
