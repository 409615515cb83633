#include "Clustering/DiscreteCVD.h"
#include "Common/MeshValidity.h"
#include "Common/SyntheticVolumes.h"
#include "Common/TetQuality.h"
#include "Density/MedialAxisDensity.h"
#include "Dual/DualTetrahedralizer.h"
#include "Flips/FastQuality.h"
#include "Flips/FlipOptimizer.h"
#include "Flips/Flips.h"
#include "Flips/RankQueue.h"
#include "Flips/Smoothing.h"
#include "Flips/TetTopology.h"
#include "SampleMeshes.h" // Testing/Common

#include "FlipTestUtilities.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <queue>
#include <random>
#include <string>

using namespace voxeltet;

namespace
{
/// Appends the tet {a,b,c,d} of material m, positively ordered.
void AddTet(TetMesh& mesh, std::array<int, 4> t, int m = 0)
{
  const auto& p = mesh.Points;
  if (SignedVolume(p[t[0]], p[t[1]], p[t[2]], p[t[3]]) < 0)
  {
    std::swap(t[2], t[3]);
  }
  mesh.Tets.push_back(t);
  mesh.Material.push_back(m);
}

/// m tets around the edge joining (0,0,h) and (0,0,-h), the ring on the unit circle.
TetMesh RingMesh(int m, double h)
{
  TetMesh mesh;
  mesh.Points = { { 0, 0, h }, { 0, 0, -h } };
  for (int i = 0; i < m; ++i)
  {
    const double angle = 2 * M_PI * i / m;
    mesh.Points.push_back({ std::cos(angle), std::sin(angle), 0 });
  }
  for (int i = 0; i < m; ++i)
  {
    AddTet(mesh, { 0, 1, 2 + i, 2 + (i + 1) % m });
  }
  return mesh;
}

/// The octahedron of a sliver (a,c up, b,d down) and its four neighbours.
TetMesh SliverOctahedron()
{
  TetMesh mesh;
  mesh.Points = {
    { 1, 0, 0.1 }, { 0, 1, -0.1 }, { -1, 0, 0.1 }, { 0, -1, -0.1 }, { 0, 0, 1 }, { 0, 0, -1 }
  };
  AddTet(mesh, { 0, 1, 2, 3 });
  AddTet(mesh, { 4, 0, 2, 1 });
  AddTet(mesh, { 4, 0, 2, 3 });
  AddTet(mesh, { 5, 1, 3, 0 });
  AddTet(mesh, { 5, 1, 3, 2 });
  return mesh;
}

/// Two tets on the plane z = 0 sharing the diagonal (0,0,0)-(1,1,0); with `below`, two more
/// tets of material 1 under the plane (an interface).
TetMesh CoplanarPair(bool below)
{
  TetMesh mesh;
  mesh.Points = {
    { 0, 0, 0 }, { 1, 1, 0 }, { 1, 0, 0 }, { 0, 1, 0 }, { 0.5, 0.5, 1 }, { 0.5, 0.5, -1 }
  };
  AddTet(mesh, { 0, 1, 2, 4 });
  AddTet(mesh, { 0, 1, 3, 4 });
  if (below)
  {
    AddTet(mesh, { 0, 1, 2, 5 }, 1);
    AddTet(mesh, { 0, 1, 3, 5 }, 1);
  }
  else
  {
    mesh.Points.pop_back();
  }
  return mesh;
}

/// Proposes with Kind around every tet and returns the first valid candidate of `expected`.
template<typename Kind>
bool FindCandidate(const TetTopology& topo, FlipKind expected, FlipCandidate& found)
{
  FlipContext context{ topo };
  context.ImprovingOnly = false; // the transformation itself, improving or not
  for (int t = 0; t < topo.NumberOfSlots(); ++t)
  {
    std::vector<FlipCandidate> candidates;
    Kind::Propose(context, t, candidates);
    for (auto& c : candidates)
    {
      if (c.Kind == expected && topo.IsValidReplacement(c.Old, c.New, c.Change))
      {
        found = c;
        return true;
      }
    }
  }
  return false;
}

/// Applies the first valid candidate of a kind; checks validity and exact volumes; returns the
/// new mesh. With sameSurface, the boundary and interface faces must be identical.
template<typename Kind>
TetMesh ApplyKind(const TetMesh& mesh, FlipKind kind, std::size_t newTets, bool sameSurface)
{
  EXPECT_TRUE(CheckTetMesh(mesh).Valid()) << CheckTetMesh(mesh).Summary();
  TetTopology topo(mesh);
  FlipCandidate c;
  EXPECT_TRUE(FindCandidate<Kind>(topo, kind, c)) << ToString(kind);
  topo.Replace(c.Old, c.New);
  const TetMesh after = topo.ToMesh();
  EXPECT_EQ(c.New.size(), newTets);
  EXPECT_TRUE(CheckTetMesh(after).Valid()) << CheckTetMesh(after).Summary();
  EXPECT_EQ(fliptest::ExactVolumes(after), fliptest::ExactVolumes(mesh));
  if (sameSurface)
  {
    EXPECT_EQ(fliptest::SurfaceFaces(after), fliptest::SurfaceFaces(mesh));
  }
  return after;
}

/// Every surface face of `after` lies exactly in the plane z = 0 or is a face of `before`.
void ExpectSurfaceOnPlaneOrKept(const TetMesh& before, const TetMesh& after)
{
  const auto old = fliptest::SurfaceFaces(before);
  for (const auto& f : fliptest::SurfaceFaces(after))
  {
    const auto& v = std::get<0>(f);
    const bool kept = std::find(old.begin(), old.end(), f) != old.end();
    const bool onPlane =
      after.Points[v[0]][2] == 0 && after.Points[v[1]][2] == 0 && after.Points[v[2]][2] == 0;
    EXPECT_TRUE(kept || onPlane);
  }
  EXPECT_EQ(fliptest::SurfaceFaces(after).size(), old.size());
}

class StopAtOnce : public Progress
{
public:
  bool ShouldStop() override { return true; }
};

/// Coordinates that lie on the exact planes of MakeKuhnGrid (cube faces, x = 0) stay put.
void ExpectPlanesKept(const TetMesh& before, const TetMesh& after)
{
  ASSERT_EQ(before.Points.size(), after.Points.size());
  for (std::size_t v = 0; v < before.Points.size(); ++v)
  {
    for (int k = 0; k < 3; ++k)
    {
      const double c = before.Points[v][k];
      if (std::abs(c) == 1.0 || (k == 0 && c == 0.0))
      {
        EXPECT_EQ(after.Points[v][k], c) << "vertex " << v << " left its plane";
      }
    }
  }
}
} // namespace

