// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file LargeAllocation.h
 * @brief Big arrays whose buffer can be handed over to code that frees with free()
 *        (plain C++, no VTK).
 *
 * LargeVector is a minimal std::vector for trivially copyable values whose
 * buffer comes from std::malloc and can be released, so the reader gives its
 * parsed arrays to VTK (VTK_DATA_ARRAY_FREE) instead of copying them.
 *
 * Deliberately no transparent huge pages (MADV_HUGEPAGE): with the kernel's
 * usual `defrag=madvise`, a huge-page fault compacts memory synchronously when no
 * free 2 MiB page is at hand, which made cold reads slower here (the figures are
 * in docs/benchmarks.md, `treeremodel-bench pages`).
 */
#ifndef treeremodel_LargeAllocation_h
#define treeremodel_LargeAllocation_h

#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <initializer_list>
#include <limits>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

#if defined(__GLIBC__)
#include <malloc.h> // malloc_trim
#endif

namespace treeremodel
{

/// Gives the heap's free pages back to the system when a stage has freed about
/// `freedBytes` (an estimate) of many small blocks, as the skeleton's per-branch lists are:
/// glibc keeps them resident in its arenas, and the next stage's big arrays are fresh pages
/// beside them (at 10^5 branches 78 MiB of the remodel's peak, issue 19). Below 32 MiB it does
/// nothing: a trim walks the whole heap (20 ms at 10^5 branches), which a forest's many small
/// trees should not pay each. A no-op without glibc.
inline void ReleaseFreedHeap(std::size_t freedBytes)
{
#if defined(__GLIBC__)
  if (freedBytes >= (std::size_t{ 32 } << 20))
  {
    malloc_trim(0);
  }
#else
  (void)freedBytes;
#endif
}

/// Like std::malloc (nullptr on failure, never for 0 bytes); release with std::free.
inline void* AllocateLarge(std::size_t bytes)
{
  return std::malloc(bytes > 0 ? bytes : 1);
}

/// Minimal std::vector-like array of trivially copyable values whose buffer
/// comes from AllocateLarge. Unlike std::vector it can give its buffer away
/// (release()), so a reader can hand it to code that frees with free() instead
/// of copying it into fresh memory.
template<typename T>
class LargeVector
{
  static_assert(std::is_trivially_copyable<T>::value, "values are moved with memcpy");
  static_assert(alignof(T) <= alignof(std::max_align_t), "malloc alignment is not enough");

public:
  using value_type = T;
  using size_type = std::size_t;
  using difference_type = std::ptrdiff_t;
  using reference = T&;
  using const_reference = const T&;
  using pointer = T*;
  using const_pointer = const T*;
  using iterator = T*;
  using const_iterator = const T*;

  LargeVector() noexcept = default;
  explicit LargeVector(std::size_t n) { this->resize(n); }
  LargeVector(std::size_t n, const T& value) { this->resize(n, value); }
  LargeVector(std::initializer_list<T> values)
  {
    this->reserve(values.size());
    for (const T& v : values)
    {
      this->Data[this->Size++] = v;
    }
  }
  LargeVector(const LargeVector& other)
  {
    this->reserve(other.Size);
    if (other.Size)
    {
      std::memcpy(this->Data, other.Data, other.Size * sizeof(T));
    }
    this->Size = other.Size;
  }
  LargeVector(LargeVector&& other) noexcept { this->swap(other); }
  LargeVector& operator=(const LargeVector& other)
  {
    if (this != &other)
    {
      LargeVector(other).swap(*this);
    }
    return *this;
  }
  LargeVector& operator=(LargeVector&& other) noexcept
  {
    LargeVector(std::move(other)).swap(*this);
    return *this;
  }
  ~LargeVector() { std::free(this->Data); }

