// Interface flips on faces coplanar within the tolerance (Documentation/Algorithm.md section 5)
// through the core chain (density -> clustering -> dual -> optimizer, one thread) on label maps
// with exact answers: nested shells (a ball in a shell in a shell, 3 labels), a sandwich (a
// tilted layer 3 voxels thick between two labels) and a tilted plane between two labels. With
// the defaults and the image, the default tolerance against 0: interface flips happen, the min
// dihedral is above a floor and at least the exact path's. On the dual optimised without
// the image, sliding and peels (the flips then are the only operations that change a material):
// every material's volume within MaterialVolumeBudget::TotalFraction of the dual's,
// every interface's area within 1 %; the exact path (tolerance 0) keeps every volume exactly.
#include "Common/MeshValidity.h"
#include "Common/Vec3.h"
#include "Dual/DualTetrahedralizer.h"
#include "FlipTestUtilities.h"
#include "Flips/FlipOptimizer.h"
#include "Flips/TetTopology.h"
#include "SampleMeshes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <utility>

using namespace voxeltet;

namespace
{
LabelGrid NestedShells()
{
  return MakeCentredGrid({ 30, 30, 30 },
    [](double x, double y, double z)
    {
      const double r = std::sqrt(x * x + y * y + z * z);
      return r < 5.5 ? 1LL : r < 9.5 ? 2LL : r < 13.5 ? 3LL : 0LL;
    });
}

/// A layer 3 voxels thick (along z) between labels 1 and 3, tilted so that its interfaces
/// are voxel staircases (an axis-aligned one is exactly planar: the exact flips reach it).
LabelGrid Sandwich()
{
  return MakeCentredGrid({ 24, 24, 18 },
    [](double x, double, double z)
    {
      const double s = z - 0.25 * x;
      return s < -1.5 ? 1LL : s < 1.5 ? 2LL : 3LL;
    });
}

/// Two labels on either side of a tilted plane.
LabelGrid PlaneInterface()
{
  return MakeCentredGrid({ 24, 24, 24 },
    [](double x, double y, double z) { return z - 0.25 * x - 0.15 * y < 0 ? 1LL : 2LL; });
}

struct Dual
{
  TetMesh Mesh;
  std::vector<std::uint8_t> Classes;
};

Dual MakeDual(const LabelGrid& grid, int n)
{
  const DualResult dual = MakeDualMesh(grid, n);
  Dual d{ dual.Mesh, {} };
  for (VertexClass v : dual.VertexClasses)
  {
    d.Classes.push_back(static_cast<std::uint8_t>(v));
  }
  return d;
}

/// isolated: without the image (no enhancement, no surface fit), without sliding and peels,
/// so that the surface flips are the only operations that change a material; otherwise the
/// defaults with the image.
FlipOptimizerResult Optimise(const Dual& d, double tolerance, bool isolated, const LabelGrid& grid)
{
  FlipOptimizerParameters p;
  p.NumberOfThreads = 1;
  p.CoplanarityTolerance = tolerance;
  p.SmoothBoundaryVertices = !isolated;
  p.SmoothCurveVertices = !isolated; // isolated: only the flips change the surfaces
  p.RemoveBoundarySlivers = !isolated;
  Progress progress;
  return FlipOptimizer(p).Run(d.Mesh, &d.Classes, isolated ? nullptr : &grid, progress);
}

/// The defaults with the image at the default tolerance against tolerance 0: the floor, at
/// least the exact path's min dihedral (within 0.25 deg) and a better mean Q4. Then the dual
/// optimised isolated: interface flips happen (when isolatedFlips), every material's volume stays
/// within the budget of the dual's, every interface's area within 1 %, the min dihedral at least
/// the exact path's.
void ExpectBoundedFlips(const LabelGrid& grid,
  int n,
  double floor,
  const char* what,
  bool isolatedFlips = true)
{
  SCOPED_TRACE(what);
  const double tolerance = FlipOptimizerParameters().CoplanarityTolerance;
  const Dual d = MakeDual(grid, n);
  const FlipOptimizerResult exactFull = Optimise(d, 0.0, false, grid);
  const FlipOptimizerResult full = Optimise(d, tolerance, false, grid);
  ASSERT_NE(full.Reason, StopReason::Error) << full.Message;
  EXPECT_TRUE(CheckTetMesh(full.Mesh).Valid()) << CheckTetMesh(full.Mesh).Summary();
  EXPECT_TRUE(CheckTetMesh(exactFull.Mesh).Valid());
  EXPECT_GE(full.After.Q1.Min, floor);
  // Within 0.25 deg: the plane's worst tet loses 0.095 deg on the tolerance path (14.02 -> 13.93).
  EXPECT_GE(full.After.Q1.Min, exactFull.After.Q1.Min - 0.25);
  // Mean Q4 not below the exact path's by more than 0.005: nested shells 0.6896 -> 0.6993 when
  // a slid patch vertex cut its chords; 0.7093 -> 0.7056 since it keeps its star's volumes
  // (Algorithm.md section 5), which raised the exact path most.
  // The mean-quality sweep runs only below a mean Q4 of 0.82 (SweepMeanBelow, FlipOptimizer.cxx):
  // when only the exact path ran it, the tolerance path must have ended near that mean (the
  // plane at N 500, session 17: 0.820 without the sweep, the exact path 0.872 with it).
  const bool onlyExactSwept =
    full.MeanFlips + full.MeanMoves == 0 && exactFull.MeanFlips + exactFull.MeanMoves > 0;
  EXPECT_GT(full.After.Q4.Mean, (onlyExactSwept ? 0.82 : exactFull.After.Q4.Mean) - 0.005);
  const int interface = static_cast<int>(FlipKind::Boundary44);
  EXPECT_GT(full.Flips[interface], exactFull.Flips[interface]);

  // The dual itself, not a fitted one: the fit (Documentation/Algorithm.md section 5.1) lays a
  // tilted plane's interface so that none of its face pairs is left for the tolerance.
  const Dual& fitted = d;
  const FlipOptimizerResult exact = Optimise(fitted, 0.0, true, grid);
  const FlipOptimizerResult r = Optimise(fitted, tolerance, true, grid);
  EXPECT_TRUE(CheckTetMesh(r.Mesh).Valid()) << CheckTetMesh(r.Mesh).Summary();
  if (isolatedFlips)
  {
    EXPECT_GT(r.Flips[interface], exact.Flips[interface]);
  }
  EXPECT_EQ(fliptest::ExactVolumes(exact.Mesh), fliptest::ExactVolumes(fitted.Mesh));
  const std::map<int, double> before = fliptest::Volumes(fitted.Mesh),
                              after = fliptest::Volumes(r.Mesh);
  ASSERT_EQ(before.size(), after.size());
  double volumeChange = 0, areaChange = 0; // the largest, relative
  for (const auto& [m, v] : before)
  {
    volumeChange = std::max(volumeChange, std::abs(after.at(m) - v) / v);
    EXPECT_LE(std::abs(after.at(m) - v), MaterialVolumeBudget::TotalFraction * v * (1 + 1e-9))
      << "material " << m;
  }
  const auto areasBefore = fliptest::InterfaceAreas(fitted.Mesh),
             areasAfter = fliptest::InterfaceAreas(r.Mesh);
  ASSERT_EQ(areasBefore.size(), areasAfter.size());
  for (const auto& [pair, area] : areasBefore)
  {
    areaChange = std::max(areaChange, std::abs(areasAfter.at(pair) - area) / area);
    EXPECT_LE(std::abs(areasAfter.at(pair) - area), 0.01 * area)
      << "interface " << pair.first << "/" << pair.second;
  }
  EXPECT_GE(r.After.Q1.Min, exact.After.Q1.Min);
  std::cout << what << ": defaults, interface flips " << exactFull.Flips[interface] << " -> "
            << full.Flips[interface] << ", min dihedral " << exactFull.After.Q1.Min << " -> "
            << full.After.Q1.Min << ", below 18 deg " << exactFull.After.Below18 << " -> "
            << full.After.Below18 << ", mean Q4 " << exactFull.After.Q4.Mean << " -> "
            << full.After.Q4.Mean << "; isolated again: interface flips " << exact.Flips[interface]
            << " -> " << r.Flips[interface] << ", largest volume change " << 100 * volumeChange
            << " %, area change " << 100 * areaChange << " %\n";
}
} // namespace