TEST(FlipKinds, TwoThreeIsValidAndKeepsVolumeAndSurface)
{
  TetMesh mesh;
  mesh.Points = { { 0, 0, 0 }, { 1, 0, 0 }, { 0, 1, 0 }, { 0.3, 0.3, 1 }, { 0.3, 0.3, -1 } };
  AddTet(mesh, { 0, 1, 2, 3 });
  AddTet(mesh, { 0, 1, 2, 4 });
  ApplyKind<FaceFlip23>(mesh, FlipKind::Flip23, 3, true);
}

TEST(FlipKinds, ThreeTwoIsValidAndKeepsVolumeAndSurface)
{
  ApplyKind<EdgeRemovalFlip>(RingMesh(3, 1.0), FlipKind::Flip32, 2, true);
}

TEST(FlipKinds, FourFourIsValidAndKeepsVolumeAndSurface)
{
  ApplyKind<EdgeRemovalFlip>(RingMesh(4, 1.0), FlipKind::Flip44, 4, true);
  ApplyKind<MultiFaceRemovalFlip>(RingMesh(4, 1.0), FlipKind::Flip44, 4, true);
}

TEST(FlipKinds, EdgeRemovalOfDegreeSixIsValidAndKeepsVolumeAndSurface)
{
  ApplyKind<EdgeRemovalFlip>(RingMesh(6, 1.0), FlipKind::EdgeRemoval, 8, true);
}

TEST(FlipKinds, MultiFaceRemovalIsValidAndKeepsVolumeAndSurface)
{
  // Edge removal on a pentagon ring leaves three faces sandwiched between the apexes.
  const TetMesh three =
    ApplyKind<EdgeRemovalFlip>(RingMesh(5, 1.0), FlipKind::EdgeRemoval, 6, true);
  const TetMesh back = ApplyKind<MultiFaceRemovalFlip>(three, FlipKind::MultiFace, 5, true);
  EXPECT_EQ(back.Tets.size(), 5u);
}

TEST(FlipKinds, FiveFourRemovesTheSliverAndKeepsVolumeAndSurface)
{
  const TetMesh mesh = SliverOctahedron();
  const TetMesh after = ApplyKind<SliverFlip54>(mesh, FlipKind::Flip54, 4, true);
  EXPECT_LT(SummarizeQuality(mesh).Q1.Min, SummarizeQuality(after).Q1.Min);
}

TEST(FlipKinds, BoundaryTwoTwoKeepsTheBoundaryPlaneAndVolume)
{
  const TetMesh mesh = CoplanarPair(false);
  const TetMesh after = ApplyKind<SurfaceFlip>(mesh, FlipKind::Boundary22, 2, false);
  ExpectSurfaceOnPlaneOrKept(mesh, after);
  EXPECT_NE(fliptest::SurfaceFaces(after), fliptest::SurfaceFaces(mesh));
}

TEST(FlipKinds, InterfaceFourFourKeepsTheInterfacePlaneAndVolumes)
{
  const TetMesh mesh = CoplanarPair(true);
  const TetMesh after = ApplyKind<SurfaceFlip>(mesh, FlipKind::Boundary44, 4, false);
  ExpectSurfaceOnPlaneOrKept(mesh, after);
  EXPECT_EQ(fliptest::ExactVolumes(after).size(), 2u);
}

TEST(FlipKinds, SurfaceFlipsNeedCoplanarFaces)
{
  TetMesh mesh = CoplanarPair(true);
  mesh.Points[3][2] = 1e-9; // lift one corner off the plane
  TetTopology topo(mesh);
  FlipCandidate c;
  EXPECT_FALSE(FindCandidate<SurfaceFlip>(topo, FlipKind::Boundary44, c));
  EXPECT_FALSE(FindCandidate<SurfaceFlip>(topo, FlipKind::Boundary22, c));
}

