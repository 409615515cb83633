// Per-voxel arrays of the Density stage: the first touch of fresh memory costs a page fault
// per 4 KiB page, and on a virtual machine a fault costs several microseconds (about 20 us
// on the 2-core benchmark machine, which made page faults the largest cost of the stage).
// Transparent huge pages take one fault per 2 MiB where the kernel allows it.
#pragma once

#include "Common/Parallel.h"

#include <cstddef>
#include <cstdint>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace voxeltet
{
#if defined(__linux__)
#if defined(MADV_POPULATE_WRITE)
constexpr int VoxelTetPopulateWrite = MADV_POPULATE_WRITE;
#else
constexpr int VoxelTetPopulateWrite = 23; // its value in the Linux uapi headers
#endif
#endif

/// Asks the kernel to back the whole pages of [data, data + bytes) by transparent huge pages
/// and to map them at once (Linux MADV_HUGEPAGE and MADV_POPULATE_WRITE; hints: without
/// them, or elsewhere, nothing happens). Call it before the first write of an array that is
/// about to be written in full; small arrays are left alone. Memory the guest has not used
/// lately costs the most (~1.8 ms/MiB on the benchmark VM, host side): `threads` threads map
/// a share each, which halves that there with 2.
inline void AdviseLargeArray(const void* data, std::size_t bytes, int threads = 1)
{
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::size_t huge = std::size_t(2) << 20;
  if (bytes < 2 * huge)
  {
    return;
  }
  constexpr std::uintptr_t page = 4096;
  const std::uintptr_t begin = (reinterpret_cast<std::uintptr_t>(data) + page - 1) & ~(page - 1);
  const std::uintptr_t end = (reinterpret_cast<std::uintptr_t>(data) + bytes) & ~(page - 1);
  if (end <= begin)
  {
    return;
  }
  madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
  // Fault the whole range in now: a fault per page costs more (measured on the benchmark VM:
  // 128 MiB first written in 10-220 ms with THP alone, 11 ms populated). Linux >= 5.14;
  // older kernels answer EINVAL and the pages fault on first write. Shares end on 2 MiB.
  const int shares = threads > 1 ? threads : 1;
  const std::uintptr_t share = ((end - begin) / shares + huge - 1) & ~(huge - 1);
  ParallelFor(0,
    shares,
    1,
    shares,
    nullptr,
    [&](std::int64_t s, std::int64_t, int)
    {
      const std::uintptr_t from = begin + s * share;
      const std::uintptr_t to = from + share < end ? from + share : end;
      if (from < to)
      {
        madvise(reinterpret_cast<void*>(from), to - from, VoxelTetPopulateWrite);
      }
    });
#else
  (void)data;
  (void)bytes;
  (void)threads;
#endif
}

/// v.assign(n, value), with fresh storage advised and mapped (see AdviseLargeArray) before it
/// is first written.
template<typename T>
void AssignLarge(std::vector<T>& v, std::size_t n, const T& value, int threads = 1)
{
  if (v.capacity() < n)
  {
    std::vector<T>().swap(v);
    v.reserve(n);
    AdviseLargeArray(v.data(), n * sizeof(T), threads);
  }
  v.assign(n, value);
}

/// v.resize(n) for an array that is about to be overwritten: old values are not kept.
template<typename T>
void ResizeLarge(std::vector<T>& v, std::size_t n, int threads = 1)
{
  if (v.capacity() < n)
  {
    AssignLarge(v, n, T(), threads);
  }
  else
  {
    v.resize(n);
  }
}
} // namespace voxeltet