  std::size_t size() const noexcept { return this->Size; }
  std::size_t capacity() const noexcept { return this->Capacity; }
  bool empty() const noexcept { return this->Size == 0; }
  T* data() noexcept { return this->Data; }
  const T* data() const noexcept { return this->Data; }
  T* begin() noexcept { return this->Data; }
  T* end() noexcept { return this->Data + this->Size; }
  const T* begin() const noexcept { return this->Data; }
  const T* end() const noexcept { return this->Data + this->Size; }
  T& operator[](std::size_t i) noexcept { return this->Data[i]; }
  const T& operator[](std::size_t i) const noexcept { return this->Data[i]; }
  T& back() noexcept { return this->Data[this->Size - 1]; }
  const T& back() const noexcept { return this->Data[this->Size - 1]; }

  void reserve(std::size_t n)
  {
    if (n <= this->Capacity)
    {
      return;
    }
    if (n > std::numeric_limits<std::size_t>::max() / sizeof(T))
    {
      throw std::bad_array_new_length();
    }
    T* p = static_cast<T*>(AllocateLarge(n * sizeof(T)));
    if (!p)
    {
      throw std::bad_alloc();
    }
    if (this->Size)
    {
      std::memcpy(p, this->Data, this->Size * sizeof(T));
    }
    std::free(this->Data);
    this->Data = p;
    this->Capacity = n;
  }
  void resize(std::size_t n) { this->resize(n, T()); }
  void resize(std::size_t n, const T& value)
  {
    this->reserve(n);
    std::fill(this->Data + std::min(n, this->Size), this->Data + n, value);
    this->Size = n;
  }
  /// resize() that leaves the new values unset, for an array that is written
  /// in full right after: no extra pass over fresh memory.
  void resize_uninitialized(std::size_t n)
  {
    this->reserve(n);
    this->Size = n;
  }
  void assign(std::size_t n, const T& value)
  {
    this->clear();
    this->resize(n, value);
  }
  void clear() noexcept { this->Size = 0; }
  // The fast path is all that is inlined: with the growth inline too, GCC stops inlining
  // push_back into the parser's long loop (a call per face, measured).
  void push_back(const T& value)
  {
    if (this->Size == this->Capacity)
    {
      this->GrowAndPush(value);
      return;
    }
    this->Data[this->Size++] = value;
  }
  template<typename... Args>
  T& emplace_back(Args&&... args)
  {
    this->push_back(T(std::forward<Args>(args)...));
    return this->back();
  }
  /// Appends [first, last), which must not point into this array.
  void insert(const T* pos, const T* first, const T* last)
  {
    const std::size_t at = static_cast<std::size_t>(pos - this->Data);
    const std::size_t n = static_cast<std::size_t>(last - first);
    if (this->Size + n > this->Capacity)
    {
      this->Grow(this->Size + n);
    }
    std::memmove(this->Data + at + n, this->Data + at, (this->Size - at) * sizeof(T));
    std::memcpy(this->Data + at, first, n * sizeof(T));
    this->Size += n;
  }
  void swap(LargeVector& other) noexcept
  {
    std::swap(this->Data, other.Data);
    std::swap(this->Size, other.Size);
    std::swap(this->Capacity, other.Capacity);
  }
  /// Gives the buffer (release with std::free; may be null when empty) and
  /// leaves this array empty.
  T* release() noexcept
  {
    T* p = this->Data;
    this->Data = nullptr;
    this->Size = this->Capacity = 0;
    return p;
  }

  /// A std::vector copy, for code written for one (tests, small meshes).
  operator std::vector<T>() const { return std::vector<T>(this->begin(), this->end()); }

  friend bool operator==(const LargeVector& a, const LargeVector& b)
  {
    return a.Size == b.Size && std::equal(a.begin(), a.end(), b.begin());
  }
  friend bool operator!=(const LargeVector& a, const LargeVector& b) { return !(a == b); }

private:
  void Grow(std::size_t need)
  {
    this->reserve(std::max(need, this->Capacity < 8 ? std::size_t(8) : 2 * this->Capacity));
  }
#if defined(__GNUC__)
  [[gnu::noinline]]
#endif
  void
  GrowAndPush(const T& value)
  {
    const T copy = value; // `value` may live in the old buffer
    this->Grow(this->Size + 1);
    this->Data[this->Size++] = copy;
  }

  T* Data = nullptr;
  std::size_t Size = 0;
  std::size_t Capacity = 0;
};

} // namespace treeremodel
#endif