TEST(FlipOptimizer, ImprovesADelaunayBallKeepingSurfaceAndVolumes)
{
  const TetMesh mesh = MakeDelaunayBall(700, 7);
  FlipOptimizerParameters p;
  p.RemoveBoundarySlivers = false;  // keeps the hull: volumes and surface exactly
  p.CoplanarityTolerance = 0.0;     // so do exactly coplanar surface flips
  p.SmoothBoundaryVertices = false; // sliding would re-chord the curved hull
  Progress progress;
  const FlipOptimizerResult r = FlipOptimizer(p).Run(mesh, nullptr, nullptr, progress);
  ASSERT_NE(r.Reason, StopReason::Error) << r.Message;
  const ValidityReport report = CheckTetMesh(r.Mesh);
  EXPECT_TRUE(report.Valid()) << report.Summary();
  EXPECT_GE(r.After.Q1.Min, r.Before.Q1.Min);
  EXPECT_GT(r.After.Q1.Mean, r.Before.Q1.Mean);
  EXPECT_LT(r.After.Below6, r.Before.Below6);
  EXPECT_EQ(fliptest::ExactVolumes(r.Mesh), fliptest::ExactVolumes(mesh));
  // The ball's hull and the labelled interface are curved: only interior vertices may move.
  EXPECT_EQ(fliptest::SurfaceFaces(r.Mesh), fliptest::SurfaceFaces(mesh));
  for (std::size_t v = 0; v < mesh.Points.size(); ++v)
  {
    if (r.VertexClasses[v] > 0)
    {
      EXPECT_EQ(r.Mesh.Points[v], mesh.Points[v]);
    }
  }
  std::size_t flips = 0;
  for (std::size_t n : r.Flips)
  {
    flips += n;
  }
  EXPECT_GT(flips, 0u);
  EXPECT_GT(r.VertexMoves, 0u);
  std::printf("ball: Q1 min %.2f -> %.2f, mean %.2f -> %.2f, <6/12/18: %zu/%zu/%zu -> "
              "%zu/%zu/%zu\n",
    r.Before.Q1.Min,
    r.After.Q1.Min,
    r.Before.Q1.Mean,
    r.After.Q1.Mean,
    r.Before.Below6,
    r.Before.Below12,
    r.Before.Below18,
    r.After.Below6,
    r.After.Below12,
    r.After.Below18);
}

TEST(FlipOptimizer, PlanarInterfaceAndBoundaryVerticesStayInTheirPlanes)
{
  const TetMesh mesh = MakeKuhnGrid(6, 0.45, 3);
  Progress progress;
  const FlipOptimizerResult r = FlipOptimizer({}).Run(mesh, nullptr, nullptr, progress);
  const ValidityReport report = CheckTetMesh(r.Mesh);
  EXPECT_TRUE(report.Valid()) << report.Summary();
  EXPECT_GE(r.After.Q1.Min, r.Before.Q1.Min);
  EXPECT_EQ(fliptest::ExactVolumes(r.Mesh), fliptest::ExactVolumes(mesh));
  ExpectPlanesKept(mesh, r.Mesh);
  // The corners of the cube are fixed.
  for (std::size_t v = 0; v < mesh.Points.size(); ++v)
  {
    if (r.VertexClasses[v] == 3)
    {
      EXPECT_EQ(r.Mesh.Points[v], mesh.Points[v]);
    }
  }
  std::printf("kuhn: Q1 min %.2f -> %.2f, flips 2-2 %zu, 4-4i %zu, moves %zu\n",
    r.Before.Q1.Min,
    r.After.Q1.Min,
    r.Flips[int(FlipKind::Boundary22)],
    r.Flips[int(FlipKind::Boundary44)],
    r.VertexMoves);
}

TEST(FlipOptimizer, CubeWithPlanarFacesUsesBoundaryFlips)
{
  const TetMesh mesh = MakeDelaunayCube(700, 5);
  FlipOptimizerParameters p;
  p.RemoveBoundarySlivers = false;  // it could chamfer the cube's edges
  p.CoplanarityTolerance = 0.0;     // exactly coplanar surface flips: volumes exactly kept
  p.SmoothBoundaryVertices = false; // its jagged labelled interface would slide: volumes change
  p.SmoothCurveVertices = false;    // and the curves where it meets the boundary
  Progress progress;
  const FlipOptimizerResult r = FlipOptimizer(p).Run(mesh, nullptr, nullptr, progress);
  EXPECT_TRUE(CheckTetMesh(r.Mesh).Valid()) << CheckTetMesh(r.Mesh).Summary();
  EXPECT_GE(r.After.Q1.Min, r.Before.Q1.Min);
  EXPECT_GT(r.Flips[int(FlipKind::Boundary22)], 0u);
  EXPECT_EQ(fliptest::ExactVolumes(r.Mesh), fliptest::ExactVolumes(mesh));
  ExpectPlanesKept(mesh, r.Mesh);
}

TEST(FlipOptimizer, FlipsAloneNeverMoveAVertex)
{
  const TetMesh mesh = MakeDelaunayBall(800, 3);
  FlipOptimizerParameters p;
  p.Smoothing = false;
  p.RemoveBoundarySlivers = false;
  p.CoplanarityTolerance = 0.0; // exact volumes below
  Progress progress;
  const FlipOptimizerResult r = FlipOptimizer(p).Run(mesh, nullptr, nullptr, progress);
  EXPECT_TRUE(CheckTetMesh(r.Mesh).Valid());
  EXPECT_EQ(r.Mesh.Points, mesh.Points);
  EXPECT_EQ(r.VertexMoves, 0u);
  EXPECT_GE(r.After.Q1.Min, r.Before.Q1.Min);
  EXPECT_EQ(fliptest::ExactVolumes(r.Mesh), fliptest::ExactVolumes(mesh));
}

