// The per-voxel cap of the clustering's density (see ClusterCap.h).
#include "Clustering/ClusterCap.h"

#include "Common/Parallel.h"
#include "Density/LabelComponents.h"

#include <algorithm>
#include <cmath>

namespace voxeltet
{
namespace cvd
{
namespace
{
// A voxel's thickness: its shortest axis run, clamped here.
constexpr int ThicknessClamp = 255;
// A part t voxels thick gets clusters at most t / ClustersAcross voxels across.
constexpr double ClustersAcross = 4.0;

// body(first, stride, length) for every line of the grid along axis a, lines in parallel.
template<class Body>
void ForEachLine(const GridGeometry& g, int a, int threads, Body&& body)
{
  const int b = (a + 1) % 3, c = (a + 2) % 3;
  const std::size_t stride[3] = {
    1, static_cast<std::size_t>(g.Dims[0]), static_cast<std::size_t>(g.Dims[0]) * g.Dims[1]
  };
  const std::int64_t lines = static_cast<std::int64_t>(g.Dims[b]) * g.Dims[c];
  ParallelFor(0,
    lines,
    256,
    threads,
    nullptr,
    [&](std::int64_t lo, std::int64_t hi, int)
    {
      for (std::int64_t l = lo; l < hi; ++l)
      {
        const std::size_t ib = static_cast<std::size_t>(l % g.Dims[b]);
        const std::size_t ic = static_cast<std::size_t>(l / g.Dims[b]);
        body(ib * stride[b] + ic * stride[c], stride[a], g.Dims[a]);
      }
    });
}

// code[p] = min(code[p], the run of domain voxels through p along axis a), per line.
void ShortestRuns(const LabelGrid& grid, int a, int threads, std::vector<std::uint8_t>& code)
{
  ForEachLine(grid.Geometry,
    a,
    threads,
    [&](std::size_t first, std::size_t stride, int length)
    {
      int i = 0;
      while (i < length)
      {
        if (grid.Material[first + i * stride] == Outside)
        {
          ++i;
          continue;
        }
        int end = i;
        while (end < length && grid.Material[first + end * stride] != Outside)
        {
          ++end;
        }
        const auto run = static_cast<std::uint8_t>(std::min(end - i, ThicknessClamp));
        for (; i < end; ++i)
        {
          std::uint8_t& c = code[first + i * stride];
          c = std::min(c, run);
        }
      }
    });
}
} // namespace

int ClusterForThickness(int t)
{
  const double m = std::pow(t / ClustersAcross, 3.0);
  return static_cast<int>(
    std::clamp<double>(std::round(m), SmallestMinimumCluster, LargestMinimumCluster));
}

std::vector<std::uint8_t> MinimumClusterSizes(const LabelGrid& grid, int threads)
{
  std::vector<std::uint8_t> code(grid.Material.size(), ThicknessClamp);
  for (int a = 0; a < 3; ++a)
  {
    ShortestRuns(grid, a, threads, code);
  }
  const std::vector<std::uint8_t> single = SingleLabelComponents(grid);
  std::uint8_t table[ThicknessClamp + 1];
  for (int t = 0; t <= ThicknessClamp; ++t)
  {
    table[t] = static_cast<std::uint8_t>(ClusterForThickness(t));
  }
  for (std::size_t p = 0; p < code.size(); ++p)
  {
    code[p] = grid.Material[p] == Outside ? 0 : single[p] ? table[code[p]] : LargestMinimumCluster;
  }
  return code;
}
} // namespace cvd
} // namespace voxeltet
