// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file LargeAllocation.h
 * @brief Allocation of big arrays on transparent huge pages (plain C++, no VTK).
 *
 * A reader fills ~100 MB of fresh memory once; with 4 KiB pages a fresh process
 * spends a large part of its time in page faults. Blocks of at least
 * LargeAllocationThreshold bytes are 2 MiB-aligned and advised MADV_HUGEPAGE
 * (one fault per 2 MiB where the kernel allows it; silently ignored elsewhere).
 * Every block, large or small, is released with std::free, so it can be handed
 * to code that frees with free() (e.g. VTK_DATA_ARRAY_FREE).
 */
#ifndef treeremodel_LargeAllocation_h
#define treeremodel_LargeAllocation_h

#include <cstddef>
#include <cstdlib>
#include <limits>
#include <new>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace treeremodel
{

constexpr std::size_t HugePageSize = std::size_t(2) << 20;
constexpr std::size_t LargeAllocationThreshold = std::size_t(2) << 20;

/// Like std::malloc (nullptr on failure); release with std::free.
inline void* AllocateLarge(std::size_t bytes)
{
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  if (bytes >= LargeAllocationThreshold &&
    bytes <= std::numeric_limits<std::size_t>::max() - HugePageSize)
  {
    // Whole huge pages: aligned_alloc wants a multiple of the alignment.
    const std::size_t rounded = (bytes + HugePageSize - 1) & ~(HugePageSize - 1);
    if (void* p = std::aligned_alloc(HugePageSize, rounded))
    {
      ::madvise(p, rounded, MADV_HUGEPAGE); // only advice: failure is harmless
      return p;
    }
  }
#endif
  return std::malloc(bytes > 0 ? bytes : 1);
}

/// std::allocator replacement using AllocateLarge.
template<typename T>
struct LargeAllocator
{
  using value_type = T;
  static_assert(alignof(T) <= alignof(std::max_align_t), "malloc alignment is not enough");

  LargeAllocator() noexcept = default;
  template<typename U>
  LargeAllocator(const LargeAllocator<U>&) noexcept
  {
  }

  T* allocate(std::size_t n)
  {
    if (n > std::numeric_limits<std::size_t>::max() / sizeof(T))
    {
      throw std::bad_array_new_length();
    }
    void* p = AllocateLarge(n * sizeof(T));
    if (!p)
    {
      throw std::bad_alloc();
    }
    return static_cast<T*>(p);
  }

  void deallocate(T* p, std::size_t) noexcept { std::free(p); }

  template<typename U>
  bool operator==(const LargeAllocator<U>&) const noexcept
  {
    return true;
  }
  template<typename U>
  bool operator!=(const LargeAllocator<U>&) const noexcept
  {
    return false;
  }
};

/// std::vector whose big buffers live on huge pages.
template<typename T>
using LargeVector = std::vector<T, LargeAllocator<T>>;

} // namespace treeremodel
#endif