TEST(FlipOptimizer, WorstQualityNeverDecreasesForEachMeasure)
{
  const TetMesh mesh = MakeDelaunayBall(300, 9);
  for (QualityMeasure m :
    { QualityMeasure::MinDihedral, QualityMeasure::RadiusRatio, QualityMeasure::MeanRatio })
  {
    FlipOptimizerParameters p;
    p.Measure = m;
    p.TargetQuality = m == QualityMeasure::MinDihedral ? 40.0 : 0.8;
    Progress progress;
    const FlipOptimizerResult r = FlipOptimizer(p).Run(mesh, nullptr, nullptr, progress);
    EXPECT_TRUE(CheckTetMesh(r.Mesh).Valid());
    const MeasureStats& before = m == QualityMeasure::MinDihedral   ? r.Before.Q1
                                 : m == QualityMeasure::RadiusRatio ? r.Before.Q3
                                                                    : r.Before.Q4;
    const MeasureStats& after = m == QualityMeasure::MinDihedral   ? r.After.Q1
                                : m == QualityMeasure::RadiusRatio ? r.After.Q3
                                                                   : r.After.Q4;
    EXPECT_GE(after.Min, before.Min);
    EXPECT_GT(after.Min, before.Min); // a Delaunay of random points always has a fixable sliver
  }
}

TEST(FlipOptimizer, IsDeterministic)
{
  const TetMesh mesh = MakeDelaunayCube(300, 21);
  Progress progress;
  const FlipOptimizerResult a = FlipOptimizer({}).Run(mesh, nullptr, nullptr, progress);
  const FlipOptimizerResult b = FlipOptimizer({}).Run(mesh, nullptr, nullptr, progress);
  EXPECT_EQ(a.Mesh.Tets, b.Mesh.Tets);
  EXPECT_EQ(a.Mesh.Points, b.Mesh.Points);
  EXPECT_EQ(a.Mesh.Material, b.Mesh.Material);
}

TEST(FlipOptimizer, TargetReachedStopsEarly)
{
  const TetMesh mesh = MakeKuhnGrid(4, 0.0, 1);
  FlipOptimizerParameters p;
  p.TargetQuality = 30.0; // Kuhn tets have a minimal dihedral angle of 45 degrees
  Progress progress;
  const FlipOptimizerResult r = FlipOptimizer(p).Run(mesh, nullptr, nullptr, progress);
  EXPECT_EQ(r.Reason, StopReason::TargetReached);
  EXPECT_EQ(r.Mesh.Tets, mesh.Tets);
}

TEST(FlipOptimizer, BadInputIsAnError)
{
  Progress progress;
  TetMesh outOfRange = RingMesh(3, 1.0);
  outOfRange.Tets[0][0] = 99;
  EXPECT_EQ(
    FlipOptimizer({}).Run(outOfRange, nullptr, nullptr, progress).Reason, StopReason::Error);
  TetMesh overShared = RingMesh(3, 1.0);
  AddTet(overShared, overShared.Tets[0]); // a duplicate: its inner faces are on three tets
  EXPECT_EQ(
    FlipOptimizer({}).Run(overShared, nullptr, nullptr, progress).Reason, StopReason::Error);
  const TetMesh ok = RingMesh(3, 1.0);
  std::vector<std::uint8_t> classes(2, 0); // wrong size
  EXPECT_EQ(FlipOptimizer({}).Run(ok, &classes, nullptr, progress).Reason, StopReason::Error);
}

TEST(FlipOptimizer, AbortIsReported)
{
  const TetMesh mesh = MakeDelaunayBall(3000, 1);
  StopAtOnce stop;
  const FlipOptimizerResult r = FlipOptimizer({}).Run(mesh, nullptr, nullptr, stop);
  EXPECT_EQ(r.Reason, StopReason::Aborted);
  EXPECT_TRUE(r.Mesh.Tets.empty());
}

namespace
{
/// A label image on [-1, 1]^3 sampled n times per axis: x < 0.3 is label 1, the rest label 2.
LabelGrid SplitLabels(int n)
{
  const double spacing = 2.0 / (n - 1);
  LabelGrid labels;
  labels.Geometry.Dims = { n, n, n };
  labels.Geometry.Spacing = { spacing, spacing, spacing };
  labels.Geometry.Origin = { -1, -1, -1 };
  labels.LabelValues = { 1, 2 };
  labels.Material.resize(labels.Geometry.NumberOfVoxels());
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        labels.Material[labels.Geometry.Index(i, j, k)] = -1 + spacing * i < 0.3 ? 0 : 1;
  return labels;
}

/// Asks to stop from the moment the optimizer reports the given phase.
class StopAtPhase : public Progress
{
public:
  explicit StopAtPhase(const char* phase)
    : Phase(phase)
  {
  }
  void Report(double, const char* phase) override { this->Reached |= this->Phase == phase; }
  bool ShouldStop() override { return this->Reached; }

private:
  std::string Phase;
  bool Reached = false;
};
} // namespace

TEST(FlipOptimizer, AbortDuringTheEnhancementStopsItsFirstCount)
{
  const LabelGrid labels = SplitLabels(21);
  FlipOptimizerParameters p;
  p.NumberOfThreads = 1;
  StopAtPhase stop("boundary enhancement");
  const FlipOptimizerResult r =
    FlipOptimizer(p).Run(MakeDelaunayCube(800, 4), nullptr, &labels, stop);
  EXPECT_EQ(r.Reason, StopReason::Aborted);
  EXPECT_EQ(r.Message, "aborted during the boundary enhancement");
  // The optimizer hands its Progress to the enhancement: the per-tet voxel count polls it
  // before its first chunk, so nothing was counted.
  EXPECT_EQ(r.MisassignedVoxelsBefore, 0u);
  EXPECT_TRUE(r.Mesh.Tets.empty());
}

