// The per-voxel cap of the clustering's density (see ClusterCap.h).
#include "Clustering/ClusterCap.h"

#include "Common/Parallel.h"
#include "Density/DistanceTransform.h"
#include "Density/LabelComponents.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace voxeltet
{
namespace cvd
{
namespace
{
// The shortest axis run through a voxel is clamped here.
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

// Squared distance in voxel steps from each voxel centre to the nearest centre of a voxel
// outside the domain, the image's frame counting as outside (as it ends the runs).
std::vector<float> SquaredDepth(const LabelGrid& grid, int threads)
{
  GridGeometry steps = grid.Geometry;
  steps.Spacing = { 1.0, 1.0, 1.0 };
  std::vector<std::uint8_t> outside(grid.Material.size());
  for (std::size_t p = 0; p < outside.size(); ++p)
  {
    outside[p] = grid.Material[p] == Outside;
  }
  std::vector<float> depth;
  std::vector<std::uint32_t> nearest;
  SiteDistanceTransform(steps, outside, threads, depth, nearest);
  const auto& dims = steps.Dims;
  for (std::size_t p = 0; p < depth.size(); ++p)
  {
    int ijk[3];
    steps.IJK(p, ijk[0], ijk[1], ijk[2]);
    for (int a = 0; a < 3; ++a)
    {
      const float frame = static_cast<float>(std::min(ijk[a] + 1, dims[a] - ijk[a]));
      depth[p] = std::min(depth[p], frame * frame);
    }
  }
  return depth;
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
  const GridGeometry& g = grid.Geometry;
  const std::vector<std::uint8_t> single = SingleLabelComponents(grid);
  std::vector<std::uint8_t> code(grid.Material.size(), 0);
  if (std::find(single.begin(), single.end(), std::uint8_t{ 1 }) == single.end())
  {
    for (std::size_t p = 0; p < code.size(); ++p) // labels meet in every component (the atlases)
    {
      code[p] = grid.Material[p] == Outside ? 0 : JunctionMinimumCluster;
    }
    return code;
  }
  std::vector<std::uint8_t> runs(grid.Material.size(), ThicknessClamp);
  for (int a = 0; a < 3; ++a)
  {
    ShortestRuns(grid, a, threads, runs);
  }
  int thick = 1; // the thinnest run that takes the largest cap (12)
  while (ClusterForThickness(thick) < LargestMinimumCluster)
  {
    ++thick;
  }
  // A ball deeper than thick / 2 holds runs of at least thick through its centre, so the balls
  // that can set a thinner thickness lie within that radius of the voxel.
  const int reach = thick / 2;
  std::vector<std::array<int, 3>> offsets;
  for (int k = -reach; k <= reach; ++k)
    for (int j = -reach; j <= reach; ++j)
      for (int i = -reach; i <= reach; ++i)
        if (i * i + j * j + k * k < reach * reach)
          offsets.push_back({ i, j, k });
  const std::vector<float> depth = SquaredDepth(grid, threads);
  ParallelFor(0,
    static_cast<std::int64_t>(code.size()),
    4096,
    threads,
    nullptr,
    [&](std::int64_t lo, std::int64_t hi, int)
    {
      for (std::size_t p = static_cast<std::size_t>(lo); p < static_cast<std::size_t>(hi); ++p)
      {
        if (grid.Material[p] == Outside)
        {
          continue;
        }
        if (!single[p])
        {
          code[p] = JunctionMinimumCluster;
          continue;
        }
        // The thickness: the longest of the shortest runs through the centres of the inscribed
        // balls (no outside voxel centre within) that hold p. At p itself a layer tangent to a
        // grid plane has short runs in a thick part (the torus's tube, 25 voxels across).
        int t = runs[p];
        int ijk[3];
        g.IJK(p, ijk[0], ijk[1], ijk[2]);
        for (std::size_t o = 0; o < offsets.size() && t < thick; ++o)
        {
          const int i = ijk[0] + offsets[o][0], j = ijk[1] + offsets[o][1],
                    k = ijk[2] + offsets[o][2];
          if (i < 0 || j < 0 || k < 0 || i >= g.Dims[0] || j >= g.Dims[1] || k >= g.Dims[2])
          {
            continue;
          }
          const std::size_t c = g.Index(i, j, k);
          const int d2 = offsets[o][0] * offsets[o][0] + offsets[o][1] * offsets[o][1] +
                         offsets[o][2] * offsets[o][2];
          if (depth[c] > d2)
          {
            t = std::max<int>(t, runs[c]);
          }
        }
        code[p] = static_cast<std::uint8_t>(ClusterForThickness(t));
      }
    });
  return code;
}
} // namespace cvd
} // namespace voxeltet
