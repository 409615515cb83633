// The mean-quality sweep (Documentation/Algorithm.md section 5, "mean quality";
// Flips/QualitySweep.h): its rule on the bad tets, and on the dual of a cube cut into four
// labels (quadrants around the z axis) at 1500 vertices, where most vertices are on an
// interface, a junction curve or a corner: the sweep raises the mean ratio by a stated margin,
// keeps the mesh valid, its worst tet and its counts below 6/12/18 deg, and moves no corner
// unless the caller's budget for fixed vertices allows it (then exactly those it was told of).
// A flip queue pass that stalls stops while the worst tet is below 30 % of the target
// (Algorithm.md section 5, a stalled queue): on a five-label block cube at 600 vertices two
// passes stop (23/57/168 tets below 6/12/18 deg, 23/57/165 without the stop, session 10); on
// the four-label cube, whose worst ends above 12 deg, none.
#include "Common/MeshValidity.h"
#include "Common/TetQuality.h"
#include "Flips/FastQuality.h"
#include "Flips/FlipOptimizer.h"
#include "Flips/Flips.h"
#include "Flips/QualitySweep.h"
#include "Flips/Smoothing.h"
#include "Flips/TetTopology.h"
#include "Flips/VertexConstraint.h"
#include "SampleMeshes.h" // Testing/Common

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

using namespace voxeltet;

namespace
{
/// A cube cut into four labels, the quadrants around the z axis.
const LabelGrid& FourLabelCube()
{
  static const LabelGrid grid = MakeCentredGrid({ 32, 32, 32 },
    [](double x, double y, double z) -> long long
    {
      const bool in = std::max({ std::abs(x), std::abs(y), std::abs(z) }) < 11;
      return !in ? 0 : 1 + (x < 0 ? 0 : 1) + (y < 0 ? 0 : 2);
    });
  return grid;
}
} // namespace

TEST(QualitySweep, TheBadTetsMayOnlyGetBetter)
{
  // Below the floor 0.4: as many or fewer, and each at least the one it replaces (sorted).
  EXPECT_TRUE(KeepsTheBadTets({ 0.1, 0.5, 0.9 }, { 0.2, 0.45, 0.6 }, 0.4));
  EXPECT_TRUE(KeepsTheBadTets({ 0.1, 0.3 }, { 0.3, 0.1 }, 0.4));   // the same, swapped
  EXPECT_TRUE(KeepsTheBadTets({ 0.5, 0.9 }, { 0.4, 0.4 }, 0.4));   // down to the floor
  EXPECT_FALSE(KeepsTheBadTets({ 0.1, 0.5 }, { 0.2, 0.3 }, 0.4));  // one more below
  EXPECT_FALSE(KeepsTheBadTets({ 0.1, 0.3 }, { 0.09, 0.5 }, 0.4)); // the worst lower
  EXPECT_FALSE(KeepsTheBadTets({ 0.5, 0.9 }, { 0.39, 0.9 }, 0.4)); // one falls below
}

