// Per-voxel arrays of the Density stage: the first touch of fresh memory costs a page fault
// per 4 KiB page, and on a virtual machine a fault costs several microseconds (about 20 us
// on the 2-core benchmark machine, which made page faults the largest cost of the stage).
// Transparent huge pages take one fault per 2 MiB where the kernel allows it.
#pragma once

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
/// about to be written in full; small arrays are left alone.
inline void AdviseLargeArray(const void* data, std::size_t bytes)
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
  if (end > begin)
  {
    void* range = reinterpret_cast<void*>(begin);
    madvise(range, end - begin, MADV_HUGEPAGE);
    // Fault the whole range in now, in one call: a fault per page costs more (measured on
    // the benchmark VM: 128 MiB first written in 10-220 ms with THP alone, 11 ms populated).
    // Linux >= 5.14; older kernels answer EINVAL and the pages fault on first write.
    madvise(range, end - begin, VoxelTetPopulateWrite);
  }
#else
  (void)data;
  (void)bytes;
#endif
}

/// v.assign(n, value), with fresh storage advised to huge pages before it is first written.
template<typename T>
void AssignLarge(std::vector<T>& v, std::size_t n, const T& value)
{
  if (v.capacity() < n)
  {
    std::vector<T>().swap(v);
    v.reserve(n);
    AdviseLargeArray(v.data(), n * sizeof(T));
  }
  v.assign(n, value);
}

/// v.resize(n) for an array that is about to be overwritten: old values are not kept.
template<typename T>
void ResizeLarge(std::vector<T>& v, std::size_t n)
{
  if (v.capacity() < n)
  {
    AssignLarge(v, n, T());
  }
  else
  {
    v.resize(n);
  }
}
} // namespace voxeltet
