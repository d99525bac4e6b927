#pragma once
//! ZeroedBuffer<T>: a large array of a trivial type whose bytes start as zero, from an anonymous
//! mapping, so no pass initialises it: the kernel zeroes a page when it is first touched. With
//! `hugePages` it asks for transparent huge pages (2 MB; from 8 MB on), for arrays that are used densely: a
//! 40 MB array then costs 20 page faults instead of 10,000, and page faults are most of the
//! time of filling such an array in a virtual machine. (Sparse arrays, such as the search's
//! per-state array, should not: each touched state would make the kernel zero 2 MB.)
//!
//!   ZeroedBuffer<float> values(cellCount, true);   // all 0.0f
//!   values[i] = 1.0f;
#include <sys/mman.h>

#include <cstddef>
#include <cstdint>
#include <new>
#include <type_traits>
#include <utility>

namespace latnav::lattice {

template <class T>
class ZeroedBuffer {
  static_assert(std::is_trivially_copyable_v<T> && std::is_trivially_destructible_v<T>);

 public:
  ZeroedBuffer() = default;
  ZeroedBuffer(std::size_t count, bool hugePages) : count_(count) {
    if (count == 0) return;
    constexpr std::size_t kHuge = std::size_t{2} << 20;
    const std::size_t bytes = count * sizeof(T);
    // Below a few huge pages the rounding up would cost more memory than the faults cost time.
    hugePages = hugePages && bytes >= 4 * kHuge;
    // Huge pages need a 2 MB aligned range: map 2 MB more and start at the first boundary.
    mapped_ = hugePages ? ((bytes + kHuge - 1) / kHuge) * kHuge + kHuge : ((bytes + 4095) / 4096) * 4096;
    void* p = ::mmap(nullptr, mapped_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
    if (p == MAP_FAILED) throw std::bad_alloc();
    base_ = p;
    auto start = reinterpret_cast<std::uintptr_t>(p);
    if (hugePages) {
      start = (start + kHuge - 1) / kHuge * kHuge;
      ::madvise(reinterpret_cast<void*>(start), mapped_ - (start - reinterpret_cast<std::uintptr_t>(p)), MADV_HUGEPAGE);
    }
    data_ = reinterpret_cast<T*>(start);
  }
  ~ZeroedBuffer() { release(); }
  ZeroedBuffer(ZeroedBuffer&& o) noexcept { *this = std::move(o); }
  ZeroedBuffer& operator=(ZeroedBuffer&& o) noexcept {
    if (this != &o) {
      release();
      data_ = std::exchange(o.data_, nullptr);
      base_ = std::exchange(o.base_, nullptr);
      count_ = std::exchange(o.count_, 0);
      mapped_ = std::exchange(o.mapped_, 0);
    }
    return *this;
  }
  ZeroedBuffer(const ZeroedBuffer&) = delete;
  ZeroedBuffer& operator=(const ZeroedBuffer&) = delete;

  T* data() { return data_; }
  const T* data() const { return data_; }
  std::size_t size() const { return count_; }
  bool empty() const { return count_ == 0; }
  T& operator[](std::size_t i) { return data_[i]; }
  const T& operator[](std::size_t i) const { return data_[i]; }

 private:
  void release() {
    if (base_) ::munmap(base_, mapped_);
    base_ = nullptr;
    data_ = nullptr;
  }
  T* data_ = nullptr;
  void* base_ = nullptr;
  std::size_t count_ = 0;
  std::size_t mapped_ = 0;
};

}  // namespace latnav::lattice
