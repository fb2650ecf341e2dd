// A fixed-size array whose elements start uninitialised, for large tables filled in parallel:
// the pages are first touched by the threads that fill them, not zeroed by one thread
// beforehand. Arrays of 4 MiB or more are aligned to 2 MiB and asked for transparent huge pages
// (madvise): random reads of a table of hundreds of MB then cost a cache miss, not also a page
// walk (the emission sampler's batched prefetches stalled on TLB misses).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <memory>
#include <new>
#include <span>
#include <type_traits>

#include <sys/mman.h>

namespace luxfield {

namespace detail {
struct FreeDeleter {
  void operator()(void* p) const { std::free(p); }
};
constexpr size_t kHugePage = size_t{2} << 20;
inline void* allocateBytes(size_t bytes) {
  const size_t align = bytes >= 2 * kHugePage ? kHugePage : 64;
  const size_t rounded = (bytes + align - 1) / align * align;
  void* p = std::aligned_alloc(align, rounded);
  if (!p) throw std::bad_alloc();
#ifdef MADV_HUGEPAGE
  if (align == kHugePage) (void)madvise(p, rounded, MADV_HUGEPAGE);  // a hint; failure is harmless
#endif
  return p;
}
}  // namespace detail

template <typename T>
class Buffer {
  static_assert(std::is_trivially_default_constructible_v<T> &&
                std::is_trivially_destructible_v<T>);

 public:
  Buffer() = default;
  explicit Buffer(size_t n) { allocate(n); }
  Buffer(Buffer&&) noexcept = default;
  Buffer& operator=(Buffer&&) noexcept = default;

  // n elements, uninitialised.
  void allocate(size_t n) {
    data_.reset(n ? static_cast<T*>(detail::allocateBytes(n * sizeof(T))) : nullptr);
    size_ = n;
  }
  // A copy of the values (the copy constructor is left out on purpose: tables are moved).
  static Buffer copyOf(std::span<const T> values) {
    Buffer b(values.size());
    std::copy(values.begin(), values.end(), b.begin());
    return b;
  }
  void assign(size_t n, const T& value) {
    allocate(n);
    std::fill_n(data_.get(), n, value);
  }
  void clear() { allocate(0); }

  size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  T* data() { return data_.get(); }
  const T* data() const { return data_.get(); }
  T& operator[](size_t i) { return data_.get()[i]; }
  const T& operator[](size_t i) const { return data_.get()[i]; }
  T* begin() { return data_.get(); }
  T* end() { return data_.get() + size_; }
  const T* begin() const { return data_.get(); }
  const T* end() const { return data_.get() + size_; }
  operator std::span<T>() { return {data_.get(), size_}; }
  operator std::span<const T>() const { return {data_.get(), size_}; }

 private:
  std::unique_ptr<T, detail::FreeDeleter> data_;
  size_t size_ = 0;
};

}  // namespace luxfield
