// The worst tets where materials meet (issue 12, Documentation/Algorithm.md section 5): a ragged
// multi-label volume, whose dual at a low vertex count has junction-curve and corner vertices
// nearly everywhere, as the atlases' have.
#include "Common/MeshValidity.h"
#include "SampleMeshes.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <utility>

using namespace voxeltet;

namespace
{
/// Twelve labels in an ellipsoid of 56 x 44 x 36 voxels: the Voronoi cells of twelve seeds,
/// their distances perturbed by a product of sines (ragged interfaces), and holes of the
/// background where another one is high.
LabelGrid Ragged(std::uint32_t seed)
{
  std::array<std::array<double, 3>, 12> sites{};
  std::uint32_t state = seed;
  const auto next = [&state]
  {
    state = state * 1664525u + 1013904223u;
    return (state >> 8) / double(1u << 24);
  };
  for (auto& s : sites)
    for (double& c : s)
      c = -20 + 40 * next();
  return MakeCentredGrid({ 64, 64, 64 },
    [sites](double x, double y, double z) -> long long
    {
      if ((x / 28) * (x / 28) + (y / 22) * (y / 22) + (z / 18) * (z / 18) >= 1)
        return 0;
      if (std::sin(0.45 * x + 1) * std::sin(0.5 * y + 2) * std::sin(0.4 * z + 3) > 0.55)
        return 0;
      long long best = 0;
      double least = INFINITY;
      for (std::size_t k = 0; k < sites.size(); ++k)
      {
        const double dx = x - sites[k][0], dy = y - sites[k][1], dz = z - sites[k][2];
        const double d =
          dx * dx + dy * dy + dz * dz +
          60 * std::sin(0.7 * x + k) * std::sin(0.6 * y + 2 * k) * std::sin(0.8 * z + 3 * k);
        if (d < least)
        {
          least = d;
          best = static_cast<long long>(k) + 1;
        }
      }
      return best;
    });
}

/// The optimizer (defaults, `threads`) on the dual of grid at n vertices, its mesh checked.
FlipOptimizerResult OptimiseRagged(const LabelGrid& grid, int n, int threads)
{
  const DualResult dual = MakeDualMesh(grid, n);
  FlipOptimizerParameters p;
  p.NumberOfThreads = threads;
  FlipOptimizerResult r = OptimiseDual(dual, grid, p);
  EXPECT_NE(r.Reason, StopReason::Error) << r.Message;
  EXPECT_TRUE(CheckTetMesh(r.Mesh).Valid()) << CheckTetMesh(r.Mesh).Summary();
  return r;
}
} // namespace

// Section 5, the constraint model and the boundary peel: on these duals nearly every vertex of
// a flat tet is a corner or a curve vertex; those that reached their patch or curve in the
// enhancement, or that the mesher's class held above the mesh's, move now, and flat boundary
// tets the image does not support go beyond the peels' budgets below a quarter of the target.
// Before that, seed 3 at N 600 ended at 6.03 deg (3 tets below 12 deg) and seed 4 at N 800 at
// 7.36 deg (2); after it at 20.66 and 20.07 deg.
TEST(JunctionQuality, RaggedLabelsReachFifteenDegreesAtLowN)
{
  for (const auto& [seed, n] : { std::pair<std::uint32_t, int>{ 3u, 600 }, { 4u, 800 } })
  {
    const LabelGrid grid = Ragged(seed);
    const FlipOptimizerResult one = OptimiseRagged(grid, n, 1);
    std::cout << "seed " << seed << " N " << n << ": min dihedral " << one.Before.Q1.Min << " -> "
              << one.After.Q1.Min << " deg, tets below 12 deg " << one.Before.Below12 << " -> "
              << one.After.Below12 << ", mean Q4 " << one.After.Q4.Mean << "\n";
    EXPECT_GT(one.After.Q1.Min, 15.0);
    EXPECT_EQ(one.After.Below12, 0u);
    const FlipOptimizerResult two = OptimiseRagged(grid, n, 2);
    EXPECT_EQ(two.Mesh.Tets, one.Mesh.Tets);
    EXPECT_EQ(two.Mesh.Points, one.Mesh.Points);
  }
}

// Section 5, the rescue: a tet below 6 deg may be peeled, relocated or contracted at the cost
// of a few misclassified voxels (each step at most two mean tets' voxels, the run 0.1 % of the
// domain's), and the mean-quality sweep moves patch vertices freely on its budget. Before
// (session-14 head), seed 2 at N 800 ended at 5.78 deg (1 / 3 tets below 6 / 12 deg) and seed 3
// at N 300 at 7.14 deg (0 / 1); after it at 19.80 and 17.37 deg, none below 12. Over the 32 runs
// of seeds 1-8 at N 300 / 400 / 600 / 800, tets below 12 deg summed 10 -> 1.
TEST(JunctionQuality, RaggedLabelsRescueTheirWorstTets)
{
  for (const auto& [seed, n] : { std::pair<std::uint32_t, int>{ 2u, 800 }, { 3u, 300 } })
  {
    const FlipOptimizerResult r = OptimiseRagged(Ragged(seed), n, 1);
    std::cout << "seed " << seed << " N " << n << ": min dihedral " << r.After.Q1.Min
              << " deg, tets below 6 / 12 deg " << r.After.Below6 << " / " << r.After.Below12
              << ", mean Q4 " << r.After.Q4.Mean << "\n";
    EXPECT_GT(r.After.Q1.Min, 15.0);
    EXPECT_EQ(r.After.Below12, 0u);
  }
}
