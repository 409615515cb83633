// The vertex-constraint model of the optimizer (Flips/VertexConstraint.h, Documentation/
// Algorithm.md section 5) on synthetic multi-label volumes whose junction curves are known: a
// cube cut in octants (eight labels; on each face, the boundary and two labels meet along the
// four half-lines of a cross, four labels along the axes and all at the centre) and a cylinder
// cut in three 120-degree sectors (three labels along the axis, the boundary and two labels
// along three lines of the mantle). Through the whole core chain (density, clustering, dual,
// optimizer; one thread), with the surface fit off so that the input's piecewise-linear
// surfaces and curves are the constraints: every vertex that was on a junction curve of the
// dual is on that curve after the optimizer, the curves' lengths, the interfaces' areas and the
// materials' volumes stay within the bounds stated below, and sliding the curve vertices raises
// the quality.
#include "Common/MeshValidity.h"
#include "Common/TetQuality.h"
#include "Common/Vec3.h"
#include "Dual/DualTetrahedralizer.h"
#include "FlipTestUtilities.h"
#include "Flips/FlipOptimizer.h"
#include "Flips/SurfaceTarget.h"
#include "Flips/TetTopology.h"
#include "Flips/VertexConstraint.h"
#include "SampleMeshes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <set>
#include <vector>

using namespace voxeltet;