TEST(FlipOptimizer, GivenCornerClassesAreKeptFixed)
{
  const TetMesh mesh = MakeDelaunayBall(500, 2);
  std::vector<std::uint8_t> classes(mesh.Points.size(), 3); // every vertex a corner
  Progress progress;
  const FlipOptimizerResult r = FlipOptimizer({}).Run(mesh, &classes, nullptr, progress);
  EXPECT_EQ(r.Mesh.Points, mesh.Points);
  EXPECT_EQ(r.VertexMoves, 0u);
}

TEST(FlipOptimizer, BoundaryEnhancementReducesMisassignedVoxels)
{
  // Labels: x < 0.3 is label 1, the rest label 2; the mesh splits its materials at x = 0.1.
  const LabelGrid labels = SplitLabels(41);
  const TetMesh mesh = MakeDelaunayCube(800, 4);
  FlipOptimizerParameters p;
  p.Smoothing = false;
  p.RemoveBoundarySlivers = false; // the total volume is then kept exactly
  p.FitSurface = false;            // so is the surface (no sub-voxel fit)
  Progress progress;
  const FlipOptimizerResult r = FlipOptimizer(p).Run(mesh, nullptr, &labels, progress);
  const ValidityReport report = CheckTetMesh(r.Mesh);
  EXPECT_TRUE(report.Valid()) << report.Summary();
  EXPECT_GT(r.EnhancementFlips, 0u);
  EXPECT_LT(r.MisassignedVoxelsAfter, r.MisassignedVoxelsBefore);
  EXPECT_GE(r.After.Q1.Min, r.Before.Q1.Min);
  // The total volume is kept exactly; only the split between the materials moved.
  fliptest::Rational before = 0, after = 0;
  for (const auto& [m, v] : fliptest::ExactVolumes(mesh))
    before += v;
  for (const auto& [m, v] : fliptest::ExactVolumes(r.Mesh))
    after += v;
  EXPECT_EQ(before, after);
  std::printf("enhancement: %zu changes, misassigned voxels %zu -> %zu\n",
    r.EnhancementFlips,
    r.MisassignedVoxelsBefore,
    r.MisassignedVoxelsAfter);
}

TEST(FlipOptimizer, BoundarySliverRemovalRaisesTheWorstHullTetAndStaysValid)
{
  // The hull of a Delaunay ball has flat tets on all-fixed (curved) surface vertices.
  const TetMesh mesh = MakeDelaunayBall(700, 7);
  FlipOptimizerParameters keep;
  keep.RemoveBoundarySlivers = false;
  keep.SmoothBoundaryVertices = false; // all hull vertices fixed: only the peel reaches them
  FlipOptimizerParameters peel;
  peel.SmoothBoundaryVertices = false;
  Progress progress;
  const FlipOptimizerResult kept = FlipOptimizer(keep).Run(mesh, nullptr, nullptr, progress);
  const FlipOptimizerResult peeled = FlipOptimizer(peel).Run(mesh, nullptr, nullptr, progress);
  EXPECT_TRUE(CheckTetMesh(peeled.Mesh).Valid()) << CheckTetMesh(peeled.Mesh).Summary();
  EXPECT_GT(peeled.Flips[int(FlipKind::BoundaryPeel)], 0u);
  EXPECT_EQ(kept.Flips[int(FlipKind::BoundaryPeel)], 0u);
  EXPECT_GT(peeled.After.Q1.Min, kept.After.Q1.Min);
  EXPECT_GE(peeled.After.Q1.Min, peeled.Before.Q1.Min);
  // Only slivers go: the volume changes by a small fraction.
  double before = 0, after = 0;
  for (const auto& [m, v] : fliptest::ExactVolumes(mesh))
    before += CGAL::to_double(v);
  for (const auto& [m, v] : fliptest::ExactVolumes(peeled.Mesh))
    after += CGAL::to_double(v);
  EXPECT_LT(after, before);
  EXPECT_GT(after, 0.99 * before);
  std::printf("peel: %zu tets removed, Q1 min %.2f (kept hull: %.2f), volume %.5f -> %.5f\n",
    peeled.Flips[int(FlipKind::BoundaryPeel)],
    peeled.After.Q1.Min,
    kept.After.Q1.Min,
    before / 6,
    after / 6);
}

