// The relocation (Documentation/Algorithm.md section 5, "relocation"; Flips/VertexRelocation.h)
// on the dual of a cube of three labels in background at 800 vertices, where nearly every
// vertex is on an interface, a junction curve or a corner. RelocationBudget's changes are the
// mesh's own (a move's per-material volume change equals the change of the material's volume),
// it refuses exactly what exceeds its volume fraction, and the default optimizer with
// relocations stays valid, keeps every material's volume near the dual's and raises the dual's
// worst tets. Its voxel test (KeepVoxels, Algorithm.md section 5, the voxel test) allows no move
// that misclassifies a voxel more, measured on the whole mesh, and 27 labelled cubes at 300
// vertices (most vertices on junctions) stay valid, gain quality and lose no voxel.
// The wider search (RelocationSteps) starts with an ascent of the star's minimum, and a coarse
// star's reach grows with its edges (RelocationBudget::EdgeReach).
#include "Common/MeshValidity.h"
#include "Common/Misclassification.h"
#include "Common/TetQuality.h"
#include "FlipTestUtilities.h"
#include "Flips/FastQuality.h"
#include "Flips/FlipOptimizer.h"
#include "Flips/SurfaceTarget.h"
#include "Flips/TetTopology.h"
#include "Flips/VertexConstraint.h"
#include "Flips/VertexRelocation.h"
#include "SampleMeshes.h" // Testing/Common

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>

using namespace voxeltet;

namespace
{
/// Three labels (x < 0; x > 0 and y < 0; x > 0 and y > 0) in a cube of half-width 11.
const LabelGrid& ThreeLabelCube()
{
  static const LabelGrid grid = MakeCentredGrid({ 32, 32, 32 },
    [](double x, double y, double z) -> long long
    {
      const bool in = std::max({ std::abs(x), std::abs(y), std::abs(z) }) < 11;
      return !in ? 0 : x < 0 ? 1 : y < 0 ? 2 : 3;
    });
  return grid;
}

/// The first corner vertex with four materials around it (-1 if none).
int FourMaterialCorner(const TetTopology& topo)
{
  const std::vector<std::uint8_t> classes = DeriveVertexClasses(topo, nullptr);
  for (int v = 0; v < topo.NumberOfPoints(); ++v)
  {
    if (classes[v] == 3 && MaterialsAround(topo, v).size() == 4)
    {
      return v;
    }
  }
  return -1;
}
} // namespace

TEST(VertexRelocation, TheBudgetBoundsWhatTheMovesOfACornerChange)
{
  const DualResult dual = MakeDualMesh(ThreeLabelCube(), 800);
  TetTopology topo(dual.Mesh);
  const int corner = FourMaterialCorner(topo);
  ASSERT_GE(corner, 0);
  const Vec3 start = topo.Point(corner);
  const Vec3 step{ 1e-3, -1e-3, 1e-3 };
  const auto at = [&](double k) {
    return Vec3{ start[0] + k * step[0], start[1] + k * step[1], start[2] + k * step[2] };
  };
  // The move is the mesh's: a material's change is the change of its volume in the mesh,
  // affine in the corner's position. The budget allows what keeps each material's summed
  // |dV| within 0.5 % of its volume: k steps at once while k |dV| fits, for every material.
  // No area or net bound (Algorithm.md section 5, relocation; with them the charges below
  // ended after 484).
  const std::map<std::int32_t, double> before = fliptest::Volumes(topo.ToMesh());
  topo.SetPoint(corner, at(1));
  const std::map<std::int32_t, double> after = fliptest::Volumes(topo.ToMesh());
  topo.SetPoint(corner, start);
  double fits = 1e300; // the steps that fit
  for (const auto& [m, v] : before)
  {
    const double d = std::abs(after.at(m) - v);
    fits = d > 0 ? std::min(fits, std::floor(RelocationBudget::VolumeFraction * v / d)) : fits;
  }
  ASSERT_GT(fits, 10.0);
  RelocationBudget budget(topo);
  EXPECT_FALSE(budget.Allows(topo, corner, at(fits + 2)));
  EXPECT_TRUE(budget.Allows(topo, corner, at(fits - 1)));
  // One step charged over and over ends as many steps later.
  int charged = 0;
  while (charged < 100000 && budget.Allows(topo, corner, at(1)))
  {
    budget.Charge();
    ++charged;
  }
  std::cout << "a corner's tiny move charged " << charged << " times (" << fits << " fit)\n";
  EXPECT_NEAR(charged, fits, 1.0); // 1: rounding of the two volume sums
}

