// The voxel graph of the clustering (Documentation/Algorithm.md section 3): the voxels of one
// grid and their 6-neighbours (face neighbours).
//   Neighbours     the in-image 6-neighbours, in the order -x, +x, -y, +y, -z, +z
//   FloodFill      the one breadth-first flood fill of the stage (growth from the seeds, the
//                  pieces of a cluster, a cluster split in two, the connectivity fallback, the
//                  components of the domain)
//   LabelSet       the sorted distinct labels of a voxel and its 6 neighbours, each side of the
//                  image a label of its own (ImageSide): the voxel classes and the label sets
// Internal to the Clustering stage.
#pragma once

#include "Common/LabelGrid.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace voxeltet
{
namespace cvd
{
/// The six sides of the image as labels of the voxel classes and label sets (-8 .. -3, below
/// Outside): the image border is the domain's boundary, and where two or three sides meet (the
/// box's edges and corners) a voxel is a junction curve or point, so sites are held there and the
/// hull of the sites does not cut the image's edges and corners off.
inline std::int32_t ImageSide(int axis, int direction)
{
  return -8 + 2 * axis + (direction > 0 ? 1 : 0);
}

/// Inserts l into the sorted distinct labels[0..n) (room for one more); returns the new count.
inline int InsertLabel(std::int32_t* labels, int n, std::int32_t l)
{
  int at = n;
  while (at > 0 && labels[at - 1] > l)
  {
    --at;
  }
  if (at > 0 && labels[at - 1] == l)
  {
    return n;
  }
  for (int b = n; b > at; --b)
  {
    labels[b] = labels[b - 1];
  }
  labels[at] = l;
  return n + 1;
}

class VoxelGraph
{
public:
  VoxelGraph(const GridGeometry& geometry, int threads);

  const std::array<int, 3>& Dims() const { return Geometry.Dims; }
  std::size_t NumberOfVoxels() const { return Voxels; }
  std::ptrdiff_t Stride(int axis) const { return Strides[axis]; }
  /// Some 6-neighbours of p are missing (p is on the image border).
  bool OnBorder(std::size_t p) const { return (Border[p >> 6] >> (p & 63)) & 1; }

  /// GridGeometry::IJK with 32-bit divisions when the index fits (several times faster).
  void IJK(std::size_t p, int ijk[3]) const
  {
    const auto& d = Geometry.Dims;
    if (p <= std::numeric_limits<std::uint32_t>::max())
    {
      const std::uint32_t index = static_cast<std::uint32_t>(p);
      const std::uint32_t rest = index / static_cast<std::uint32_t>(d[0]);
      ijk[0] = static_cast<int>(index - rest * static_cast<std::uint32_t>(d[0]));
      ijk[1] = static_cast<int>(rest % static_cast<std::uint32_t>(d[1]));
      ijk[2] = static_cast<int>(rest / static_cast<std::uint32_t>(d[1]));
      return;
    }
    Geometry.IJK(p, ijk[0], ijk[1], ijk[2]);
  }

  /// The in-image 6-neighbours of p (-x, +x, -y, +y, -z, +z); returns their count.
  int Neighbours(std::size_t p, std::size_t out[6]) const
  {
    if (!OnBorder(p)) // the common case, without the index division
    {
      for (int a = 0; a < 3; ++a)
      {
        out[2 * a] = p - Strides[a];
        out[2 * a + 1] = p + Strides[a];
      }
      return 6;
    }
    int ijk[3];
    IJK(p, ijk);
    int n = 0;
    for (int a = 0; a < 3; ++a)
    {
      if (ijk[a] > 0)
      {
        out[n++] = p - Strides[a];
      }
      if (ijk[a] + 1 < Geometry.Dims[a])
      {
        out[n++] = p + Strides[a];
      }
    }
    return n;
  }

  /// Breadth first from queue[head..]: each voxel p taken from the queue offers its
  /// 6-neighbours q (in Neighbours' order) to enter(p, q), which marks q as reached and returns
  /// true to append it to the queue. proceed() is asked before each voxel is taken (false:
  /// stop). The queue holds every reached voxel at the end, in the order reached.
  template<class Enter, class Proceed>
  void FloodFill(std::vector<std::size_t>& queue,
    std::size_t head,
    Enter&& enter,
    Proceed&& proceed) const
  {
    for (; head < queue.size() && proceed(); ++head)
    {
      const std::size_t p = queue[head];
      std::size_t nb[6];
      const int k = Neighbours(p, nb);
      for (int t = 0; t < k; ++t)
      {
        if (enter(p, nb[t]))
        {
          queue.push_back(nb[t]);
        }
      }
    }
  }
  template<class Enter>
  void FloodFill(std::vector<std::size_t>& queue, std::size_t head, Enter&& enter) const
  {
    FloodFill(queue, head, enter, [] { return true; });
  }

  /// FloodFill from start without keeping what it reached: enter(p, q) sees the same voxels in
  /// the same order, but the queue drops the voxels it has expanded, so it holds the front of
  /// the flood, not every voxel (a component of the whole domain: its surface, not 8 bytes per
  /// voxel). start must already be marked reached.
  template<class Enter>
  void FloodFront(std::size_t start, std::vector<std::size_t>& queue, Enter&& enter) const
  {
    queue.assign(1, start);
    std::size_t head = 0;
    while (head < queue.size())
    {
      if (head >= FrontCompaction && 2 * head >= queue.size())
      {
        queue.erase(queue.begin(), queue.begin() + static_cast<std::ptrdiff_t>(head));
        head = 0;
      }
      const std::size_t p = queue[head++];
      std::size_t nb[6];
      const int k = Neighbours(p, nb);
      for (int t = 0; t < k; ++t)
      {
        if (enter(p, nb[t]))
        {
          queue.push_back(nb[t]);
        }
      }
    }
  }

  /// The sorted distinct labels of voxel p and its 6 neighbours (outside the image: ImageSide);
  /// returns their count (1..7).
  int LabelSet(const std::vector<std::int32_t>& material,
    std::size_t p,
    const int ijk[3],
    std::int32_t labels[7]) const;

private:
  // FloodFront drops its expanded voxels once they are this many and half of its queue.
  static constexpr std::size_t FrontCompaction = 1 << 16;
  const GridGeometry& Geometry;
  std::array<std::ptrdiff_t, 3> Strides{ 1, 1, 1 };
  std::size_t Voxels = 0;
  std::vector<std::uint64_t> Border; // one bit per voxel: on the image border
};
} // namespace cvd
} // namespace voxeltet
