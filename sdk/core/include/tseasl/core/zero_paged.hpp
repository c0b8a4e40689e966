#pragma once
// An array whose memory costs only where it is written: anonymous pages the kernel hands out
// zero-filled on first touch. A search over a 2000 x 2000 map that touches the cells near its
// query pays for those pages, not for the map (a std::vector's assign writes every element), and
// clear() gives the pages back and makes every element zero again in time proportional to the
// pages that were used. For per-search scratch whose all-zero bytes mean "not seen yet".

#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

namespace tseasl {

template <class T>
class ZeroPagedArray {
  static_assert(std::is_trivially_copyable_v<T> && std::is_trivially_destructible_v<T>,
                "ZeroPagedArray holds plain data whose zero bytes are a valid value");

 public:
  ZeroPagedArray() = default;
  explicit ZeroPagedArray(std::size_t n) { resize(n); }
  ~ZeroPagedArray() { release(); }
  ZeroPagedArray(const ZeroPagedArray&) = delete;
  ZeroPagedArray& operator=(const ZeroPagedArray&) = delete;
  ZeroPagedArray(ZeroPagedArray&& o) noexcept
      : data_(std::exchange(o.data_, nullptr)),
        size_(std::exchange(o.size_, 0)),
        bytes_(std::exchange(o.bytes_, 0)) {}
  ZeroPagedArray& operator=(ZeroPagedArray&& o) noexcept {
    if (this != &o) {
      release();
      data_ = std::exchange(o.data_, nullptr);
      size_ = std::exchange(o.size_, 0);
      bytes_ = std::exchange(o.bytes_, 0);
    }
    return *this;
  }

  /// n zero elements (the old ones are gone). Reserves address space only.
  void resize(std::size_t n) {
    release();
    if (n == 0) return;
    bytes_ = n * sizeof(T);
    void* p =
        mmap(nullptr, bytes_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
    if (p == MAP_FAILED) {
      bytes_ = 0;
      throw std::bad_alloc();
    }
    data_ = static_cast<T*>(p);
    size_ = n;
  }
  /// Every element zero again; the touched pages go back to the system.
  void clear() {
    if (data_ != nullptr) madvise(data_, bytes_, MADV_DONTNEED);
  }

  [[nodiscard]] T& operator[](std::size_t i) { return data_[i]; }
  [[nodiscard]] const T& operator[](std::size_t i) const { return data_[i]; }
  [[nodiscard]] T* data() { return data_; }
  [[nodiscard]] const T* data() const { return data_; }
  [[nodiscard]] std::size_t size() const { return size_; }
  [[nodiscard]] bool empty() const { return size_ == 0; }

  /// Bytes of it in memory now (the pages touched since the last clear or resize).
  [[nodiscard]] std::size_t residentBytes() const {
    if (data_ == nullptr) return 0;
    const auto page = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
    const std::size_t pages = (bytes_ + page - 1) / page;
    std::vector<unsigned char> in_core(pages);
    if (mincore(data_, bytes_, in_core.data()) != 0) return bytes_;
    std::size_t resident = 0;
    for (const unsigned char c : in_core) resident += (c & 1U) != 0 ? page : 0;
    return resident;
  }

 private:
  void release() {
    if (data_ != nullptr) munmap(data_, bytes_);
    data_ = nullptr;
    size_ = 0;
    bytes_ = 0;
  }
  T* data_ = nullptr;
  std::size_t size_ = 0;
  std::size_t bytes_ = 0;
};

}  // namespace tseasl
