// A protrusion's tip through the core chain (density -> clustering -> dual -> optimizer, the
// defaults, one thread), Documentation/Algorithm.md section 4 step 1: the synthetic "tail" (a
// rod of radius 5 mm, 2.27 voxels at 100^3, ending in a half ball whose apex is (100, 0, 0)).
// Its end's cluster wraps the rod's end; its site, the mean of its boundary points, lay a
// voxel and a half back, and the dual's triangles from it to the rod's next sites cut the end
// off. The site now goes to the cluster's farthest faces (SitePlacement, the protrusion rule).
// Distances are exact: beyond x = 60 the shape's surface is the rod's.
#include "Common/MeshValidity.h"
#include "Common/SyntheticVolumes.h"
#include "Common/Vec3.h"
#include "Flips/FlipOptimizer.h"
#include "SampleMeshes.h"
#include "SphereDistance.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

using namespace voxeltet;

namespace
{
const Vec3 Apex{ 100, 0, 0 };
constexpr double RodRadius = 5, RodEnd = 95, Near = 60; // mm; Near: where the rod's part starts

/// Signed distance to the tail's surface for points with x >= Near (the rod and its end).
double RodDistance(const Vec3& p)
{
  const double t = std::clamp(p[0], 0.0, RodEnd);
  return std::hypot(p[0] - t, p[1], p[2]) - RodRadius;
}

struct TipDistances
{
  double Apex = 0;          // apex to the mesh boundary, voxels
  double SurfaceToMesh = 0; // max over the rod's surface beyond Near, voxels
  double MeshToSurface = 0; // max over the boundary triangles beyond Near, voxels
};

TipDistances MeasureTip(const TetMesh& mesh, double voxel)
{
  std::vector<std::array<Vec3, 3>> triangles;
  TipDistances r;
  for (const auto& f : DomainBoundaryFaces(mesh))
  {
    const std::array<Vec3, 3> t{ mesh.Points[f[0]], mesh.Points[f[1]], mesh.Points[f[2]] };
    if (std::max({ t[0][0], t[1][0], t[2][0] }) < Near - 10)
      continue;
    triangles.push_back(t);
    if (std::min({ t[0][0], t[1][0], t[2][0] }) < Near)
      continue;
    const int n = 8; // samples 1/8 of an edge apart: under 0.25 voxel here
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j)
      {
        const Vec3 p =
          Axpy(double(j) / n, Sub(t[2], t[0]), Axpy(double(i) / n, Sub(t[1], t[0]), t[0]));
        r.MeshToSurface = std::max(r.MeshToSurface, std::abs(RodDistance(p)) / voxel);
      }
  }
  auto toMesh = [&](const Vec3& p)
  {
    double best = HUGE_VAL;
    for (const auto& t : triangles)
      best = std::min(best, Distance(p, ClosestOnTriangle(p, t[0], t[1], t[2])));
    return best / voxel;
  };
  r.Apex = toMesh(Apex);
  const int around = 48;
  for (int k = 0; k < around; ++k) // the rod, 0.9 mm apart along it, and its end's half ball
  {
    const double phi = 2 * M_PI * k / around;
    for (double x = Near; x <= RodEnd; x += 0.9)
      r.SurfaceToMesh = std::max(
        r.SurfaceToMesh, toMesh({ x, RodRadius * std::cos(phi), RodRadius * std::sin(phi) }));
    for (int e = 1; e <= 12; ++e)
    {
      const double theta = 0.5 * M_PI * e / 12; // from the rim (0) to the apex (pi / 2)
      r.SurfaceToMesh = std::max(r.SurfaceToMesh,
        toMesh({ RodEnd + RodRadius * std::sin(theta),
          RodRadius * std::cos(theta) * std::cos(phi),
          RodRadius * std::cos(theta) * std::sin(phi) }));
    }
  }
  return r;
}
} // namespace