namespace
{
/// The sweep's three passes (interior flips, vertex moves) on the dual of the four-label cube
/// at 1500 vertices, with the given moves of fixed vertices (none: null).
struct CubeSweep
{
  TetMesh Dual, Out;
  std::vector<VertexConstraint> Constraints; // at the start
  std::vector<std::uint8_t> Classes;
  std::size_t Flips = 0, Moves = 0;
};

CubeSweep SweepFourLabelCube(const QualitySweep::FixedMoves* fixed)
{
  CubeSweep run;
  run.Dual = MakeDualMesh(FourLabelCube(), 1500).Mesh;
  TetTopology topo(run.Dual);
  topo.EnableSurfaceGuard();
  const QualityMeasure measure = QualityMeasure::MinDihedral;
  run.Classes = DeriveVertexClasses(topo, nullptr);
  ConstraintModel model;
  model.Capture(topo, true, true, 1, nullptr);
  run.Constraints.resize(run.Classes.size());
  for (int v = 0; v < topo.NumberOfPoints(); ++v)
  {
    run.Constraints[v] = model.Compute(topo, v, run.Classes[v]);
  }
  std::vector<double> q(topo.NumberOfSlots());
  for (int t = 0; t < topo.NumberOfSlots(); ++t)
  {
    const auto& c = topo.Tet(t);
    q[t] =
      QualityRank(measure, topo.Point(c[0]), topo.Point(c[1]), topo.Point(c[2]), topo.Point(c[3]));
  }
  VertexSmoother smoother(topo, measure, q);
  smoother.SetTarget(RankOf(measure, 40.0));
  FlipContext context{ topo, measure };
  context.Cached = &q;
  context.ImprovingOnly = false;
  FlipSelection interior;
  interior.Surface = false;
  const auto apply = [&](const FlipCandidate& c, const std::vector<double>& ranks)
  {
    for (int o : c.Old)
    {
      for (int v : topo.Tet(o))
      {
        smoother.Touch(v);
      }
    }
    const std::vector<int> slots = topo.Replace(c.Old, c.New);
    q.resize(topo.NumberOfSlots());
    for (std::size_t i = 0; i < slots.size(); ++i)
    {
      q[slots[i]] = ranks[i];
    }
  };
  const QualitySummary before = SummarizeQuality(run.Dual);
  const double floor = std::max(RankOf(measure, 18.0), RankOf(measure, before.Q1.Min));
  QualitySweep sweep(topo, smoother, q, floor);
  if (fixed)
  {
    sweep.SetFixedMoves(*fixed);
  }
  for (int pass = 0; pass < 3; ++pass)
  {
    run.Flips += sweep.Flip(context, interior, apply, nullptr);
    run.Moves += sweep.SmoothVertices(run.Constraints, false, nullptr);
  }
  run.Out = topo.ToMesh();
  return run;
}

void Report(const char* what, const CubeSweep& run)
{
  const QualitySummary before = SummarizeQuality(run.Dual), after = SummarizeQuality(run.Out);
  std::cout << what << ": " << run.Flips << " flips, " << run.Moves << " moves; mean Q4 "
            << before.Q4.Mean << " -> " << after.Q4.Mean << ", min dihedral " << before.Q1.Min
            << " -> " << after.Q1.Min << ", below 6/12/18 deg " << before.Below6 << "/"
            << before.Below12 << "/" << before.Below18 << " -> " << after.Below6 << "/"
            << after.Below12 << "/" << after.Below18 << "\n";
}

/// The bad tets never get worse, and the mesh stays valid.
void ExpectTheBadTetsKept(const CubeSweep& run)
{
  const ValidityReport report = CheckTetMesh(run.Out);
  EXPECT_TRUE(report.Valid()) << report.Summary();
  const QualitySummary before = SummarizeQuality(run.Dual), after = SummarizeQuality(run.Out);
  EXPECT_GE(after.Q1.Min, before.Q1.Min);
  EXPECT_LE(after.Below6, before.Below6);
  EXPECT_LE(after.Below12, before.Below12);
  EXPECT_LE(after.Below18, before.Below18);
}
} // namespace

TEST(QualitySweep, RaisesTheMeanRatioOfAFourLabelCube)
{
  const CubeSweep run = SweepFourLabelCube(nullptr);
  Report("four-label cube at 1500", run);
  ExpectTheBadTetsKept(run);
  EXPECT_GT(run.Flips, 0u);
  EXPECT_GT(run.Moves, 0u);
  // Measured 2026-12-24 (session 11): 966 flips, 4033 moves; mean Q4 0.780 -> 0.880, min
  // dihedral 0.40 -> 0.52 deg, below 6/12/18 deg 102/262/491 -> 22/38/69 (the bad tets may rise,
  // never fall).
  EXPECT_GT(SummarizeQuality(run.Out).Q4.Mean, SummarizeQuality(run.Dual).Q4.Mean + 0.05);
  for (int v = 0; v < static_cast<int>(run.Constraints.size()); ++v)
  {
    if (run.Constraints[v].Mobility == VertexConstraint::Fixed)
    {
      EXPECT_EQ(run.Out.Points[v], run.Dual.Points[v]) << v; // corners stay
    }
  }
}

