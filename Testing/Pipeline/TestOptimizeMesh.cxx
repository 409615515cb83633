// The flip optimiser on real tetrahedralizer meshes (density -> clustering -> dual, through the
// cores' APIs with default parameters): the output is valid, no vertex leaves its interface,
// the worst quality never decreases and, on the sphere, ends above the paper's 16.3 degrees
// and the 25 (curved-surface vertices slide on the input's surface).
// Larger cases (sphere 36000) are in voxeltet-bench-flips.
#include "Clustering/DiscreteCVD.h"
#include "Common/MeshValidity.h"
#include "Common/SyntheticVolumes.h"
#include "Common/TetQuality.h"
#include "Density/MedialAxisDensity.h"
#include "Dual/DualTetrahedralizer.h"
#include "Flips/FlipOptimizer.h"
#include "Flips/Smoothing.h"
#include "Flips/TetTopology.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

using namespace voxeltet;

namespace
{
struct RawMesh
{
  LabelGrid Labels;
  TetMesh Mesh;
  std::vector<std::uint8_t> Classes;
};

RawMesh MakeRawMesh(const char* volume, int n, int vertices)
{
  RawMesh raw;
  raw.Labels = MakeVolume(volume, n);
  Progress progress;
  MedialAxisDensityParameters dp;
  dp.NumberOfVertices = vertices;
  const auto density = MedialAxisDensity(dp).Run(raw.Labels, {}, progress);
  ClusteringParameters cp;
  cp.NumberOfClusters = vertices;
  const auto clusters = DiscreteCVD(cp).Run(raw.Labels, density.Density, progress);
  const auto dual = DualTetrahedralizer(DualParameters{})
                      .Run(raw.Labels, clusters.ClusterId, clusters.Sites, progress);
  EXPECT_NE(dual.Reason, StopReason::Error) << dual.Message;
  raw.Mesh = dual.Mesh;
  for (VertexClass c : dual.VertexClasses)
  {
    raw.Classes.push_back(static_cast<std::uint8_t>(c));
  }
  return raw;
}

/// The surface triangles (domain boundary and interfaces) of a mesh.
std::vector<SurfaceTriangle> SurfaceTriangles(const TetMesh& mesh)
{
  const TetTopology topo(mesh);
  std::vector<SurfaceTriangle> triangles;
  for (int t = 0; t < topo.NumberOfSlots(); ++t)
  {
    for (int f = 0; f < 4; ++f)
    {
      if (topo.IsSurfaceFace(t, f))
      {
        const auto& tet = topo.Tet(t);
        triangles.push_back({ topo.Point(tet[TetFaces[f][0]]),
          topo.Point(tet[TetFaces[f][1]]),
          topo.Point(tet[TetFaces[f][2]]) });
      }
    }
  }
  return triangles;
}

/// Only interior and interface vertices moved (curve and corner vertices are fixed), and every
/// interface vertex that moved lies on the input's surface (boundary or interface triangles)
/// within 1e-9 of the mesh size: planar ones in their plane, curved ones slid on it.
/// fitted: the surface fit ran (FitSurface with the image): the vertices then stay within
/// two voxels of the input's surface (Documentation/Algorithm.md section 5.1) and the volume
/// balance's voxel (section 5.2), else on it.
void ExpectVerticesOnTheirInterfaces(const TetMesh& before,
  const FlipOptimizerResult& r,
  double fitted = 0)
{
  const std::vector<SurfaceTriangle> surface = SurfaceTriangles(before);
  Vec3 low = before.Points[0], high = before.Points[0];
  for (const Vec3& p : before.Points)
  {
    for (int k = 0; k < 3; ++k)
    {
      low[k] = std::min(low[k], p[k]);
      high[k] = std::max(high[k], p[k]);
    }
  }
  const double size = std::hypot(high[0] - low[0], high[1] - low[1], high[2] - low[2]);
  std::size_t slid = 0;
  for (std::size_t v = 0; v < before.Points.size(); ++v)
  {
    const Vec3& was = before.Points[v];
    const Vec3& now = r.Mesh.Points[v];
    if (now == was)
    {
      continue;
    }
    EXPECT_LE(r.VertexClasses[v], 1) << "a curve or corner vertex moved";
    if (r.VertexClasses[v] == 1)
    {
      const Vec3 q = ClosestPointOnPatch(surface, now);
      const double d = std::hypot(q[0] - now[0], q[1] - now[1], q[2] - now[2]);
      EXPECT_LE(d, std::max(1e-9 * size, fitted)) << "vertex " << v << " left the input's surface";
      ++slid;
    }
  }
  std::printf("  %zu interface vertices moved, all checked against the input's surface\n", slid);
}

void PrintTable3(const char* name, const FlipOptimizerResult& r)
{
  std::printf("%s: %zu tets, Q1 min %.2f -> %.2f, mean %.2f -> %.2f, Q4 mean %.3f -> %.3f, "
              "<6/12/18 deg %zu/%zu/%zu -> %zu/%zu/%zu, misassigned voxels %zu -> %zu, moves %zu, "
              "rounds %d\n",
    name,
    r.After.NumberOfTets,
    r.Before.Q1.Min,
    r.After.Q1.Min,
    r.Before.Q1.Mean,
    r.After.Q1.Mean,
    r.Before.Q4.Mean,
    r.After.Q4.Mean,
    r.Before.Below6,
    r.Before.Below12,
    r.Before.Below18,
    r.After.Below6,
    r.After.Below12,
    r.After.Below18,
    r.MisassignedVoxelsBefore,
    r.MisassignedVoxelsAfter,
    r.VertexMoves,
    r.Rounds);
}

/// Runs the optimiser (with the image for the boundary pass) and checks the common properties.
FlipOptimizerResult Optimize(const char* name,
  const RawMesh& raw,
  bool withImage,
  const FlipOptimizerParameters& p = {})
{
  EXPECT_TRUE(CheckTetMesh(raw.Mesh).Valid()) << CheckTetMesh(raw.Mesh).Summary();
  Progress progress;
  const FlipOptimizerResult r =
    FlipOptimizer(p).Run(raw.Mesh, &raw.Classes, withImage ? &raw.Labels : nullptr, progress);
  EXPECT_NE(r.Reason, StopReason::Error) << r.Message;
  const ValidityReport report = CheckTetMesh(r.Mesh);
  EXPECT_TRUE(report.Valid()) << report.Summary();
  EXPECT_GE(r.After.Q1.Min, r.Before.Q1.Min);
  EXPECT_LE(r.After.Below12, r.Before.Below12);
  const auto& spacing = raw.Labels.Geometry.Spacing;
  const double voxel = std::max({ spacing[0], spacing[1], spacing[2] });
  // The volume balance after the fit moves a vertex by at most the finest spacing more.
  const double balance = p.BalanceVolumes ? std::min({ spacing[0], spacing[1], spacing[2] }) : 0;
  // A vertex the boundary enhancement put on a patch slides on that patch, not on the input's
  // (Algorithm.md section 5, the constraint model): one voxel more (two-materials N 2000: 13.46
  // against the 13.2 of two voxels and the balance's one).
  const double enhanced = withImage && p.BoundaryEnhancement ? voxel : 0;
  ExpectVerticesOnTheirInterfaces(
    raw.Mesh, r, withImage && p.FitSurface ? 2 * voxel + balance + enhanced : 0.0);
  PrintTable3(name, r);
  return r;
}
} // namespace