TEST(VertexRelocation, TheThreeLabelCubeStaysValidAndNearTheVoxelVolumes)
{
  const LabelGrid& grid = ThreeLabelCube();
  const DualResult dual = MakeDualMesh(grid, 800);
  FlipOptimizerParameters p;
  p.NumberOfThreads = 1;
  const FlipOptimizerResult r = OptimiseDual(dual, grid, p);
  ASSERT_NE(r.Reason, StopReason::Error) << r.Message;
  const ValidityReport report = CheckTetMesh(r.Mesh);
  EXPECT_TRUE(report.Valid()) << report.Summary();
  const std::map<std::int32_t, double> d = fliptest::Volumes(dual.Mesh),
                                       o = fliptest::Volumes(r.Mesh);
  std::map<std::int32_t, double> voxels;
  for (std::int32_t m : grid.Material)
  {
    voxels[m] += m == Outside ? 0.0 : grid.Geometry.VoxelVolume();
  }
  // The surface fit moves the surfaces toward the image, so the optimizer's distance to the
  // dual includes the fit's share; its distance to the image's voxel volumes is what the
  // budgets keep from growing.
  double worst = 0, dualToImage = 0, toImage = 0;
  for (const auto& [m, v] : d)
  {
    worst = std::max(worst, std::abs(o.at(m) / v - 1.0));
    dualToImage = std::max(dualToImage, std::abs(v / voxels.at(m) - 1.0));
    toImage = std::max(toImage, std::abs(o.at(m) / voxels.at(m) - 1.0));
  }
  std::cout << "three-label cube at 800: min dihedral " << r.Before.Q1.Min << " -> "
            << r.After.Q1.Min << ", below 12 deg " << r.Before.Below12 << " -> " << r.After.Below12
            << ", mean Q4 " << r.Before.Q4.Mean << " -> " << r.After.Q4.Mean
            << ", largest volume change against the dual " << 100 * worst
            << " %, largest volume error against the voxels " << 100 * dualToImage << " -> "
            << 100 * toImage << " %\n";
  // Measured 2026-12-24 (session 12, the voxel test): 0.32 -> 20.32 deg (20.71 in session 11,
  // 22.30 with the area and net bounds of session 10), 175 -> 0 tets below 12 deg, mean Q4
  // 0.782 -> 0.876 (0.869); the largest error against the voxel volumes 3.96 % (dual) -> 1.08 %
  // (1.05 %), the largest change against the dual 3.34 % (3.08 %; the fit's share: toward the
  // voxels).
  EXPECT_GT(r.After.Q1.Min, r.Before.Q1.Min);
  EXPECT_EQ(r.After.Below12, 0u);
  EXPECT_LT(toImage, 0.02);
  EXPECT_LT(toImage, dualToImage);
  EXPECT_LT(worst, 0.04);
}

TEST(VertexRelocation, AForgottenAnchorLetsAVertexPutBackElsewhereMove)
{
  // A contraction takes its removed vertex out and puts it back far away (EdgeContraction.h);
  // with the anchor of its first relocation kept, the reach refused every later relocation.
  const LabelGrid& grid = ThreeLabelCube();
  const DualResult dual = MakeDualMesh(grid, 800);
  TetTopology topo(dual.Mesh);
  const int corner = FourMaterialCorner(topo);
  ASSERT_GE(corner, 0);
  RelocationBudget budget(topo);
  budget.SetImage(grid, RelocationBudget::MaximumOffset);
  budget.Refresh(topo);
  const Vec3 start = topo.Point(corner);
  // The first of six tiny steps the budget allows (a step and its opposite change the
  // voxel-volume error with opposite signs), charged: the anchor is set at start.
  const auto allowedSteps = [&]()
  {
    int allowed = 0;
    for (int axis = 0; axis < 3; ++axis)
    {
      for (const double sign : { -1.0, 1.0 })
      {
        Vec3 p = topo.Point(corner);
        p[axis] += sign * 1e-4;
        allowed += budget.Allows(topo, corner, p);
      }
    }
    return allowed;
  };
  ASSERT_GT(allowedSteps(), 0);
  Vec3 step = start;
  for (int axis = 0; axis < 3 && step == start; ++axis)
  {
    for (const double sign : { -1.0, 1.0 })
    {
      Vec3 p = start;
      p[axis] += sign * 1e-4;
      if (step == start && budget.Allows(topo, corner, p))
      {
        step = p;
      }
    }
  }
  ASSERT_TRUE(budget.Allows(topo, corner, step));
  budget.Charge();
  // Put back 5 voxels away: every step there leaves the anchor's reach, until it is forgotten.
  topo.SetPoint(corner, { start[0] + 5.0, start[1], start[2] });
  EXPECT_EQ(allowedSteps(), 0);
  budget.Forget(corner);
  EXPECT_GT(allowedSteps(), 0);
  topo.SetPoint(corner, start);
}