// At 100^3 and N 2000 the end's cluster wraps the rod's end. Measured before the protrusion
// rule / with it: the dual's vertex nearest the apex 2.51 / 0.93 voxel, the optimised mesh's
// boundary 3.43 / 1.47 voxels from the apex, the tail end's two-sided Hausdorff 4.27 / 2.71
// voxels (the rod keeps about one vertex per cross-section: its chords cut 2 voxels). With
// the medial axis's rod rule (Algorithm.md section 2) and the clustering's cap following the
// rod's thickness (section 3, ClusterCap.h; it was 24 voxels everywhere): the optimised
// mesh's apex 1.34 -> 0.41 voxel, the rod's two-sided Hausdorff beyond x = 60 2.64 -> 1.31
// voxels; the dual's vertex nearest the apex 0.93 -> 1.53 (the end's cluster is smaller, its
// site is the optimizer's start only). With the thickness read at the inscribed balls' centres
// and the rod rule off the pairs' axis (session 15; main then 0.93 / 1.34 / 2.59 voxels, min
// dihedral 23.76): 2.13 / 1.00 / 1.03 voxels, 34.82 deg. The clustering's seeds 0-5 give
// 1.47-2.13 / 0.40-1.37 / 0.77-1.46 (session 14's rules at the same main: 1.51-2.13 /
// 0.57-1.14 / 0.80-1.26), so the first bound, 1.75 before, is now 2.25, and the apex's 1.25.
TEST(ProtrusionTips, TheTailsEndKeepsItsTip)
{
  const LabelGrid grid = MakeVolume("tail", 100);
  const double voxel = grid.Geometry.Spacing[0];
  const DualResult dual = MakeDualMesh(grid, 2000);
  double nearest = HUGE_VAL;
  for (const Vec3& p : dual.Mesh.Points)
    nearest = std::min(nearest, Distance(p, Apex) / voxel);
  FlipOptimizerParameters fp;
  fp.NumberOfThreads = 1;
  const FlipOptimizerResult optimized = OptimiseDual(dual, grid, fp);
  const TetMesh& mesh = optimized.Mesh;
  ASSERT_TRUE(CheckTetMesh(mesh).Valid()) << CheckTetMesh(mesh).Summary();
  const TipDistances d = MeasureTip(mesh, voxel);
  std::cout << "tail 100^3 N 2000: dual's vertex nearest the apex " << nearest
            << " voxel; optimised: apex to the mesh " << d.Apex << ", rod's surface to the mesh "
            << d.SurfaceToMesh << ", mesh to the rod's surface " << d.MeshToSurface
            << " voxel; min dihedral " << optimized.After.Q1.Min << " deg\n";
  EXPECT_LE(nearest, 2.25);
  // The deblurring's bound sigma / 2 (was sigma / 4: the target's apex 0.7 voxel short;
  // Algorithm.md section 5.1): the apex 1.07 -> 0.53 voxel, the rod 1.12 -> 0.97.
  EXPECT_LE(d.Apex, 0.8);
  EXPECT_LE(std::max(d.SurfaceToMesh, d.MeshToSurface), 1.75);
  // Issue 12's single-material floor: the last fit keeps the worst the queue left
  // (Algorithm.md section 5.1; it left the rod's tets at its floor, 22.53 deg, in session 20).
  EXPECT_GE(optimized.After.Q1.Min, 30.0);
}

// A thin rod oblique to the grid (the armadillo's ears: along (-0.5, 0.1, 0.86), radius 2.8
// voxels at its root on a ball of radius 14, tapering to a round end of radius 1.8), N 250
// (about 50 voxels a cluster, so the density and the caps act). Its axis is within 2.5 voxels
// of its boundary everywhere and broke into staircase "specks" (Algorithm.md section 2), so
// its end took the ball's feature size, and the cap of 8 voxels held the end to a few
// clusters. Measured (CLI, seeds 0 / 1 / 2), the end's half ball to the mesh before 1.74 /
// 2.56 / 2.37 voxels, with the ridge test and the cap's floor of 4 0.72 / 1.00 / 0.82.
TEST(ProtrusionTips, AThinRodsBluntEndGetsVerticesOnItsRim)
{
  const Vec3 root{ 36, 17, 18 }, axis = Normalized(Vec3{ -0.5, 0.1, 0.86 });
  const double length = 26, rootRadius = 2.8, endRadius = 1.8;
  const LabelGrid grid =
    MakeTaperedRod({ 52, 36, 62 }, root, axis, length, rootRadius, endRadius, 14);
  const DualResult dual = MakeDualMesh(grid, 250);
  FlipOptimizerParameters fp;
  fp.NumberOfThreads = 1;
  const FlipOptimizerResult optimized = OptimiseDual(dual, grid, fp);
  const TetMesh& mesh = optimized.Mesh;
  ASSERT_TRUE(CheckTetMesh(mesh).Valid()) << CheckTetMesh(mesh).Summary();
  std::vector<std::array<Vec3, 3>> triangles;
  for (const auto& f : DomainBoundaryFaces(mesh))
    triangles.push_back({ mesh.Points[f[0]], mesh.Points[f[1]], mesh.Points[f[2]] });
  auto toMesh = [&](const Vec3& p)
  {
    double best = HUGE_VAL;
    for (const auto& t : triangles)
      best = std::min(best, Distance(p, ClosestOnTriangle(p, t[0], t[1], t[2])));
    return best;
  };
  // The end's half ball, from its rim (theta 0) to the apex, against the mesh's boundary.
  const Vec3 centre = Axpy(length, axis, root);
  const Vec3 e1 = Normalized(Cross(axis, Vec3{ 1, 0, 0 })), e2 = Cross(axis, e1);
  double worst = 0;
  for (int e = 0; e <= 12; ++e)
    for (int k = 0; k < 48; ++k)
    {
      const double theta = 0.5 * M_PI * e / 12, phi = 2 * M_PI * k / 48;
      const Vec3 ring = Axpy(std::sin(phi), e2, Axpy(std::cos(phi), e1, Vec3{}));
      const Vec3 u = Axpy(std::cos(theta), ring, Axpy(std::sin(theta), axis, Vec3{}));
      worst = std::max(worst, toMesh(Axpy(endRadius, u, centre)));
    }
  std::cout << "thin rod's end: its half ball to the mesh " << worst << " voxel; min dihedral "
            << optimized.After.Q1.Min << " deg\n";
  EXPECT_LE(worst, 1.25);
  EXPECT_GE(optimized.After.Q1.Min, 18.0);
}
