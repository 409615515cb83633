// Patch vertices that slide on the boundary stay on it (Documentation/Algorithm.md section 5,
// "volume-keeping slides"): a slide keeps its star's volumes by a correction along their
// gradients, and a slide across a ridge of the patch, which turns with it, is refused rather
// than corrected off the surface. The case: a cube of 50 voxels cut by a wall two voxels thick
// (a second label) across its middle, at 300 vertices, so its triangles are about 8 voxels long
// and its patch vertices sit on the cube's edges. Before the bound, slides across the edges
// took patch vertices 8.6 voxels out of the cube and 20 % of its voxels were misclassified.
#include "Common/MeshValidity.h"
#include "Common/Misclassification.h"
#include "Flips/FlipOptimizer.h"
#include "SampleMeshes.h" // Testing/Common

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

using namespace voxeltet;

namespace
{
constexpr double Half = 25; // the cube's half side (voxels): its voxel faces are at +-25

LabelGrid WallAcrossACube()
{
  return MakeCentredGrid({ 60, 60, 60 },
    [](double x, double y, double z) -> long long
    {
      if (std::abs(x) > Half || std::abs(y) > Half || std::abs(z) > Half)
        return 0;
      return std::abs(z) < 1 ? 2 : 1;
    });
}

/// How far the mesh reaches beyond the cube's voxel faces (voxels; 0 inside).
double FarthestOutside(const TetMesh& mesh)
{
  double out = 0;
  for (const Vec3& p : mesh.Points)
    for (int a = 0; a < 3; ++a)
      out = std::max(out, std::abs(p[a]) - Half);
  return out;
}
} // namespace

// Measured: 5.19 voxels beyond the cube's faces at most (8.57 without the bound), 13.91 % of the
// voxels misclassified (20.10 %).
TEST(SurfaceSlides, PatchVerticesStayOnACubeCutByAWall)
{
  const LabelGrid grid = WallAcrossACube();
  const DualResult dual = MakeDualMesh(grid, 300);
  ASSERT_GT(dual.Mesh.NumberOfTets(), 0u);
  EXPECT_LE(FarthestOutside(dual.Mesh), 0.5); // the dual's boundary is on the voxel faces
  FlipOptimizerParameters p;
  p.NumberOfThreads = 1;
  const FlipOptimizerResult r = OptimiseDual(dual, grid, p);
  ASSERT_NE(r.Reason, StopReason::Error) << r.Message;
  EXPECT_TRUE(CheckTetMesh(r.Mesh).Valid()) << CheckTetMesh(r.Mesh).Summary();
  const MeshLabelAgreement a = MeasureLabelAgreement(grid, r.Mesh, 1);
  std::printf("wall across a cube, N 300: farthest vertex %.2f voxels beyond the cube, %.2f %% "
              "misclassified, min dihedral %.2f deg\n",
    FarthestOutside(r.Mesh),
    100 * a.Misclassification,
    r.After.Q1.Min);
  EXPECT_LT(FarthestOutside(r.Mesh), 6.0);
  EXPECT_LT(a.Misclassification, 0.17);
}