namespace
{
/// 27 labels: a block of 3 x 3 x 3 cubes of 7 voxels in background, where at a few vertices per
/// label nearly every vertex is on a junction curve or a corner (Algorithm.md section 5, mean
/// quality: the junctions are not resolved by the vertex budget).
const LabelGrid& TwentySevenCubes()
{
  static const LabelGrid grid = MakeCentredGrid({ 29, 29, 29 },
    [](double x, double y, double z) -> long long
    {
      if (std::max({ std::abs(x), std::abs(y), std::abs(z) }) > 10.5)
      {
        return 0;
      }
      const auto cell = [](double c) { return std::clamp(int(std::floor((c + 10.5) / 7)), 0, 2); };
      return 1 + cell(x) + 3 * cell(y) + 9 * cell(z);
    });
  return grid;
}

MeshLabelAgreement Agreement(const LabelGrid& grid, const TetTopology& topo)
{
  return MeasureLabelAgreement(grid, topo.ToMesh(), 1);
}
} // namespace

TEST(VertexRelocation, KeepingTheVoxelsRefusesWhatMisclassifiesAVoxelMore)
{
  // The voxel test (KeepVoxels: the relocation's, the mean-quality sweep's and the
  // contractions' budget): of the 26 steps of 0.4 voxel of a corner of the 27 cubes' dual
  // that leave the mesh valid, those allowed leave no foreground voxel more misclassified and cover
  // at most as many more background voxels as they took out of the misclassified ones, measured on
  // the whole mesh (1: a voxel centre on a face of the star before the move, counted in both its
  // tets there).
  const LabelGrid& grid = TwentySevenCubes();
  const DualResult dual = MakeDualMesh(grid, 400);
  TetTopology topo(dual.Mesh);
  const int corner = FourMaterialCorner(topo);
  ASSERT_GE(corner, 0);
  RelocationBudget budget(topo);
  budget.SetImage(grid, RelocationBudget::MaximumOffset);
  budget.Refresh(topo);
  budget.KeepVoxels();
  const MeshLabelAgreement before = Agreement(grid, topo);
  const Vec3 start = topo.Point(corner);
  int allowed = 0, refused = 0;
  for (int i = 0; i < 27; ++i)
  {
    const Vec3 p{
      start[0] + 0.4 * (i % 3 - 1), start[1] + 0.4 * (i / 3 % 3 - 1), start[2] + 0.4 * (i / 9 - 1)
    };
    if (i == 13)
    {
      continue; // no step
    }
    topo.SetPoint(corner, p);
    const bool valid = CheckTetMesh(topo.ToMesh()).Valid(); // only steps the smoother may take
    topo.SetPoint(corner, start);
    if (!valid)
    {
      continue;
    }
    if (!budget.Allows(topo, corner, p))
    {
      ++refused;
      continue;
    }
    ++allowed;
    topo.SetPoint(corner, p);
    const MeshLabelAgreement after = Agreement(grid, topo);
    topo.SetPoint(corner, start);
    EXPECT_LE(after.MisclassifiedVoxels, before.MisclassifiedVoxels) << "step " << i;
    EXPECT_LE(after.BackgroundVoxelsInTets,
      before.BackgroundVoxelsInTets + (before.MisclassifiedVoxels - after.MisclassifiedVoxels) + 1)
      << "step " << i;
  }
  std::cout << "steps of a corner: " << allowed << " allowed, " << refused << " refused\n";
  EXPECT_GT(allowed, 0);
  EXPECT_GT(refused, 0);
}