TEST(FlipKinds, BoundaryPeelRemovesAFlatHullTet)
{
  // A flat sliver (a, c slightly up) lying on two tets below its diagonal bd.
  TetMesh mesh;
  mesh.Points = { { 0, 0, 0.02 }, { 1, 0, 0 }, { 1, 1, 0.02 }, { 0, 1, 0 }, { 0.5, 0.5, -1 } };
  AddTet(mesh, { 0, 1, 2, 3 }); // the sliver
  AddTet(mesh, { 0, 1, 3, 4 });
  AddTet(mesh, { 1, 2, 3, 4 });
  ASSERT_TRUE(CheckTetMesh(mesh).Valid()) << CheckTetMesh(mesh).Summary();
  TetTopology topo(mesh);
  FlipContext context{ topo };
  context.PeelCosine = std::cos(20 * M_PI / 180);
  std::vector<FlipCandidate> out;
  BoundaryPeel::Propose(context, 0, out);
  ASSERT_EQ(out.size(), 1u);
  ASSERT_TRUE(topo.IsValidReplacement(out[0].Old, out[0].New, out[0].Change));
  topo.Replace(out[0].Old, out[0].New);
  const TetMesh after = topo.ToMesh();
  EXPECT_EQ(after.Tets.size(), 2u);
  EXPECT_TRUE(CheckTetMesh(after).Valid()) << CheckTetMesh(after).Summary();
  // The same sliver on a base of another material: its faces there are an interface, kept.
  TetMesh twoMaterials = mesh;
  twoMaterials.Material = { 0, 1, 1 };
  TetTopology interfaceTopo(twoMaterials);
  FlipContext interfaceContext{ interfaceTopo };
  interfaceContext.PeelCosine = context.PeelCosine;
  std::vector<FlipCandidate> none;
  BoundaryPeel::Propose(interfaceContext, 0, none);
  EXPECT_TRUE(none.empty());
  // A steep tet (the base's faces turn by about 60 degrees) is not a sliver.
  TetTopology base(after);
  FlipContext baseContext{ base };
  baseContext.PeelCosine = context.PeelCosine;
  out.clear();
  BoundaryPeel::Propose(baseContext, 0, out);
  EXPECT_TRUE(out.empty());
}

TEST(FlipKinds, BoundaryPeelRemovesAFoldedFin)
{
  // A blade W = (A, B, C, D) standing in the V valley between two base tets: its two boundary
  // faces fold at the ridge CD (11 degrees), so the faces it exposes (the valley's) turn far
  // from the ones it removes; it goes because the sharpest crease around it opens.
  TetMesh mesh;
  mesh.Points = { { 0, 0, 0 }, { 1, 0, 0 }, { 0.5, -1, 5 }, { 0.5, 1, 5 }, { 0.5, 0, -1 } };
  AddTet(mesh, { 0, 1, 2, 3 }); // W
  AddTet(mesh, { 0, 1, 2, 4 });
  AddTet(mesh, { 0, 1, 3, 4 });
  ASSERT_TRUE(CheckTetMesh(mesh).Valid()) << CheckTetMesh(mesh).Summary();
  const auto& p = mesh.Points;
  ASSERT_LT(ComputeQuality(QualityMeasure::MinDihedral, p[0], p[1], p[2], p[3]), 20.0);
  TetTopology topo(mesh);
  FlipContext context{ topo };
  context.PeelCosine = std::cos(20 * M_PI / 180);
  std::vector<FlipCandidate> out;
  BoundaryPeel::Propose(context, 0, out);
  ASSERT_EQ(out.size(), 1u);
  ASSERT_TRUE(topo.IsValidReplacement(out[0].Old, out[0].New, out[0].Change));
  topo.Replace(out[0].Old, out[0].New);
  EXPECT_TRUE(CheckTetMesh(topo.ToMesh()).Valid());

  // The same blade but blunt (ridge at 0.3 above the valley edge): not flat, it stays.
  TetMesh blunt = mesh;
  blunt.Points[2][2] = blunt.Points[3][2] = 0.3;
  TetTopology bluntTopo(blunt);
  FlipContext bluntContext{ bluntTopo };
  bluntContext.PeelCosine = context.PeelCosine;
  out.clear();
  BoundaryPeel::Propose(bluntContext, 0, out);
  EXPECT_TRUE(out.empty());
}

TEST(FastQuality, RanksAgreeWithTheCommonQualityMeasures)
{
  // The loop's kernel must order tets as Common/TetQuality.h does: rank = RankOf(measure).
  const TetMesh mesh = MakeDelaunayBall(300, 13);
  for (QualityMeasure m :
    { QualityMeasure::MinDihedral, QualityMeasure::RadiusRatio, QualityMeasure::MeanRatio })
  {
    for (const auto& t : mesh.Tets)
    {
      const auto& p = mesh.Points;
      const double reference = ComputeQuality(m, p[t[0]], p[t[1]], p[t[2]], p[t[3]]);
      EXPECT_NEAR(QualityRank(m, p[t[0]], p[t[1]], p[t[2]], p[t[3]]), RankOf(m, reference), 1e-9);
    }
  }
  const Vec3 a{ 0, 0, 0 }, b{ 1, 0, 0 }, c{ 0, 1, 0 };
  EXPECT_EQ(QualityRank(QualityMeasure::MinDihedral, a, b, c, { 1, 1, 0 }), InvalidRank);
  EXPECT_EQ(QualityRank(QualityMeasure::MeanRatio, a, c, b, { 0, 0, 1 }), InvalidRank);
}

TEST(Smoothing, ClosestPointOnPatchProjectsOntoTheTriangles)
{
  const std::vector<SurfaceTriangle> patch = {
    { Vec3{ 0, 0, 0 }, Vec3{ 1, 0, 0 }, Vec3{ 0, 1, 0 } },
    { Vec3{ 1, 0, 0 }, Vec3{ 1, 1, 1 }, Vec3{ 0, 1, 0 } }
  };
  const auto expectNear = [&patch](const Vec3& p, const Vec3& expected)
  {
    const Vec3 q = ClosestPointOnPatch(patch, p);
    for (int k = 0; k < 3; ++k)
    {
      EXPECT_NEAR(q[k], expected[k], 1e-15) << k;
    }
  };
  expectNear({ 0.2, 0.3, -0.5 }, { 0.2, 0.3, 0 }); // inside the first triangle
  expectNear({ -1, -2, 0 }, { 0, 0, 0 });          // past a corner
  expectNear({ 1, 1, 2 }, { 1, 1, 1 });            // past the second triangle's apex
  EXPECT_TRUE(IsSmoothPatch({ patch[0] }, 1.0));
  EXPECT_FALSE(IsSmoothPatch(patch, 30.0)); // the two normals are 54.7 degrees apart
}

