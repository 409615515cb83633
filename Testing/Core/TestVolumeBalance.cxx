// The material volume balance (Flips/VolumeBalance.h, Documentation/Algorithm.md section 5.2):
// boundary and interface vertices move by the least displacement that gives every material its
// target volume, every move guarded. Issue 11: the per-label volume error of thin labels.
#include "Common/MeshValidity.h"
#include "Flips/SurfaceFitting.h"
#include "Flips/TetTopology.h"
#include "Flips/VertexConstraint.h"
#include "Flips/VolumeBalance.h"
#include "SampleMeshes.h"

#include <gtest/gtest.h>

#include <cstdio>

#include <algorithm>
#include <cmath>

using namespace voxeltet;

namespace
{
std::vector<double> Volumes(const TetMesh& mesh, std::size_t count)
{
  std::vector<double> v(count, 0.0);
  for (std::size_t t = 0; t < mesh.NumberOfTets(); ++t)
  {
    const auto& tet = mesh.Tets[t];
    const Vec3& a = mesh.Points[tet[0]];
    v[mesh.Material[t]] += std::abs(Dot(Sub(mesh.Points[tet[1]], a),
                             Cross(Sub(mesh.Points[tet[2]], a), Sub(mesh.Points[tet[3]], a)))) /
                           6;
  }
  return v;
}

double LargestError(const std::vector<double>& volume, const std::vector<double>& target)
{
  double e = 0;
  for (std::size_t m = 0; m < target.size(); ++m)
    e = std::max(e, std::abs(volume[m] - target[m]) / target[m]);
  return e;
}

/// Three labels of 40^3 unit voxels: a layer two voxels thick (|z| < 1) between two blocks, in
/// a box of 30 x 30 x 30 voxels.
LabelGrid Sandwich()
{
  return MakeCentredGrid({ 40, 40, 40 },
    [](double x, double y, double z) -> long long
    {
      if (std::abs(x) > 15 || std::abs(y) > 15 || std::abs(z) > 15)
        return 0;
      return std::abs(z) < 1 ? 2 : z > 0 ? 1 : 3;
    });
}
} // namespace

// A planar interface (the Kuhn cube, material 0 where x < 0): asked for 10 % more of material 0,
// the balance moves the surface until both volumes are within 0.1 % of their targets, and the
// mesh stays valid.
TEST(VolumeBalance, KuhnCubeReachesItsTargetVolumes)
{
  const TetMesh mesh = MakeKuhnGrid(8, 0.2, 7);
  TetTopology topo(mesh);
  const std::vector<double> before = Volumes(mesh, 2);
  const std::vector<double> target{ 1.1 * before[0], before[1] - 0.1 * before[0] };
  VolumeBalanceParameters p;
  p.Floor = 0; // any positive tet: the test is about the volumes
  p.MaximumOffset = 0.25;
  p.Tolerance = 0; // the targets themselves, not a band around them
  const VolumeBalanceResult r =
    BalanceMaterialVolumes(topo, target, DeriveVertexClasses(topo, nullptr), p);
  const TetMesh after = topo.ToMesh();
  EXPECT_TRUE(CheckTetMesh(after).Valid());
  EXPECT_GT(LargestError(before, target), 0.09);
  EXPECT_LT(LargestError(Volumes(after, 2), target), 1e-3);
  EXPECT_LT(r.ErrorAfter, 1e-3);
  EXPECT_FALSE(r.Moved.empty());
  // No vertex further than MaximumOffset from where it was.
  for (std::size_t v = 0; v < mesh.Points.size(); ++v)
    EXPECT_LE(Distance(mesh.Points[v], after.Points[v]), p.MaximumOffset + 1e-12);
}

