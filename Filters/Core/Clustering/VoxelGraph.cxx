// The voxel graph (see VoxelGraph.h): the border flags, and the label set of a voxel.
#include "Clustering/VoxelGraph.h"

#include "Common/Parallel.h"

#include <algorithm>

namespace voxeltet
{
namespace cvd
{
VoxelGraph::VoxelGraph(const GridGeometry& geometry, int threads)
  : Geometry(geometry)
{
  const auto& d = geometry.Dims;
  Strides = { 1, d[0], static_cast<std::ptrdiff_t>(d[0]) * d[1] };
  const std::size_t n = geometry.NumberOfVoxels();
  Voxels = n;
  // One bit per voxel (a byte per voxel was 8 MB of the sphere 200^3's peak); the workers
  // write whole words.
  const std::int64_t words = static_cast<std::int64_t>(n / 64 + 1);
  Border.assign(static_cast<std::size_t>(words), 0);
  ParallelFor(0,
    words,
    1 << 10,
    threads,
    nullptr,
    [&](std::int64_t lo, std::int64_t hi, int)
    {
      for (std::int64_t w = lo; w < hi; ++w)
      {
        std::uint64_t bits = 0;
        for (std::size_t p = 64 * static_cast<std::size_t>(w);
             p < std::min(n, 64 * static_cast<std::size_t>(w) + 64);
             ++p)
        {
          int i, j, k;
          geometry.IJK(p, i, j, k);
          const bool border =
            i == 0 || j == 0 || k == 0 || i + 1 == d[0] || j + 1 == d[1] || k + 1 == d[2];
          bits |= static_cast<std::uint64_t>(border) << (p & 63);
        }
        Border[w] = bits;
      }
    });
}

int VoxelGraph::LabelSet(const std::vector<std::int32_t>& material,
  std::size_t p,
  const int ijk[3],
  std::int32_t labels[7]) const
{
  labels[0] = material[p];
  int n = 1;
  for (int a = 0; a < 3; ++a)
  {
    for (int d = -1; d <= 1; d += 2)
    {
      const int c = ijk[a] + d;
      const std::int32_t l =
        c < 0 || c >= Geometry.Dims[a] ? ImageSide(a, d) : material[p + d * Strides[a]];
      n = InsertLabel(labels, n, l);
    }
  }
  return n;
}
} // namespace cvd
} // namespace voxeltet
