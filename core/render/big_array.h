// Large uninitialised arrays on transparent huge pages, from the block store of
// core/geom/bulk_allocator.h (freed ones are reused): the splatter's per-point planes and
// buckets are tens of megabytes, and on 4 KiB pages the first touch of each page (and the
// zero-filling a std::vector does) costs more than a whole frame's work.
#pragma once

#include <cstddef>
#include <utility>

#include "core/geom/bulk_allocator.h"

namespace surf4 {

template <typename T>
class BigArray {
 public:
  BigArray() = default;
  explicit BigArray(std::size_t n) { allocate(n); }
  BigArray(BigArray&& o) noexcept : data_(std::exchange(o.data_, nullptr)), size_(std::exchange(o.size_, 0)), capacity_(std::exchange(o.capacity_, 0)) {}
  BigArray& operator=(BigArray&& o) noexcept {
    std::swap(data_, o.data_);
    std::swap(size_, o.size_);
    std::swap(capacity_, o.capacity_);
    return *this;
  }
  BigArray(const BigArray&) = delete;
  BigArray& operator=(const BigArray&) = delete;
  ~BigArray() { release(); }

  // Makes room for n elements; the contents are unspecified (kept when n fits the capacity).
  void allocate(std::size_t n) {
    if (n <= capacity_) {
      size_ = n;
      return;
    }
    release();
    constexpr std::size_t kHuge = std::size_t(2) << 20;
    const std::size_t bytes = (n * sizeof(T) + kHuge - 1) / kHuge * kHuge;
    data_ = static_cast<T*>(bulk_block_allocate(bytes));  // (throws std::bad_alloc)
    capacity_ = bytes / sizeof(T);
    size_ = n;
  }
  T* data() { return data_; }
  const T* data() const { return data_; }
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  T& operator[](std::size_t i) { return data_[i]; }
  const T& operator[](std::size_t i) const { return data_[i]; }

 private:
  void release() {
    bulk_block_free(data_, capacity_ * sizeof(T));
    data_ = nullptr, size_ = 0, capacity_ = 0;
  }
  T* data_ = nullptr;
  std::size_t size_ = 0, capacity_ = 0;
};

}  // namespace surf4