TEST(InterfaceFlips, NestedShellsKeepVolumesAndAreas)
{
  // Measured: 23.53 deg at tolerance 0, 23.55 at the default (mean Q4 0.726 -> 0.730).
  ExpectBoundedFlips(NestedShells(), 800, 22.0, "nested shells");
}

TEST(InterfaceFlips, SandwichKeepsVolumesAndAreas)
{
  // Measured: 10.98 deg either way (the worst tets lie where the layer meets the box's side,
  // all four vertices on junction curves), mean Q4 0.819 -> 0.827.
  ExpectBoundedFlips(Sandwich(), 600, 10.0, "sandwich");
}

TEST(InterfaceFlips, PlaneInterfaceKeepsVolumesAndAreas)
{
  // Measured: 12.60 deg either way (the worst tets are at the box's edges), mean Q4 0.827 ->
  // 0.841.
  // The isolated dual's interface flips are not required here: since the clustering's site
  // tolerance (session 17) the tilted plane's dual leaves the isolated run no interface face pair
  // to flip at N 400, 450, 500 and 550 (0 -> 0 with the tolerance; 0 -> 3 at N 600). The sandwich
  // (0 -> 3) and the nested shells (1 -> 13) still show them.
  ExpectBoundedFlips(PlaneInterface(), 500, 12.0, "plane", false);
}