TEST(QualitySweep, FixedVerticesMoveOnlyWhereTheirBudgetAllows)
{
  // Algorithm.md section 5, mean quality: the corners and the curve vertices that cannot slide
  // move freely where the caller's budget allows, and so do the curve vertices whose slide
  // found no step. A budget that refuses everything gives the sweep without such moves exactly;
  // one that allows everything moves exactly the fixed vertices it was told about, tells only
  // of movable ones, and raises the mean further.
  const CubeSweep plain = SweepFourLabelCube(nullptr);
  std::vector<std::uint8_t> classes = DeriveVertexClasses(TetTopology(plain.Dual), nullptr);
  const auto movable = [&classes](int v) { return classes[v] >= 2; };
  const QualitySweep::FixedMoves refuse{ movable,
    [](int, const Vec3&) { return false; },
    [](int) { ADD_FAILURE() << "a refused move was applied"; } };
  const CubeSweep refused = SweepFourLabelCube(&refuse);
  EXPECT_EQ(refused.Out.Points, plain.Out.Points);
  EXPECT_EQ(refused.Out.Tets, plain.Out.Tets);
  std::vector<char> told(classes.size(), 0);
  std::size_t allowedMoves = 0;
  const QualitySweep::FixedMoves allow{ movable,
    [](int, const Vec3&) { return true; },
    [&](int v)
    {
      told[v] = 1;
      ++allowedMoves;
    } };
  const CubeSweep allowed = SweepFourLabelCube(&allow);
  Report("four-label cube at 1500, fixed vertices free", allowed);
  ExpectTheBadTetsKept(allowed);
  std::size_t moved = 0;
  for (int v = 0; v < static_cast<int>(classes.size()); ++v)
  {
    if (allowed.Constraints[v].Mobility == VertexConstraint::Fixed)
    {
      const bool changed = !(allowed.Out.Points[v] == allowed.Dual.Points[v]);
      EXPECT_EQ(changed, told[v] == 1) << v;
      moved += changed ? 1 : 0;
    }
    else
    {
      // A vertex that slides is told only where it may move freely too (its slide found no
      // step, Algorithm.md section 5, mean quality).
      EXPECT_TRUE(told[v] == 0 || movable(v)) << v;
    }
  }
  // Measured 2026-12-24 (session 12): 23 fixed vertices moved (180 moves of movable vertices,
  // sliding ones included; 57 in session 11, fixed ones only); mean Q4 0.880 -> 0.885, below
  // 6/12/18 deg 13/31/48 (22/38/69 without).
  std::cout << "fixed vertices moved: " << moved << " (" << allowedMoves << " moves)\n";
  EXPECT_GT(moved, 0u);
  EXPECT_GT(SummarizeQuality(allowed.Out).Q4.Mean, SummarizeQuality(plain.Out).Q4.Mean);
}

FlipOptimizerResult Optimise(const LabelGrid& grid, int n)
{
  FlipOptimizerParameters p;
  p.NumberOfThreads = 1;
  return OptimiseDual(MakeDualMesh(grid, n), grid, p);
}

void Report(const char* what, const FlipOptimizerResult& r)
{
  std::cout << what << ": " << r.Rounds << " rounds, " << r.StalledPasses << " stalled passes, "
            << r.QueuePops << " of " << r.WorkBudget << " queue pops; min dihedral "
            << r.Before.Q1.Min << " -> " << r.After.Q1.Min << ", below 6/12/18 deg "
            << r.After.Below6 << "/" << r.After.Below12 << "/" << r.After.Below18 << ", mean Q4 "
            << r.After.Q4.Mean << "\n";
}

TEST(QualitySweep, AStalledQueuePassStops)
{
  // Blocks of 6 voxels, five labels: the worst tets stay near 12 deg, where passes stall.
  const LabelGrid grid = MakeCentredGrid({ 32, 32, 32 },
    [](double x, double y, double z) -> long long
    {
      const bool in = std::max({ std::abs(x), std::abs(y), std::abs(z) }) < 12;
      const int i = int(std::floor((x + 12) / 6)), j = int(std::floor((y + 12) / 6)),
                k = int(std::floor((z + 12) / 6));
      return !in ? 0 : 1 + (i + 3 * j + 7 * k) % 5;
    });
  const FlipOptimizerResult r = Optimise(grid, 600);
  ASSERT_NE(r.Reason, StopReason::Error) << r.Message;
  const ValidityReport report = CheckTetMesh(r.Mesh);
  EXPECT_TRUE(report.Valid()) << report.Summary();
  Report("five-label block cube at 600, optimizer", r);
  EXPECT_GT(r.StalledPasses, 0u);
  EXPECT_GE(r.After.Q1.Min, r.Before.Q1.Min);
  // The four-label cube's worst ends above 12 deg: its passes stall too (at any worst since
  // session 20), and the stop costs it nothing. Measured (session 20): before, with the stop
  // only below 12 deg, 5 rounds, no stalled pass, 355271 queue pops, 22.50 deg, mean Q4 0.824;
  // after 5 rounds, 5 stalled passes, 51838 pops, 22.54 deg, mean Q4 0.832.
  const FlipOptimizerResult four = Optimise(FourLabelCube(), 1500);
  Report("four-label cube at 1500, optimizer", four);
  EXPECT_TRUE(CheckTetMesh(four.Mesh).Valid());
  EXPECT_GT(four.StalledPasses, 0u);
  EXPECT_LT(four.QueuePops, 150000u);
  EXPECT_GT(four.After.Q1.Min, 22.0);
  EXPECT_GT(four.After.Q4.Mean, 0.82);
}