TEST(OptimizeMesh, SphereEndsAboveThePapersMinimumDihedralAngle)
{
  // The paper's first case: 50^3 voxels, 500 vertices. The 4000 and 36000 vertex spheres are
  // in voxeltet-bench-flips (where the minimum stays lower: see its table).
  const RawMesh raw = MakeRawMesh("sphere", 50, 500);
  const FlipOptimizerResult r = Optimize("sphere-500", raw, true);
  EXPECT_GT(r.After.Q1.Min, 16.31); // the paper's Table 1, S3
  EXPECT_EQ(r.After.Below18, 0u);
  // Above the goal of 25 degrees thanks to the sliding of the curved-surface
  // vertices: measured 40.05 degrees on 2026-12-14 (the default target, 40, is reached).
  EXPECT_GT(r.After.Q1.Min, 35.0);
}

TEST(OptimizeMesh, TwoMaterialsKeepValidInterfaces)
{
  const RawMesh raw = MakeRawMesh("two-materials", 50, 2000);
  const FlipOptimizerResult r = Optimize("two-materials-2000", raw, true);
  std::map<int, std::size_t> tets;
  for (int m : r.Mesh.Material)
  {
    ++tets[m];
  }
  EXPECT_EQ(tets.size(), 2u);
}

TEST(OptimizeMesh, TorusWithoutImageKeepsEveryMaterialVolume)
{
  const RawMesh raw = MakeRawMesh("torus", 50, 2000);
  FlipOptimizerParameters p;
  p.RemoveBoundarySlivers = false;
  p.SmoothBoundaryVertices = false; // sliding re-chords the surface: the volume changes
  const FlipOptimizerResult r = Optimize("torus-2000", raw, false, p);
  // Without the boundary pass and the sliver removal the surface is kept, and so the volume
  // (up to the rounding of the sums).
  double before = 0, after = 0;
  for (const auto& t : raw.Mesh.Tets)
    before += SignedVolume(
      raw.Mesh.Points[t[0]], raw.Mesh.Points[t[1]], raw.Mesh.Points[t[2]], raw.Mesh.Points[t[3]]);
  for (const auto& t : r.Mesh.Tets)
    after += SignedVolume(
      r.Mesh.Points[t[0]], r.Mesh.Points[t[1]], r.Mesh.Points[t[2]], r.Mesh.Points[t[3]]);
  EXPECT_NEAR(after, before, 1e-9 * before);
}

TEST(OptimizeMesh, IsDeterministicOnADualMesh)
{
  const RawMesh raw = MakeRawMesh("two-materials", 40, 800);
  Progress progress;
  const FlipOptimizerResult a =
    FlipOptimizer({}).Run(raw.Mesh, &raw.Classes, &raw.Labels, progress);
  const FlipOptimizerResult b =
    FlipOptimizer({}).Run(raw.Mesh, &raw.Classes, &raw.Labels, progress);
  EXPECT_EQ(a.Mesh.Tets, b.Mesh.Tets);
  EXPECT_EQ(a.Mesh.Points, b.Mesh.Points);
  EXPECT_EQ(a.Mesh.Material, b.Mesh.Material);
}