// A layer two voxels thick between two blocks, through the optimizer at 600 vertices: the dual
// and the smooth target shrink the labels; with the balance every label is within 0.6 % of its
// voxels' volume (the band of 0.5 %) (without it a label is off by 1.58 %; until session 17 the
// layer by 2.3 %, the blocks by 1.7 and 2.6 %), the mesh valid, its worst tet no worse than min(the
// unbalanced mesh's worst, the fit's floor), and the same at 1 and 2 threads.
TEST(VolumeBalance, ThinLayerGetsItsVoxelVolume)
{
  const LabelGrid grid = Sandwich();
  const DualResult dual = MakeDualMesh(grid, 600);
  ASSERT_GT(dual.Mesh.NumberOfTets(), 0u);
  const std::vector<double> target = MaterialVoxelVolumes(grid);
  FlipOptimizerParameters p;
  p.NumberOfThreads = 1;
  const FlipOptimizerResult balanced = OptimiseDual(dual, grid, p);
  p.BalanceVolumes = false;
  const FlipOptimizerResult plain = OptimiseDual(dual, grid, p);
  for (const FlipOptimizerResult* r : { &balanced, &plain })
    EXPECT_TRUE(CheckTetMesh(r->Mesh).Valid());
  const std::vector<double> off = Volumes(plain.Mesh, target.size());
  const int layer = 1; // material indices follow the labels 1, 2, 3
  std::printf(
    "without the balance: layer off by %.2f %%, largest %.2f %%; with it largest %.2f %%\n",
    100 * std::abs(off[layer] - target[layer]) / target[layer],
    100 * LargestError(off, target),
    100 * LargestError(Volumes(balanced.Mesh, target.size()), target));
  // Without the balance some label is off by more than the band: until session 17 the layer by
  // 2.3 %; with the clustering's budget cap where labels meet (issue 12) the layer by 0.64 %
  // and the largest 1.58 % (with the balance 0.50 %).
  EXPECT_GT(LargestError(off, target), 0.012) << "the labels without the balance";
  EXPECT_LT(LargestError(Volumes(balanced.Mesh, target.size()), target), 0.006); // the band
  EXPECT_GT(balanced.BalanceMoves, 0u);
  EXPECT_LT(balanced.VolumeErrorAfter, balanced.VolumeErrorBefore);
  EXPECT_GE(balanced.After.Q1.Min,
    std::min(plain.After.Q1.Min, SurfaceFit::FloorFraction * p.TargetQuality) - 1e-9);
  p.BalanceVolumes = true;
  p.NumberOfThreads = 2;
  EXPECT_EQ(OptimiseDual(dual, grid, p).Mesh.Points, balanced.Mesh.Points);
}

// Many labels meeting at a low N (issue 12's common case, session 15): a block of 5 x 5 x 5
// cells of 6 voxels, each one of 24 labels, at 400 vertices (a mean cluster of 68 voxels, about
// three per cell): 207 of the 400 vertices are corners. The balance moves the corners too: the
// median per-label volume error goes 6.69 -> 1.11 % (min dihedral 6.51 deg); with the corners
// fixed (before session 15) 6.69 -> 3.04 % (54 moves, min dihedral 0.41 deg).
TEST(VolumeBalance, ManyLabelsAtLowVertexCount)
{
  const LabelGrid grid = MakeCentredGrid({ 36, 36, 36 },
    [](double x, double y, double z) -> long long
    {
      if (std::abs(x) > 15 || std::abs(y) > 15 || std::abs(z) > 15)
        return 0;
      const auto cell = [](double c) { return static_cast<unsigned>((c + 15) / 6); };
      const unsigned h = (cell(x) * 73856093u) ^ (cell(y) * 19349663u) ^ (cell(z) * 83492791u);
      return 1 + static_cast<long long>((h * 2654435761u >> 7) % 24);
    });
  const DualResult dual = MakeDualMesh(grid, 400);
  ASSERT_GT(dual.Mesh.NumberOfTets(), 0u);
  FlipOptimizerParameters p;
  p.NumberOfThreads = 1;
  const FlipOptimizerResult r = OptimiseDual(dual, grid, p);
  EXPECT_TRUE(CheckTetMesh(r.Mesh).Valid());
  std::size_t corners = 0;
  for (VertexClass c : dual.VertexClasses)
    corners += c == VertexClass::Point;
  EXPECT_GT(2 * corners, dual.VertexClasses.size()) << "the case has lost its point";
  EXPECT_GT(r.VolumeErrorBefore, 0.05);
  EXPECT_LT(r.VolumeErrorAfter, 0.02);
}