namespace
{
using Materials = std::vector<std::int32_t>;

/// Eight labels by octant inside a cube of half-width h (in voxels), background around it.
LabelGrid OctantCube(int n, double h)
{
  return MakeCentredGrid({ n, n, n },
    [h](double x, double y, double z) -> std::int32_t
    {
      if (std::max({ std::abs(x), std::abs(y), std::abs(z) }) > h)
      {
        return 0;
      }
      return 1 + (x > 0) + 2 * (y > 0) + 4 * (z > 0);
    });
}

/// Three 120-degree sectors (labels 1..3) of a cylinder of radius r and half-length h along z.
LabelGrid SectorCylinder(int n, double r, double h)
{
  return MakeCentredGrid({ n, n, n },
    [r, h](double x, double y, double z) -> std::int32_t
    {
      if (x * x + y * y > r * r || std::abs(z) > h)
      {
        return 0;
      }
      const double angle = std::atan2(y, x) + M_PI; // [0, 2 pi]
      return 1 + std::min(2, static_cast<int>(angle / (2 * M_PI / 3)));
    });
}

/// The dual mesh of the grid at N vertices and its vertex classes (one thread).
DualResult Dual(const LabelGrid& grid, int n)
{
  return MakeDualMesh(grid, n);
}

FlipOptimizerResult Optimize(const DualResult& dual,
  const LabelGrid& grid,
  bool curves,
  bool fit,
  int threads = 1)
{
  FlipOptimizerParameters p;
  p.SmoothCurveVertices = curves;
  p.FitSurface = fit;
  p.RelabelInterfaceSlivers = false; // a relabel drops curve vertices off their curves
  p.NumberOfThreads = threads;
  std::vector<std::uint8_t> classes(dual.VertexClasses.size());
  std::transform(dual.VertexClasses.begin(),
    dual.VertexClasses.end(),
    classes.begin(),
    [](VertexClass v) { return static_cast<std::uint8_t>(v); });
  Progress progress;
  return FlipOptimizer(p).Run(dual.Mesh, &classes, &grid, progress);
}

/// The junction curves of a mesh: per set of three or more materials, its edges (as the
/// constraint model sees them: the materials around the edge equal its ends').
struct Curves
{
  std::map<Materials, std::vector<std::array<int, 2>>> Edges;
  std::vector<Materials> Around; // per vertex, MaterialsAround
};

Curves FindCurves(const TetMesh& mesh)
{
  TetTopology topo(mesh);
  Curves c;
  c.Around.resize(topo.NumberOfPoints());
  for (int v = 0; v < topo.NumberOfPoints(); ++v)
  {
    c.Around[v] = MaterialsAround(topo, v);
  }
  for (int v = 0; v < topo.NumberOfPoints(); ++v)
  {
    if (c.Around[v].size() < 3)
    {
      continue;
    }
    for (const CurveSegment& s : JunctionCurve(topo, v))
    {
      // The other end of the segment: the vertex at that point among v's neighbours.
      const Vec3& other = s[0] == topo.Point(v) ? s[1] : s[0];
      for (int t : topo.VertexTets(v))
        for (int w : topo.Tet(t))
          if (w != v && topo.Point(w) == other)
            c.Edges[c.Around[v]].push_back({ std::min(v, w), std::max(v, w) });
    }
  }
  for (auto& [m, edges] : c.Edges)
  {
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  }
  return c;
}

double Length(const TetMesh& mesh, const std::vector<std::array<int, 2>>& edges)
{
  double l = 0;
  for (const auto& e : edges)
  {
    l += Distance(mesh.Points[e[0]], mesh.Points[e[1]]);
  }
  return l;
}

double DistanceToCurve(const Vec3& p,
  const TetMesh& mesh,
  const std::vector<std::array<int, 2>>& edges)
{
  std::vector<CurveSegment> segments;
  for (const auto& e : edges)
  {
    segments.push_back({ mesh.Points[e[0]], mesh.Points[e[1]] });
  }
  return Distance(p, ClosestPointOnCurve(segments, p));
}

/// The bounds every case must keep (fit off: the input's surfaces and curves are the
/// constraints). The dual's curves zigzag by a voxel about the straight lines; a vertex sliding
/// on such a curve cuts a corner of it, so the curve gets shorter (by 18-20 % here, most of it
/// from the boundary peels and flips that change the curves near the sharp edges of the
/// domain), while its vertices stay on the dual's curve. Measured 0.257 on the octant cube
/// with the peel across interfaces and the dual's pit fill: a curve 31.1 long in the dual
/// ends 23.1 long.
struct Bounds
{
  double CurveLength = 0.27; // relative change of each curve's length
  double InterfaceArea =
    0.10;                // relative change of each interface's area (1 % of the largest or more)
  double Volume = 0.025; // relative change of each material's volume
  double MinimumDihedral = 0.0; // degrees, after the optimizer
};

void CheckCase(const LabelGrid& grid, int n, const Bounds& bounds)
{
  const DualResult dual = Dual(grid, n);
  ASSERT_FALSE(dual.Mesh.Tets.empty()) << dual.Message;
  ASSERT_TRUE(CheckTetMesh(dual.Mesh).Valid());
  const FlipOptimizerResult on = Optimize(dual, grid, true, false);
  const FlipOptimizerResult off = Optimize(dual, grid, false, false);
  ASSERT_NE(on.Reason, StopReason::Error) << on.Message;
  const ValidityReport report = CheckTetMesh(on.Mesh);
  EXPECT_TRUE(report.Valid()) << report.Summary();
  EXPECT_TRUE(CheckTetMesh(off.Mesh).Valid());
  // Every vertex on a junction curve of the dual is on that curve (the dual's polyline).
  const Curves input = FindCurves(dual.Mesh);
  ASSERT_FALSE(input.Edges.empty());
  std::size_t moved = 0, checked = 0;
  for (const auto& [materials, edges] : input.Edges)
  {
    std::set<int> vertices;
    for (const auto& e : edges)
      vertices.insert(e.begin(), e.end());
    for (int v : vertices)
    {
      ++checked;
      moved += !(on.Mesh.Points[v] == dual.Mesh.Points[v]);
      EXPECT_LT(DistanceToCurve(on.Mesh.Points[v], dual.Mesh, edges), 1e-9) << "vertex " << v;
    }
  }
  EXPECT_GT(moved, checked / 10) << "curve vertices that slid, of " << checked;
  double worst[3] = { 0, 0, 0 }; // relative changes: curve length, interface area, volume
  // The curves, with the same material sets, and their lengths.
  const Curves output = FindCurves(on.Mesh);
  for (const auto& [materials, edges] : input.Edges)
  {
    const auto it = output.Edges.find(materials);
    ASSERT_NE(it, output.Edges.end());
    const double before = Length(dual.Mesh, edges), after = Length(on.Mesh, it->second);
    EXPECT_NEAR(after, before, bounds.CurveLength * before);
    worst[0] = std::max(worst[0], std::abs(after - before) / before);
  }
  const auto areasBefore = fliptest::InterfaceAreas(dual.Mesh),
             areasAfter = fliptest::InterfaceAreas(on.Mesh);
  double largest = 0;
  for (const auto& [pair, area] : areasBefore)
  {
    largest = std::max(largest, area);
  }
  for (const auto& [pair, area] : areasBefore)
  {
    if (area < 0.01 * largest)
    {
      continue; // a sliver of an interface where two labels touch at a point (octants 0, 6)
    }
    worst[1] = std::max(worst[1], std::abs(areasAfter.at(pair) - area) / area);
    EXPECT_NEAR(areasAfter.at(pair), area, bounds.InterfaceArea * area)
      << pair.first << "/" << pair.second;
  }
  const auto volumesBefore = fliptest::Volumes(dual.Mesh),
             volumesAfter = fliptest::Volumes(on.Mesh);
  for (const auto& [m, volume] : volumesBefore)
  {
    worst[2] = std::max(worst[2], std::abs(volumesAfter.at(m) - volume) / volume);
    EXPECT_NEAR(volumesAfter.at(m), volume, bounds.Volume * volume) << "material " << m;
  }
  EXPECT_GT(on.After.Q1.Min, bounds.MinimumDihedral);
  // Sliding the curve vertices leaves fewer bad tets. Below 18 deg: with the dual's boundary
  // sites pushed out (Algorithm.md section 4) the sector cylinder has 3 tets below 12 deg either
  // way and 4 against 10 below 18 (measured 2026-12-23; before, fewer below 12). The worst tet
  // lies at a sharp edge of the domain either way, its vertices fixed or on the cube's edges, so
  // the minimum is not compared: the octant cube's is 6.38 deg against 6.54 without the curve
  // slides since the slides keep near their patch (Algorithm.md section 5; 2.02 both before).
  // Since session 16 (the rescue of tets below 12 deg after the first queue pass) neither run has a
  // tet below 18 deg on the sector cylinder (measured: min 20.10 with the slides against 18.11
  // without): then the slides must give the higher minimum.
  EXPECT_LE(on.After.Below6, off.After.Below6);
  EXPECT_LE(on.After.Below12, off.After.Below12);
  if (off.After.Below18 > 0)
  {
    EXPECT_LT(on.After.Below18, off.After.Below18);
  }
  else
  {
    EXPECT_EQ(on.After.Below18, 0u);
    EXPECT_GT(on.After.Q1.Min, off.After.Q1.Min);
  }
  std::printf("curves on: min %.2f, below 6/12/18: %zu/%zu/%zu, mean Q4 %.4f; off: min %.2f, "
              "%zu/%zu/%zu, %.4f; %zu of %zu curve vertices moved; largest changes: curve length "
              "%.4f, interface area %.4f, volume %.4f\n",
    on.After.Q1.Min,
    on.After.Below6,
    on.After.Below12,
    on.After.Below18,
    on.After.Q4.Mean,
    off.After.Q1.Min,
    off.After.Below6,
    off.After.Below12,
    off.After.Below18,
    off.After.Q4.Mean,
    moved,
    checked,
    worst[0],
    worst[1],
    worst[2]);
}
} // namespace