TEST(FlipOptimizer, CurvedHullVerticesSlideOnTheInputSurface)
{
  // The Delaunay ball's hull is curved: with sliding its vertices move, on the input's hull.
  const TetMesh mesh = MakeDelaunayBall(700, 7);
  FlipOptimizerParameters fixedHull, sliding;
  fixedHull.RemoveBoundarySlivers = sliding.RemoveBoundarySlivers = false;
  fixedHull.SmoothBoundaryVertices = false;
  Progress progress;
  const FlipOptimizerResult kept = FlipOptimizer(fixedHull).Run(mesh, nullptr, nullptr, progress);
  const FlipOptimizerResult r = FlipOptimizer(sliding).Run(mesh, nullptr, nullptr, progress);
  ASSERT_NE(r.Reason, StopReason::Error) << r.Message;
  EXPECT_TRUE(CheckTetMesh(r.Mesh).Valid()) << CheckTetMesh(r.Mesh).Summary();
  EXPECT_GE(r.After.Q1.Min, r.Before.Q1.Min);
  EXPECT_GT(r.After.Q1.Min, kept.After.Q1.Min);
  const TetTopology input(mesh);
  std::size_t slid = 0;
  double farthest = 0;
  for (int v = 0; v < input.NumberOfPoints(); ++v)
  {
    if (r.VertexClasses[v] == 0 || r.Mesh.Points[v] == mesh.Points[v])
    {
      continue;
    }
    // A vertex projects on its own patch of the input, then keeps its star's volume
    // (Algorithm.md section 5): it stays within the chords' cut of the patch.
    const Vec3& p = r.Mesh.Points[v];
    const Vec3 q = ClosestPointOnPatch(SurfacePatch(input, v), p);
    farthest = std::max(farthest, std::hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]));
    ++slid;
  }
  EXPECT_GT(slid, 0u);
  // Measured 0.053 (the ball's radius is 1); 0 before the slides kept the volumes.
  EXPECT_LT(farthest, 0.08);
  const double before = fliptest::Volumes(mesh).at(0), after = fliptest::Volumes(r.Mesh).at(0);
  // The volume: measured 3.484771 -> 3.484946 (the boundary flips' coplanar tolerance moves
  // the rest).
  EXPECT_NEAR(after, before, 1e-4 * before);
  std::printf("slide: %zu surface vertices moved, farthest %.4f from the input's patch, volume "
              "%.9f -> %.9f, Q1 min %.2f (fixed hull: %.2f)\n",
    slid,
    farthest,
    before,
    after,
    r.After.Q1.Min,
    kept.After.Q1.Min);
}

namespace
{
/// The raw dual mesh of the benchmark's torus-4k case (density, clustering, dual with their
/// default parameters), made once for the tests below (about 2 s).
struct DualInput
{
  TetMesh Mesh;
  std::vector<std::uint8_t> Classes;
  LabelGrid Labels;
};
const DualInput& DualTorus()
{
  static const DualInput input = []
  {
    DualInput in;
    in.Labels = MakeVolume("torus", 100);
    Progress progress;
    MedialAxisDensityParameters dp;
    dp.NumberOfVertices = 4000;
    const auto density = MedialAxisDensity(dp).Run(in.Labels, {}, progress);
    ClusteringParameters cp;
    cp.NumberOfClusters = 4000;
    const auto clusters = DiscreteCVD(cp).Run(in.Labels, density.Density, progress);
    const auto dual = DualTetrahedralizer(DualParameters{})
                        .Run(in.Labels, clusters.ClusterId, clusters.Sites, progress);
    in.Mesh = dual.Mesh;
    for (VertexClass c : dual.VertexClasses)
    {
      in.Classes.push_back(static_cast<std::uint8_t>(c));
    }
    return in;
  }();
  return input;
}
} // namespace

TEST(FlipOptimizer, DualTorusEndsAboveTenDegreesWithNoTetBelowSix)
{
  // The dual covers the torus' flat tops with thin lenses of flat tets whose vertices all lie
  // on the surface; before the lens peel it stalled at 0.1 degrees with 46 tets below 6.
  const DualInput& in = DualTorus();
  Progress progress;
  FlipOptimizerParameters p;
  p.NumberOfThreads = 1;
  p.FitSurface = false; // the surface vertices stay on the input's surface (checked below)
  const FlipOptimizerResult r = FlipOptimizer(p).Run(in.Mesh, &in.Classes, &in.Labels, progress);
  ASSERT_NE(r.Reason, StopReason::Error) << r.Message;
  const ValidityReport report = CheckTetMesh(r.Mesh);
  EXPECT_TRUE(report.Valid()) << report.Summary();
  EXPECT_GE(r.After.Q1.Min, r.Before.Q1.Min);
  EXPECT_GT(r.After.Q1.Min, 10.0);
  EXPECT_EQ(r.After.Below6, 0u);
  // With the dual's boundary sites pushed out and its pits filled (Algorithm.md section 4) the
  // flat tops go by single peels: measured 2026-12-23, 137 tets below 6 deg in, 21.7 deg
  // after, 11 boundary peels and no lens peel (main before: lens peels).
  EXPECT_GT(r.Flips[static_cast<int>(FlipKind::LensPeel)] +
              r.Flips[static_cast<int>(FlipKind::BoundaryPeel)],
    0u);
  // Every surface vertex is still near the input's surface (sliding projects back onto it, then
  // keeps its star's volume: Algorithm.md section 5): measured 0.26 voxel.
  const TetTopology input(in.Mesh);
  double worst = 0;
  for (int v = 0; v < input.NumberOfPoints(); ++v)
  {
    const std::vector<SurfaceTriangle> patch = SurfacePatch(input, v);
    const Vec3& x = r.Mesh.Points[v];
    const Vec3 q = ClosestPointOnPatch(patch, x);
    worst = std::max(worst, std::hypot(q[0] - x[0], q[1] - x[1], q[2] - x[2]));
  }
  std::printf("dual torus: surface vertices at most %.3f voxel from the input's surface\n",
    worst / in.Labels.Geometry.Spacing[0]);
  EXPECT_LT(worst, 0.35 * in.Labels.Geometry.Spacing[0]);
}

