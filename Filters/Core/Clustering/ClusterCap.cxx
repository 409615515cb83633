// The per-voxel cap of the clustering's density (see ClusterCap.h).
#include "Clustering/ClusterCap.h"

#include "Common/Parallel.h"

#include <algorithm>
#include <cmath>

namespace voxeltet
{
namespace cvd
{
namespace
{
// A voxel within this many voxels (Chebyshev) of a face between two labels keeps the cap of 24.
constexpr int FaceReach = 2;
// The low 7 bits of a voxel's code hold its thickness (runs clamped here), the high bit "near a
// face between two labels".
constexpr int ThicknessClamp = 127;
constexpr std::uint8_t NearFace = 0x80;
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

// Marks NearFace on the domain voxels that have a 6-neighbour of another label.
void MarkLabelFaces(const LabelGrid& grid, int threads, std::vector<std::uint8_t>& code)
{
  const GridGeometry& g = grid.Geometry;
  ParallelFor(0,
    static_cast<std::int64_t>(g.NumberOfVoxels()),
    1 << 14,
    threads,
    nullptr,
    [&](std::int64_t lo, std::int64_t hi, int)
    {
      for (std::int64_t q = lo; q < hi; ++q)
      {
        const std::size_t p = static_cast<std::size_t>(q);
        const std::int32_t m = grid.Material[p];
        if (m == Outside)
        {
          continue;
        }
        int ijk[3];
        g.IJK(p, ijk[0], ijk[1], ijk[2]);
        const std::size_t stride[3] = {
          1, static_cast<std::size_t>(g.Dims[0]), static_cast<std::size_t>(g.Dims[0]) * g.Dims[1]
        };
        for (int a = 0; a < 3; ++a)
        {
          const bool lower = ijk[a] > 0, upper = ijk[a] + 1 < g.Dims[a];
          const std::int32_t below = lower ? grid.Material[p - stride[a]] : Outside;
          const std::int32_t above = upper ? grid.Material[p + stride[a]] : Outside;
          if ((below != Outside && below != m) || (above != Outside && above != m))
          {
            code[p] |= NearFace;
            break;
          }
        }
      }
    });
}

// Spreads NearFace by FaceReach voxels along axis a (three axes: the Chebyshev ball).
void SpreadNearFace(const GridGeometry& g, int a, int threads, std::vector<std::uint8_t>& code)
{
  ForEachLine(g,
    a,
    threads,
    [&](std::size_t first, std::size_t stride, int length)
    {
      std::vector<std::uint8_t> near(static_cast<std::size_t>(length));
      for (int i = 0; i < length; ++i)
      {
        near[i] = code[first + i * stride] & NearFace;
      }
      for (int i = 0; i < length; ++i)
      {
        const int lo = std::max(0, i - FaceReach), hi = std::min(length - 1, i + FaceReach);
        for (int j = lo; j <= hi; ++j)
        {
          code[first + i * stride] |= near[j];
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
  if (grid.NumberOfMaterials() > 1)
  {
    MarkLabelFaces(grid, threads, code);
    for (int a = 0; a < 3; ++a)
    {
      SpreadNearFace(grid.Geometry, a, threads, code);
    }
  }
  std::uint8_t table[ThicknessClamp + 1];
  for (int t = 0; t <= ThicknessClamp; ++t)
  {
    table[t] = static_cast<std::uint8_t>(ClusterForThickness(t));
  }
  for (std::size_t p = 0; p < code.size(); ++p)
  {
    code[p] = grid.Material[p] == Outside ? 0
              : (code[p] & NearFace)      ? LargestMinimumCluster
                                          : table[code[p] & ThicknessClamp];
  }
  return code;
}
} // namespace cvd
} // namespace voxeltet