TEST(VertexConstraint, OctantCubeKeepsItsCurvesInterfacesAndVolumes)
{
  Bounds b;
  b.MinimumDihedral =
    0.5; // measured 0.75: a flat tet of the dual on a cube edge, four fixed vertices
  CheckCase(OctantCube(30, 12), 1500, b);
}

TEST(VertexConstraint, SectorCylinderKeepsItsCurvesInterfacesAndVolumes)
{
  Bounds b;
  b.MinimumDihedral = 0.3; // measured 0.40: a flat tet of the dual at a rim, raised by nothing
  CheckCase(SectorCylinder(32, 13, 13), 1500, b);
}

TEST(VertexConstraint, FittedCurvesStayValidAndDoNotDependOnTheThreads)
{
  // With the surface fit, curve vertices the fit put on the smooth target curve slide along
  // it; the result is the same for one and two threads, bit for bit.
  const LabelGrid grid = SectorCylinder(32, 13, 13);
  const DualResult dual = Dual(grid, 1500);
  const FlipOptimizerResult one = Optimize(dual, grid, true, true, 1);
  const FlipOptimizerResult two = Optimize(dual, grid, true, true, 2);
  EXPECT_TRUE(CheckTetMesh(one.Mesh).Valid());
  EXPECT_EQ(one.Mesh.Points, two.Mesh.Points);
  EXPECT_EQ(one.Mesh.Tets, two.Mesh.Tets);
  EXPECT_GT(one.SurfaceFitMoves, 0u);
}