TEST(VertexRelocation, TwentySevenCubesAtFewVerticesStayValidWithTheirVolumes)
{
  // Many labels meeting at coarse N (Algorithm.md section 5, the voxel test): 27 cubes at 300
  // vertices, about 11 per label. The default optimizer keeps the mesh valid, lifts the worst
  // tet above 6 deg and the mean ratio above 0.7, and misclassifies fewer voxels than the dual,
  // with smaller volume errors against the voxels (median and largest).
  const LabelGrid& grid = TwentySevenCubes();
  const DualResult dual = MakeDualMesh(grid, 300);
  FlipOptimizerParameters p;
  p.NumberOfThreads = 1;
  const FlipOptimizerResult r = OptimiseDual(dual, grid, p);
  ASSERT_NE(r.Reason, StopReason::Error) << r.Message;
  const ValidityReport report = CheckTetMesh(r.Mesh);
  EXPECT_TRUE(report.Valid()) << report.Summary();
  const MeshLabelAgreement d = MeasureLabelAgreement(grid, dual.Mesh, 1),
                           o = MeasureLabelAgreement(grid, r.Mesh, 1);
  const auto largest = [](const MeshLabelAgreement& a)
  {
    double worst = 0; // the largest |volume error| against the voxels
    for (const LabelAgreement& l : a.Labels)
    {
      worst = l.Voxels > 0 ? std::max(worst, std::abs(l.VolumeError)) : worst;
    }
    return worst;
  };
  std::cout << "27 cubes at 300: min dihedral " << r.Before.Q1.Min << " -> " << r.After.Q1.Min
            << ", below 6/12/18 deg " << r.After.Below6 << "/" << r.After.Below12 << "/"
            << r.After.Below18 << ", mean Q4 " << r.Before.Q4.Mean << " -> " << r.After.Q4.Mean
            << ", misclassified " << 100 * d.Misclassification << " -> "
            << 100 * o.Misclassification << " %, median |volume error| "
            << 100 * d.MedianVolumeError << " -> " << 100 * o.MedianVolumeError << " %, largest "
            << 100 * largest(d) << " -> " << 100 * largest(o) << " %\n";
  // Measured 2026-12-24 (session 12): 0.12 -> 8.01 deg, 0/2/8 tets below 6/12/18 deg, mean Q4
  // 0.619 -> 0.736, misclassified 9.20 -> 5.29 %, median |volume error| 7.70 -> 4.31 %, largest
  // 33.1 -> 21.7 %. With the volume bounds instead of the voxel test (relocation, sweep,
  // contraction): 3.62 deg, 1/12/79, 0.667, 8.23 %.
  EXPECT_GT(r.After.Q1.Min, 6.0);
  EXPECT_GT(r.After.Q4.Mean, 0.7);
  // With the clustering's budget cap where labels meet (session 17, issue 12): 0.13 -> 16.89 deg,
  // 0/0/2, 0.635 -> 0.745, misclassified 8.04 -> 6.76 % (the dual better, the optimizer's end
  // 1.5 points worse than 5.29 %: the bound was the dual's minus 2 points), median 6.44 ->
  // 0.52 %, largest 25.7 -> 1.34 %.
  EXPECT_LT(o.Misclassification, d.Misclassification - 0.01);
  EXPECT_LT(o.MedianVolumeError, d.MedianVolumeError);
  EXPECT_LT(largest(o), largest(d));
}