TEST(FlipOptimizer, SameResultForAnyNumberOfThreadsOnADualMesh)
{
  const DualInput& in = DualTorus();
  Progress progress;
  FlipOptimizerParameters one, two;
  one.NumberOfThreads = 1;
  two.NumberOfThreads = 2;
  const FlipOptimizerResult a = FlipOptimizer(one).Run(in.Mesh, &in.Classes, &in.Labels, progress);
  const FlipOptimizerResult b = FlipOptimizer(two).Run(in.Mesh, &in.Classes, &in.Labels, progress);
  EXPECT_EQ(a.Mesh.Points, b.Mesh.Points);
  EXPECT_EQ(a.Mesh.Tets, b.Mesh.Tets);
  EXPECT_EQ(a.Mesh.Material, b.Mesh.Material);
  EXPECT_EQ(a.Flips, b.Flips);
  EXPECT_EQ(a.MisassignedVoxelsBefore, b.MisassignedVoxelsBefore);
  EXPECT_EQ(a.MisassignedVoxelsAfter, b.MisassignedVoxelsAfter);
}

TEST(FlipOptimizer, WorkBudgetBoundsTheRunAndSaysSo)
{
  // The whole run pops at most WorkPerTet x input tets + 1000 tets from the queue; reaching the
  // budget ends the run with PassLimit and a message, and the mesh stays valid.
  const DualInput& in = DualTorus();
  Progress progress;
  FlipOptimizerParameters p;
  p.NumberOfThreads = 1;
  const FlipOptimizerResult full = FlipOptimizer(p).Run(in.Mesh, &in.Classes, &in.Labels, progress);
  EXPECT_EQ(full.WorkBudget, 100 * in.Mesh.Tets.size() + 1000);
  EXPECT_LT(full.QueuePops, full.WorkBudget);
  EXPECT_TRUE(full.Message.empty()) << full.Message;
  p.WorkPerTet = 1.0;
  const FlipOptimizerResult cut = FlipOptimizer(p).Run(in.Mesh, &in.Classes, &in.Labels, progress);
  ASSERT_GT(full.QueuePops, in.Mesh.Tets.size() + 1000) << "the test needs a longer run";
  EXPECT_EQ(cut.WorkBudget, in.Mesh.Tets.size() + 1000);
  EXPECT_EQ(cut.QueuePops, cut.WorkBudget);
  EXPECT_EQ(cut.Reason, StopReason::PassLimit);
  EXPECT_NE(cut.Message.find("work budget"), std::string::npos) << cut.Message;
  const ValidityReport report = CheckTetMesh(cut.Mesh);
  EXPECT_TRUE(report.Valid()) << report.Summary();
  EXPECT_GE(cut.After.Q1.Min, cut.Before.Q1.Min);
}

// The flip queue's heap must pop exactly what std::priority_queue popped (QueuePass counts
// stale entries as pops): interleaved pushes and pops, many equal ranks and repeated entries.
TEST(FlipOptimizer, RankQueuePopsAsAPriorityQueue)
{
  std::mt19937 random(7);
  std::uniform_int_distribution<int> rank(0, 40), slot(0, 200), op(0, 2);
  RankQueue queue;
  std::
    priority_queue<RankQueue::Entry, std::vector<RankQueue::Entry>, std::greater<RankQueue::Entry>>
      reference;
  std::size_t pops = 0;
  for (int step = 0; step < 200000; ++step)
  {
    if (op(random) > 0 || reference.empty())
    {
      const RankQueue::Entry e{ -0.5 + 0.01 * rank(random), slot(random) };
      queue.push(e);
      reference.push(e);
    }
    else
    {
      ASSERT_FALSE(queue.empty());
      ASSERT_EQ(queue.top(), reference.top()) << "at step " << step;
      queue.pop();
      reference.pop();
      ++pops;
    }
    ASSERT_EQ(queue.size(), reference.size());
  }
  EXPECT_GT(pops, 50000u);
  EXPECT_GT(queue.size(), 10000u);
  // Drain visits every entry once: the same multiset as the reference's.
  std::vector<RankQueue::Entry> drained, expected;
  queue.Drain([&](const RankQueue::Entry& e) { drained.push_back(e); });
  for (; !reference.empty(); reference.pop())
  {
    expected.push_back(reference.top());
  }
  std::sort(drained.begin(), drained.end());
  EXPECT_EQ(drained, expected);
  EXPECT_TRUE(queue.empty());
  queue.push({ 1.0, 3 });
  EXPECT_EQ(queue.top(), RankQueue::Entry(1.0, 3));
}
