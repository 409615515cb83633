// The local connectivity tests of the swap passes (Documentation/Algorithm.md section 3): may a
// voxel leave its cluster without cutting the cluster in two? Cheapest first:
//   BlockConnected      the 3x3x3 block around p as a 27-bit mask, flooded with shifts
//   LocallyConnected    the same flood in the 5x5x5 block (and the 3x3x3 one on the border)
//   GloballyConnected   a flood fill inside the cluster, refused past BfsLimit voxels (after
//                       short floods from the other neighbours: ClosedPiece proves a small cut)
// A move is allowed only when a test proves the cluster stays 6-connected (conservative).
// Also the relaxed atomic access to the cluster ids that the parallel phases share.
// Internal to the Clustering stage.
#pragma once

#include "Clustering/VoxelGraph.h"

#include <atomic>
#include <cstdint>
#include <vector>

namespace voxeltet
{
namespace cvd
{
/// ClusterId as the swap passes read and write it: in a parallel phase a slab reads the ids of
/// voxels that another slab may be moving between that slab's own clusters (it only needs to see
/// that they are foreign), so these are relaxed atomic accesses (plain moves on x86), not data
/// races.
inline std::int32_t LoadId(const std::vector<std::int32_t>& ids, std::size_t p)
{
  // atomic_ref<const T> is C++26: the vector is not const, only this view of it.
  return std::atomic_ref<std::int32_t>(const_cast<std::int32_t&>(ids[p]))
    .load(std::memory_order_relaxed);
}
inline void StoreId(std::vector<std::int32_t>& ids, std::size_t p, std::int32_t c)
{
  std::atomic_ref<std::int32_t>(ids[p]).store(c, std::memory_order_relaxed);
}

/// A worker's scratch for the flood fills of the tests, kept between them (no allocation per
/// test): the queue, and the set of the voxels reached (open addressing, each entry stamped with
/// its test, so nothing is cleared between tests; 32 KiB that stay in cache, where a byte per
/// voxel shared by the workers was 8 MB of the sphere 200^3's peak).
class FloodScratch
{
public:
  std::vector<std::size_t> Queue;

  /// Starts a test: the set is empty.
  void Begin();
  /// Adds voxel p (< 2^32); false when it was in the set already (inline: the flood's inner
  /// loop).
  bool Insert(std::size_t p)
  {
    const std::uint64_t entry = (Test << 32) | static_cast<std::uint32_t>(p);
    const std::size_t mask = Slots.size() - 1;
    for (std::size_t s = (static_cast<std::uint32_t>(p) * 2654435761u) >> (32 - SlotBits);;
         s = (s + 1) & mask)
    {
      if (Slots[s] == entry)
      {
        return false;
      }
      if ((Slots[s] >> 32) != Test) // free in this test
      {
        Slots[s] = entry;
        return true;
      }
    }
  }

private:
  static constexpr int SlotBits = 12; // 4096 slots for at most BfsLimit + 6 voxels
  std::vector<std::uint64_t> Slots;   // (test << 32) | voxel
  std::uint64_t Test = 0;
};

class ConnectivityTest
{
public:
  /// scratch: the calling worker's own.
  ConnectivityTest(const VoxelGraph& graph,
    const std::vector<std::int32_t>& clusterId,
    FloodScratch& scratch)
    : Graph(graph)
    , ClusterId(clusterId)
    , Scratch(scratch)
  {
  }
  /// Removing p (of cluster c, which has more voxels than p) keeps c 6-connected, proven.
  bool CanRemove(std::size_t p, std::int32_t c) const;

private:
  /// Prefetches the ids of q's y and z neighbours (result-neutral).
  void PrefetchNeighbours(std::size_t q) const;
  bool BlockConnected(std::size_t p, std::int32_t c) const;
  bool LocallyConnected(std::size_t p, std::int32_t c, int radius) const;
  bool GloballyConnected(std::size_t p, std::int32_t c, const std::size_t* targets, int n) const;
  /// The piece of c without p holding start is small and does not hold goal (proven cut).
  bool ClosedPiece(std::size_t p, std::int32_t c, std::size_t start, std::size_t goal) const;

  const VoxelGraph& Graph;
  const std::vector<std::int32_t>& ClusterId;
  FloodScratch& Scratch;
};
} // namespace cvd
} // namespace voxeltet
