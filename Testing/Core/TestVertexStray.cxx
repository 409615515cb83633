// Vertices off the object (issue 13, Documentation/Algorithm.md section 5, "slides off the
// object"): through the core chain (density -> clustering -> dual -> optimizer, the defaults, one
// thread), no mesh vertex ends far from the domain's voxels. The case: a thick C, an annulus
// (radii 8 and 20 voxels, 24 thick) with a wedge cut out, at N 40, 50 and 70: the dual's
// boundary triangles across its concave inner wall are chords through the hole, and patch
// vertices slid along them, their volumes kept, into the hole (VertexSmoother's slides; the
// dual's vertices are within a voxel of the C).
#include "Common/MeshValidity.h"
#include "Common/Vec3.h"
#include "Flips/FlipOptimizer.h"
#include "SampleMeshes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

using namespace voxeltet;

namespace
{
LabelGrid MakeThickC()
{
  return MakeCentredGrid({ 64, 64, 40 },
    [](double x, double y, double z)
    {
      const double r = std::hypot(x, y);
      const bool wedge = std::abs(std::atan2(y, x)) <= 0.35;
      return r >= 8 && r <= 20 && std::abs(z) < 12 && !wedge ? 1 : 0;
    });
}

/// The largest distance of a mesh vertex from the nearest domain voxel centre (voxels of unit
/// size).
double LargestStray(const TetMesh& mesh, const LabelGrid& grid)
{
  const GridGeometry& g = grid.Geometry;
  std::vector<Vec3> centres;
  for (int k = 0; k < g.Dims[2]; ++k)
    for (int j = 0; j < g.Dims[1]; ++j)
      for (int i = 0; i < g.Dims[0]; ++i)
        if (grid.Material[g.Index(i, j, k)] != Outside)
          centres.push_back(g.ToWorld(g.Centre(i, j, k)));
  double largest = 0;
  for (const Vec3& p : mesh.Points)
  {
    double nearest = HUGE_VAL;
    for (const Vec3& c : centres)
      nearest = std::min(nearest, SquaredDistance(p, c));
    largest = std::max(largest, std::sqrt(nearest));
  }
  return largest;
}
} // namespace

// Measured (largest vertex distance from the C's voxel centres, voxels), dual / optimised before
// the bound of KeepsNearDomain / after: N 40 0.98 / 4.68 / 2.39, N 50 0.72 / 4.26 / 2.06, N 70
// 0.98 / 5.39 / 2.05 (min dihedral 20.6-22.5 deg before, 22.0-22.6 after). The bound allows a
// smoother's move 2 voxels (the fit's radius); the fit's and the balance's own moves add a little.
// Re-set 2.5 -> 3.0 on the merge with helper q5k's rescue (session 15: the peels, relocations and
// contractions of tets below 6 deg may cost a few voxels, and the mean-quality sweep moves patch
// vertices): 2.78 / 2.87 / 2.07 voxels at N 40 / 50 / 70 (2.39 / 2.06 / 2.05 without it).
TEST(VertexStray, TheThickCsVerticesStayNearItsVoxels)
{
  const LabelGrid grid = MakeThickC();
  for (int n : { 40, 50, 70 })
  {
    const DualResult dual = MakeDualMesh(grid, n);
    ASSERT_FALSE(dual.Mesh.Tets.empty()) << dual.Message;
    FlipOptimizerParameters fp;
    fp.NumberOfThreads = 1;
    const FlipOptimizerResult optimized = OptimiseDual(dual, grid, fp);
    ASSERT_TRUE(CheckTetMesh(optimized.Mesh).Valid()) << CheckTetMesh(optimized.Mesh).Summary();
    const double before = LargestStray(dual.Mesh, grid);
    const double after = LargestStray(optimized.Mesh, grid);
    std::cout << "thick C N " << n << ": largest vertex distance from the voxels, dual " << before
              << ", optimised " << after << " voxels; min dihedral " << optimized.After.Q1.Min
              << " deg\n";
    EXPECT_LE(before, 1.5);
    EXPECT_LE(after, 3.0);
    EXPECT_GE(optimized.After.Q1.Min, 18.0);
  }
}