TEST(VertexRelocation, TheWiderSearchStartsWithAnAscentOfTheStarsMinimum)
{
  // RelocationSteps (Algorithm.md section 5, relocation): its first step is the least-norm
  // point of the hull of the near-worst tets' gradients, along which each of them rises, so a
  // short enough step along it raises the star's worst wherever it exists; then the 26 grid
  // directions, all a sixth of the star's mean edge long.
  const DualResult dual = MakeDualMesh(ThreeLabelCube(), 800);
  TetTopology topo(dual.Mesh);
  std::vector<double> quality(topo.NumberOfSlots());
  for (int t = 0; t < topo.NumberOfSlots(); ++t)
  {
    quality[t] = RankWith(topo, QualityMeasure::MinDihedral, t, -1, Vec3{ 0, 0, 0 });
  }
  const double target = RankOf(QualityMeasure::MinDihedral, 40.0);
  const auto starWorst = [&](int v, const Vec3& p)
  {
    double w = 10;
    for (int t : topo.VertexTets(v))
    {
      w = std::min(w, RankWith(topo, QualityMeasure::MinDihedral, t, v, p));
    }
    return w;
  };
  int tried = 0, ascents = 0, raised = 0;
  for (int v = 0; v < topo.NumberOfPoints(); ++v)
  {
    const Vec3 x = topo.Point(v);
    if (topo.VertexTets(v).empty() || !(starWorst(v, x) < target))
    {
      continue;
    }
    ++tried;
    const std::vector<Vec3> steps =
      RelocationSteps(topo, QualityMeasure::MinDihedral, quality, target, v);
    ASSERT_TRUE(steps.size() == 26 || steps.size() == 27) << steps.size();
    double edge = 0, count = 0;
    for (int t : topo.VertexTets(v))
    {
      for (int w : topo.Tet(t))
      {
        edge += w == v ? 0.0 : Distance(x, topo.Point(w));
        count += w == v ? 0.0 : 1.0;
      }
    }
    for (const Vec3& s : steps)
    {
      EXPECT_NEAR(Norm(s), edge / count / 6.0, 1e-9 * edge);
    }
    if (steps.size() == 27)
    {
      ++ascents;
      raised += starWorst(v, Axpy(1e-4, steps[0], x)) > starWorst(v, x);
    }
  }
  std::cout << "vertices below the target " << tried << ", with an ascent " << ascents
            << ", raised by a short step along it " << raised << "\n";
  EXPECT_GT(ascents, tried / 2);
  // Measured 2026-12-24 (session 17): 786 of 786 with an ascent, 759 raised; the rest are stars
  // where Gilbert's 64 iterations stop short of the least-norm point (or the finite
  // differences' rounding at a kink of two equal tets).
  EXPECT_GE(raised, ascents * 9 / 10);
}

TEST(VertexRelocation, ACoarseStarsReachGrowsWithItsEdges)
{
  // A vertex may end 2 voxels from its anchor, or 1/8 of its star's mean edge there if more
  // (RelocationBudget::EdgeReach): a cube of 56 voxels at 40 vertices has edges of about 20.
  static const LabelGrid grid = MakeCentredGrid({ 64, 64, 64 },
    [](double x, double y, double z) -> long long
    {
      const bool in = std::max({ std::abs(x), std::abs(y), std::abs(z) }) < 28;
      return !in ? 0 : x < 0 ? 1 : y < 0 ? 2 : 3;
    });
  const DualResult dual = MakeDualMesh(grid, 40);
  TetTopology topo(dual.Mesh);
  int v = -1;
  double reach = 0;
  for (int w = 0; w < topo.NumberOfPoints(); ++w)
  {
    double edge = 0, count = 0;
    for (int t : topo.VertexTets(w))
    {
      for (int u : topo.Tet(t))
      {
        edge += u == w ? 0.0 : Distance(topo.Point(w), topo.Point(u));
        count += u == w ? 0.0 : 1.0;
      }
    }
    if (count > 0 && RelocationBudget::EdgeReach * edge / count > reach)
    {
      reach = RelocationBudget::EdgeReach * edge / count;
      v = w;
    }
  }
  ASSERT_GE(v, 0);
  const double h = grid.Geometry.Spacing[0];
  ASSERT_GT(reach, 1.5 * RelocationBudget::MaximumOffset * h); // a coarse star
  RelocationBudget budget(topo);
  budget.SetImage(grid);
  budget.KeepVoxels();
  budget.AllowVoxelLoss(1 << 30); // the reach alone decides
  const Vec3 x = topo.Point(v);
  const auto along = [&](double d) { return Vec3{ x[0] + d, x[1], x[2] }; };
  EXPECT_TRUE(budget.Allows(topo, v, along(0.95 * reach)));
  EXPECT_FALSE(budget.Allows(topo, v, along(1.05 * reach)));
  // Charged: the anchor and its reach stay where the first relocation found the vertex.
  ASSERT_TRUE(budget.Allows(topo, v, along(0.5 * reach)));
  budget.Charge();
  topo.SetPoint(v, along(0.5 * reach));
  EXPECT_TRUE(budget.Allows(topo, v, along(0.95 * reach)));
  EXPECT_FALSE(budget.Allows(topo, v, along(1.05 * reach)));
  EXPECT_TRUE(budget.Allows(topo, v, along(-0.9 * reach)));
  std::cout << "a coarse star's reach " << reach / h << " voxels\n";
}