TEST(InterfaceFlips, ExactToleranceKeepsEveryVolumeExactly)
{
  const LabelGrid grid = NestedShells();
  const Dual d = MakeDual(grid, 800);
  const FlipOptimizerResult r = Optimise(d, 0.0, true, grid);
  ASSERT_NE(r.Reason, StopReason::Error) << r.Message;
  EXPECT_TRUE(CheckTetMesh(r.Mesh).Valid());
  EXPECT_EQ(fliptest::ExactVolumes(r.Mesh), fliptest::ExactVolumes(d.Mesh));
}

TEST(InterfaceFlips, BudgetBoundsEveryMaterial)
{
  // Two unit cubes' worth of tets of materials 3 and 7: the totals and the per-flip bound.
  TetMesh mesh;
  mesh.Points = { { 0, 0, 0 }, { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 }, { 0, 0, -1 } };
  mesh.Tets = { { 0, 1, 2, 3 }, { 0, 2, 1, 4 } };
  mesh.Material = { 3, 7 };
  TetTopology topo(mesh);
  MaterialVolumeBudget budget(topo);
  const double v = 1.0 / 6.0;
  EXPECT_DOUBLE_EQ(budget.Volume(3), v);
  EXPECT_DOUBLE_EQ(budget.Volume(7), v);
  EXPECT_EQ(budget.Volume(5), 0.0);
  const double step = 0.4 * MaterialVolumeBudget::TotalFraction * v;
  EXPECT_TRUE(budget.Allows(3, step, v));
  EXPECT_FALSE(budget.Allows(3, step, step / MaterialVolumeBudget::PerFlipFraction * 0.5));
  EXPECT_FALSE(budget.Allows(5, 0.0, v)); // unknown material
  budget.Charge(3, step);
  budget.Charge(3, step);
  EXPECT_FALSE(budget.Allows(3, step, v)); // 1.2 x the total
  EXPECT_TRUE(budget.Allows(7, step, v));
  EXPECT_DOUBLE_EQ(budget.Spent(3), 2 * step);
}