namespace
{
/// A square pyramid of apex (0, 0, height) over the base [-1, 1]^2 at z = 0, four tets around
/// an interior point: the apex is a boundary patch vertex with the four side faces.
TetMesh Pyramid(double height)
{
  TetMesh mesh;
  mesh.Points = { { 0, 0, height },
    { -1, -1, 0 },
    { 1, -1, 0 },
    { 1, 1, 0 },
    { -1, 1, 0 },
    { 0, 0, 0.25 * height } };
  for (int i = 0; i < 4; ++i)
  {
    std::array<int, 4> t{ 0, 1 + i, 1 + (i + 1) % 4, 5 };
    const auto& p = mesh.Points;
    if (SignedVolume(p[t[0]], p[t[1]], p[t[2]], p[t[3]]) < 0)
    {
      std::swap(t[1], t[2]);
    }
    mesh.Tets.push_back(t);
    mesh.Material.push_back(0);
  }
  return mesh;
}
} // namespace

TEST(VertexConstraint, ASharpTipKeepsItsAnchor)
{
  // A sharp tip (|sum of its faces' area vectors| / area 0.24) may not slide down its cone:
  // its surface may move at most 1/20 of its mean surface edge (0.21 here) from where it was
  // captured (Algorithm.md section 5, tips kept; the armadillo's tail and ears). A blunt apex
  // (0.98) is bound as a neighbour of the sharp corners of its base (they share its tets; the
  // ring round a tip, Capture): it was free before the ring rule.
  const TetMesh sharp = Pyramid(4.0);
  ASSERT_TRUE(CheckTetMesh(sharp).Valid()) << CheckTetMesh(sharp).Summary();
  TetTopology topo(sharp);
  ConstraintModel model;
  model.Capture(topo, true, true, 1, nullptr);
  const VertexConstraint c = model.Compute(topo, 0, 1);
  ASSERT_EQ(c.Mobility, VertexConstraint::Surface);
  EXPECT_FALSE(KeepsAnchor(topo, 0, { 0, 0, 3.7 }, c));   // 0.3 down the axis
  EXPECT_FALSE(KeepsAnchor(topo, 0, { 0.2, 0, 3.2 }, c)); // down a side
  EXPECT_TRUE(KeepsAnchor(topo, 0, { 0, 0, 3.85 }, c));   // within the reach
  EXPECT_TRUE(KeepsAnchor(topo, 0, { 0.05, 0, 4.0 }, c)); // sideways, a little
  const TetMesh blunt = Pyramid(0.2);
  TetTopology flat(blunt);
  ConstraintModel free;
  free.Capture(flat, true, true, 1, nullptr);
  const VertexConstraint d = free.Compute(flat, 0, 1);
  ASSERT_EQ(d.Mobility, VertexConstraint::Surface);
  EXPECT_FALSE(KeepsAnchor(flat, 0, { 0.5, 0, 0.1 }, d)); // its surface 0.13 below the anchor
  EXPECT_TRUE(KeepsAnchor(flat, 0, { 0.05, 0, 0.2 }, d)); // within the reach (0.075)
}
