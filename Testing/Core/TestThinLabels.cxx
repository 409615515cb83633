// Thin labels inside a thick one at a coarse budget (issue 12, Documentation/Algorithm.md
// section 3, the budget's cap graded near thin labels).
#include "Common/MeshValidity.h"
#include "Common/Misclassification.h"
#include "SampleMeshes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace voxeltet;

namespace
{
/// A block of label 1 (52^3 voxels in a 60^3 image) cut through its centre by a wall of label 2,
/// 1.6 voxels thick (the voxel centres within 0.8 of the plane: runs of 2 along z), its normal
/// (0.3, 0.2, 1) off every grid axis: 4866 voxels.
LabelGrid BlockWithWall()
{
  return MakeCentredGrid({ 60, 60, 60 },
    [](double x, double y, double z) -> long long
    {
      if (std::abs(x) > 26 || std::abs(y) > 26 || std::abs(z) > 26)
        return 0;
      const double d = (0.3 * x + 0.2 * y + z) / std::sqrt(0.3 * 0.3 + 0.2 * 0.2 + 1.0);
      return std::abs(d) <= 0.8 ? 2 : 1;
    });
}
} // namespace

// At N = 150 the mean cluster is 937 voxels and the budget's cap where labels meet 750 voxels,
// clusters 9.1 voxels across: the wall, 2 voxels thick along z, is under a quarter of that. With
// that cap everywhere (session 17) the wall's sites lay one per cluster on its faces and the mesh
// kept 87.5 of its 4866 voxels' volume (-98.2 %, 61 of its voxels in its tets; the block +2.4 %,
// min dihedral 25.2 deg). Graded near the wall from clusters twice its thickness across up to the
// cap (GradeJunctionCaps): 919.0 (-81.1 %, 497 voxels in its tets), at a cost elsewhere at this
// tiny budget: the block -9.3 %, min dihedral 17.1 deg. With the late rescue to 18 deg (session
// 18, merged after): 810.4 (-83.3 %, 440 voxels), the block -7.5 %, 18.1 deg.
TEST(ThinLabels, AWallInsideAThickLabelKeepsTetsAtACoarseBudget)
{
  const LabelGrid grid = BlockWithWall();
  ASSERT_EQ(grid.NumberOfMaterials(), 2);
  const DualResult dual = MakeDualMesh(grid, 150);
  FlipOptimizerParameters p;
  p.NumberOfThreads = 1;
  const FlipOptimizerResult r = OptimiseDual(dual, grid, p);
  ASSERT_NE(r.Reason, StopReason::Error) << r.Message;
  EXPECT_TRUE(CheckTetMesh(r.Mesh).Valid()) << CheckTetMesh(r.Mesh).Summary();
  const MeshLabelAgreement a = MeasureLabelAgreement(grid, r.Mesh, 1);
  const LabelAgreement& wall = a.Labels[1];
  std::printf("wall: %zu voxels, mesh volume %.1f against %.1f (%.1f %%), %zu of its voxels in "
              "its tets; block %.2f %%; min dihedral %.2f deg\n",
    wall.Voxels,
    wall.MeshVolume,
    wall.VoxelVolume,
    100 * wall.VolumeError,
    wall.VoxelsRight,
    100 * a.Labels[0].VolumeError,
    r.After.Q1.Min);
  EXPECT_EQ(wall.Voxels, 4866u);
  EXPECT_GT(wall.MeshVolume, 0.12 * wall.VoxelVolume); // 0.018 with the cap everywhere
  EXPECT_GT(wall.VoxelsRight, 250u);                   // 61 with the cap everywhere
  EXPECT_LT(std::abs(a.Labels[0].VolumeError), 0.15);
  EXPECT_GT(r.After.Q1.Min, 12.0);
}
