// The dual tetrahedralisation core (Documentation/Algorithm.md section 4) on clusterings built
// here: blocks of voxels (a degenerate, co-spherical lattice of sites: a stress test for the
// predicates) and discrete Voronoi diagrams of random sites (whose dual is their Delaunay
// triangulation), both with sites snapped on the boundary as the clustering's constrained sites
// are.
#include "Clustering/DiscreteCVD.h"
#include "Common/MeshValidity.h"
#include "Common/SyntheticVolumes.h"
#include "Common/TetQuality.h"
#include "Dual/DiscreteDual.h"
#include "Dual/DualTetrahedralizer.h"
#include "Dual/ManifoldRepair.h"
#include "Dual/SiteTriangulation.h"
#include "SampleMeshes.h"   // Testing/Common: MakeDualMesh
#include "SphereDistance.h" // Testing/Common: the exact-sphere Hausdorff distance

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <tuple>

using namespace voxeltet;

namespace
{
struct Clustering
{
  std::vector<std::int32_t> ClusterId;
  std::vector<ClusterSite> Sites;
};

std::int32_t LabelAt(const LabelGrid& grid, int i, int j, int k)
{
  const auto& d = grid.Geometry.Dims;
  if (i < 0 || j < 0 || k < 0 || i >= d[0] || j >= d[1] || k >= d[2])
  {
    return Outside;
  }
  return grid.Material[grid.Geometry.Index(i, j, k)];
}

constexpr int Face[6][3] = { { -1, 0, 0 },
  { 1, 0, 0 },
  { 0, -1, 0 },
  { 0, 1, 0 },
  { 0, 0, -1 },
  { 0, 0, 1 } };

// Labels of a voxel and its 6 neighbours (ascending), and the mean of its faces on the boundary
// set (Documentation/Algorithm.md section 3, beta_p), in grid coordinates.
std::set<std::int32_t> LabelsAround(const LabelGrid& grid, int i, int j, int k, Vec3& beta)
{
  std::set<std::int32_t> labels{ LabelAt(grid, i, j, k) };
  const Vec3 c = grid.Geometry.Centre(i, j, k);
  beta = { 0, 0, 0 };
  int faces = 0;
  for (const auto& f : Face)
  {
    const std::int32_t other = LabelAt(grid, i + f[0], j + f[1], k + f[2]);
    if (other != LabelAt(grid, i, j, k))
    {
      labels.insert(other);
      for (int a = 0; a < 3; ++a)
      {
        beta[a] += c[a] + 0.5 * f[a] * grid.Geometry.Spacing[a];
      }
      ++faces;
    }
  }
  for (int a = 0; a < 3; ++a)
  {
    beta[a] = faces > 0 ? beta[a] / faces : c[a];
  }
  return labels;
}

// Sites as the clustering constrains them: the mean boundary point of the cluster's voxels of
// the highest class present, or the centroid of an interior cluster.
void PlaceSites(const LabelGrid& grid, Clustering& clustering)
{
  struct Accumulator
  {
    int Class = -1;
    Vec3 Sum{ 0, 0, 0 };
    double Count = 0;
    std::set<std::int32_t> Labels;
  };
  std::vector<Accumulator> acc(clustering.Sites.size());
  const auto& d = grid.Geometry.Dims;
  for (int k = 0; k < d[2]; ++k)
    for (int j = 0; j < d[1]; ++j)
      for (int i = 0; i < d[0]; ++i)
      {
        const int c = clustering.ClusterId[grid.Geometry.Index(i, j, k)];
        if (c < 0)
        {
          continue;
        }
        Vec3 beta;
        const auto labels = LabelsAround(grid, i, j, k, beta);
        const int cls = std::min(3, static_cast<int>(labels.size()) - 1);
        Accumulator& a = acc[c];
        if (cls > a.Class)
        {
          a = Accumulator();
          a.Class = cls;
        }
        if (cls == a.Class)
        {
          const Vec3 p = cls > 0 ? beta : grid.Geometry.Centre(i, j, k);
          for (int x = 0; x < 3; ++x)
          {
            a.Sum[x] += p[x];
          }
          a.Count += 1;
          a.Labels.insert(labels.begin(), labels.end());
        }
      }
  for (std::size_t c = 0; c < acc.size(); ++c)
  {
    ClusterSite& s = clustering.Sites[c];
    const Accumulator& a = acc[c];
    s.Position =
      grid.Geometry.ToWorld({ a.Sum[0] / a.Count, a.Sum[1] / a.Count, a.Sum[2] / a.Count });
    s.Class = static_cast<VertexClass>(std::max(0, a.Class));
    int n = 0;
    for (std::int32_t l : a.Labels)
    {
      if (n < 4)
      {
        s.Materials[n++] = l;
      }
    }
  }
}

// Clusters = blocks of b^3 voxels split by material; ids in scan order.
Clustering BlockClustering(const LabelGrid& grid, int b)
{
  Clustering clustering;
  clustering.ClusterId.assign(grid.Material.size(), -1);
  std::map<std::tuple<int, int, int, int>, int> ids;
  const auto& d = grid.Geometry.Dims;
  for (int k = 0; k < d[2]; ++k)
    for (int j = 0; j < d[1]; ++j)
      for (int i = 0; i < d[0]; ++i)
      {
        const std::size_t p = grid.Geometry.Index(i, j, k);
        if (grid.Material[p] < 0)
        {
          continue;
        }
        const auto key = std::make_tuple(i / b, j / b, k / b, grid.Material[p]);
        const auto it = ids.emplace(key, static_cast<int>(ids.size())).first;
        clustering.ClusterId[p] = it->second;
      }
  clustering.Sites.resize(ids.size());
  PlaceSites(grid, clustering);
  return clustering;
}

// Discrete Voronoi diagram of `count` random domain voxels (nearest seed, brute force: small
// grids only), then boundary-snapped sites. Empty cells cannot happen: a seed is its own voxel.
Clustering VoronoiClustering(const LabelGrid& grid, int count, std::uint32_t seed)
{
  std::vector<std::size_t> domain;
  for (std::size_t p = 0; p < grid.Material.size(); ++p)
  {
    if (grid.Material[p] >= 0)
    {
      domain.push_back(p);
    }
  }
  std::mt19937 rng(seed);
  std::shuffle(domain.begin(), domain.end(), rng);
  count = std::min<int>(count, static_cast<int>(domain.size()));
  std::vector<Vec3> seeds(count);
  for (int s = 0; s < count; ++s)
  {
    int i, j, k;
    grid.Geometry.IJK(domain[s], i, j, k);
    seeds[s] = grid.Geometry.Centre(i, j, k);
  }
  Clustering clustering;
  clustering.ClusterId.assign(grid.Material.size(), -1);
  for (std::size_t p : domain)
  {
    int i, j, k;
    grid.Geometry.IJK(p, i, j, k);
    const Vec3 c = grid.Geometry.Centre(i, j, k);
    double best = HUGE_VAL;
    for (int s = 0; s < count; ++s)
    {
      const double d2 = (c[0] - seeds[s][0]) * (c[0] - seeds[s][0]) +
                        (c[1] - seeds[s][1]) * (c[1] - seeds[s][1]) +
                        (c[2] - seeds[s][2]) * (c[2] - seeds[s][2]);
      if (d2 < best)
      {
        best = d2;
        clustering.ClusterId[p] = s;
      }
    }
  }
  clustering.Sites.resize(count);
  PlaceSites(grid, clustering);
  return clustering;
}

DualResult Mesh(const LabelGrid& grid, const Clustering& c, int threads = 0)
{
  DualParameters parameters;
  parameters.NumberOfThreads = threads;
  Progress progress;
  return DualTetrahedralizer(parameters).Run(grid, c.ClusterId, c.Sites, progress);
}

// Every mesh goes through the one checker, with no material exempted.
void ExpectValid(const DualResult& r, std::size_t sites)
{
  ASSERT_EQ(r.Reason, StopReason::Converged) << r.Message;
  EXPECT_EQ(r.Mesh.Points.size(), sites);
  EXPECT_GT(r.Mesh.Tets.size(), 0u);
  const ValidityReport report = CheckTetMesh(r.Mesh);
  EXPECT_TRUE(report.Valid()) << report.Summary();
  EXPECT_EQ(r.Statistics.FallbackRepairs, 0u);
}

double MaxRelativeVolumeError(const DualResult& r)
{
  double worst = 0;
  for (std::size_t m = 0; m < r.Statistics.VoxelVolume.size(); ++m)
  {
    const double v = r.Statistics.VoxelVolume[m];
    worst = std::max(worst, std::abs(r.Statistics.MaterialVolume[m] - v) / v);
  }
  return worst;
}

} // namespace

TEST(DualTetrahedralizer, SphereBlocksGiveAValidMeshWithEverySiteAVertex)
{
  const LabelGrid grid = MakeVolume("sphere", 40);
  const Clustering c = BlockClustering(grid, 4);
  const DualResult r = Mesh(grid, c);
  ExpectValid(r, c.Sites.size());
  // Boundary sites are means of boundary points, inside the convex surface: at 18 voxels of
  // radius the mesh is 3.8 % smaller than the voxels (measured 2026-12-14, this test).
  EXPECT_LT(MaxRelativeVolumeError(r), 0.05);
}

TEST(DualTetrahedralizer, SphereAtAbout4000SitesKeepsVolumeAndSurface)
{
  // Blocks of 4^3 on the 100^3 sphere: 4000-odd clusters, as the paper's second case.
  const LabelGrid grid = MakeVolume("sphere", 100);
  const Clustering c = BlockClustering(grid, 5);
  const DualResult r = Mesh(grid, c);
  ExpectValid(r, c.Sites.size());
  EXPECT_GT(c.Sites.size(), 3000u);
  EXPECT_LT(MaxRelativeVolumeError(r), 0.02);
  const double diagonal = 200.0 * std::sqrt(3.0);
  EXPECT_LT(HausdorffToSphere(r.Mesh, { 0, 0, 0 }, 100.0, 1.0).Hausdorff, 0.01 * diagonal);
}

TEST(DualTetrahedralizer, VoronoiSphereAgreesWithItsDiscreteDual)
{
  const LabelGrid grid = MakeVolume("sphere", 32);
  const Clustering c = VoronoiClustering(grid, 500, 7);
  const DualResult r = Mesh(grid, c);
  ExpectValid(r, c.Sites.size());
  EXPECT_GT(r.Statistics.DualQuadruples, 0u);
  // Measured 0.30 (2026-12-14, this test): the discrete Voronoi cells are not convex, and
  // co-spherical sites make ambiguous grid vertices.
  EXPECT_GT(r.Statistics.DualAgreement, 0.25) << r.Statistics.TetsInDual;
  EXPECT_LT(r.Statistics.MisplacedVoxelFraction, 0.1);
}

TEST(DualTetrahedralizer, TwoMaterialsShareTheirInterfaceFaceToFace)
{
  const LabelGrid grid = MakeVolume("two-materials", 48);
  const Clustering c = BlockClustering(grid, 4);
  const DualResult r = Mesh(grid, c);
  ExpectValid(r, c.Sites.size());
  const ValidityReport report = CheckTetMesh(r.Mesh);
  EXPECT_GT(report.InterfaceFaces, 0u);
  // The inner ball has 11 voxels of radius here: measured -6.8 % (2026-12-14, this test).
  EXPECT_LT(MaxRelativeVolumeError(r), 0.08);
}

TEST(DualTetrahedralizer, TorusAndThinPlateAreValid)
{
  for (const char* name : { "torus", "thin-plate" })
  {
    const LabelGrid grid = MakeVolume(name, 48);
    const Clustering c = BlockClustering(grid, 4);
    const DualResult r = Mesh(grid, c);
    SCOPED_TRACE(name);
    ExpectValid(r, c.Sites.size());
  }
}

TEST(DualTetrahedralizer, RandomBlobVolumesAllGiveValidMeshes)
{
  // 200 random label volumes of 1-4 labels, fixed seeds; clusterings alternate blocks and
  // Voronoi cells so both site layouts are covered.
  for (std::uint32_t seed = 1; seed <= 200; ++seed)
  {
    const int n = 16 + static_cast<int>(seed % 3) * 4;
    const LabelGrid grid = MakeRandomBlobs(n, 1 + static_cast<int>(seed % 4), seed);
    if (grid.NumberOfDomainVoxels() < 64)
    {
      continue;
    }
    const Clustering c = seed % 2
                           ? BlockClustering(grid, 2 + static_cast<int>(seed % 3))
                           : VoronoiClustering(grid, 60 + static_cast<int>(seed % 5) * 20, seed);
    const DualResult r = Mesh(grid, c);
    SCOPED_TRACE(seed);
    ExpectValid(r, c.Sites.size());
    if (HasFailure())
    {
      break;
    }
  }
}

TEST(DualTetrahedralizer, ACubeMeshedFromItsCornersIsExact)
{
  // A 4^3 voxel cube in a 6^3 grid, 8 clusters (its octants) whose sites are the cube's corners
  // on the voxel faces: the mesh is the cube, every voxel centre is in a tet of its label.
  LabelGrid grid;
  grid.Geometry.Dims = { 6, 6, 6 };
  grid.Geometry.Spacing = { 1.0, 2.0, 0.5 };
  grid.Geometry.Origin = { 10, -3, 7 };
  std::vector<int> raw(216, 0);
  Clustering c;
  c.ClusterId.assign(216, -1);
  for (int k = 1; k <= 4; ++k)
    for (int j = 1; j <= 4; ++j)
      for (int i = 1; i <= 4; ++i)
      {
        const std::size_t p = grid.Geometry.Index(i, j, k);
        raw[p] = 1;
        c.ClusterId[p] = (i > 2) + 2 * (j > 2) + 4 * (k > 2);
      }
  grid.SetFromLabels(raw.data(), 0);
  c.Sites.resize(8);
  for (int s = 0; s < 8; ++s)
  {
    const Vec3 corner{
      (s & 1 ? 4.5 : 0.5) * 1.0, (s & 2 ? 4.5 : 0.5) * 2.0, (s & 4 ? 4.5 : 0.5) * 0.5
    };
    c.Sites[s].Position = grid.Geometry.ToWorld(corner);
    c.Sites[s].Class = VertexClass::Point;
  }
  const DualResult r = Mesh(grid, c);
  ExpectValid(r, 8);
  EXPECT_NEAR(r.Statistics.MaterialVolume[0], 64.0, 1e-9);
  EXPECT_EQ(r.Statistics.MisplacedVoxels, 0u);
  EXPECT_EQ(r.Statistics.DomainVoxels, 64u);
}

TEST(DualTetrahedralizer, DiscreteDualFindsQuadruplesAndAmbiguousVertices)
{
  GridGeometry g;
  g.Dims = { 2, 2, 2 };
  // 8 clusters, one per voxel: the centre vertex is ambiguous (8 meet), each face centre is
  // the quadruple of its 4 voxels.
  std::vector<std::int32_t> ids{ 0, 1, 2, 3, 4, 5, 6, 7 };
  const dual::DiscreteDual d = dual::FindDiscreteDual(g, ids, 1);
  EXPECT_EQ(d.AmbiguousGridVertices, 1u);
  ASSERT_EQ(d.Quadruples.size(), 6u);
  EXPECT_EQ(d.Quadruples[0], (std::array<int, 4>{ 0, 1, 2, 3 }));
  // Two layers of the same 4 clusters: one quadruple, seen at 3 grid vertices.
  std::vector<std::int32_t> column{ 0, 1, 2, 3, 0, 1, 2, 3 };
  const dual::DiscreteDual e = dual::FindDiscreteDual(g, column, 1);
  EXPECT_EQ(e.AmbiguousGridVertices, 0u);
  ASSERT_EQ(e.Quadruples.size(), 1u);
  TetMesh mesh;
  mesh.Tets = { { 3, 1, 2, 0 }, { 0, 1, 2, 4 } };
  EXPECT_EQ(dual::CountTetsInDual(mesh, e), 1u);
}

TEST(DualTetrahedralizer, IsDeterministicAndIndependentOfTheThreadCount)
{
  const LabelGrid grid = MakeRandomBlobs(28, 3, 5);
  const Clustering c = VoronoiClustering(grid, 300, 5);
  const DualResult a = Mesh(grid, c, 1);
  const DualResult b = Mesh(grid, c, 2);
  const DualResult again = Mesh(grid, c, 2);
  ExpectValid(a, c.Sites.size());
  EXPECT_EQ(a.Mesh.Tets, b.Mesh.Tets);
  EXPECT_EQ(a.Mesh.Material, b.Mesh.Material);
  EXPECT_EQ(a.Mesh.Points, b.Mesh.Points);
  EXPECT_EQ(b.Mesh.Tets, again.Mesh.Tets);
  EXPECT_EQ(a.Statistics.MisplacedVoxels, b.Statistics.MisplacedVoxels);
  EXPECT_EQ(a.Statistics.TetsInDual, b.Statistics.TetsInDual);
}

TEST(DualTetrahedralizer, BadInputIsAnErrorWithAnEmptyMesh)
{
  const LabelGrid grid = MakeVolume("sphere", 16);
  const Clustering good = BlockClustering(grid, 4);
  auto expectError = [&grid](const Clustering& c, const LabelGrid& g)
  {
    const DualResult r = Mesh(g, c);
    EXPECT_EQ(r.Reason, StopReason::Error);
    EXPECT_FALSE(r.Message.empty());
    EXPECT_TRUE(r.Mesh.Tets.empty());
    EXPECT_TRUE(r.Mesh.Points.empty());
  };
  Clustering few = good;
  few.Sites.resize(3);
  for (auto& id : few.ClusterId)
  {
    id = id >= 3 ? 0 : id;
  }
  {
    SCOPED_TRACE("few");
    expectError(few, grid);
  }
  Clustering shortIds = good;
  shortIds.ClusterId.pop_back();
  {
    SCOPED_TRACE("shortIds");
    expectError(shortIds, grid);
  }
  Clustering nan = good;
  nan.Sites[2].Position[1] = std::nan("");
  {
    SCOPED_TRACE("nan");
    expectError(nan, grid);
  }
  Clustering outOfRange = good;
  outOfRange.ClusterId[grid.Geometry.Index(8, 8, 8)] = static_cast<int>(good.Sites.size());
  {
    SCOPED_TRACE("outOfRange");
    expectError(outOfRange, grid);
  }
  {
    // Coplanar sites: no tetrahedron. (Through Run a clustering's sites are pushed to their
    // background faces first, which takes them off any plane of a domain that has volume.)
    SCOPED_TRACE("flat");
    std::vector<Vec3> flat;
    for (const ClusterSite& site : good.Sites)
    {
      flat.push_back({ site.Position[0], site.Position[1] + 1e-3 * flat.size(), 1.0 });
    }
    dual::CellComplex complex;
    std::string error;
    EXPECT_FALSE(dual::TriangulateSites(flat, complex, error));
    EXPECT_NE(error.find("coplanar"), std::string::npos) << error;
  }
  LabelGrid badSpacing = grid;
  badSpacing.Geometry.Spacing[1] = 0;
  SCOPED_TRACE("spacing");
  expectError(good, badSpacing);
}

TEST(DualTetrahedralizer, CoincidentSitesStayDistinctVertices)
{
  const LabelGrid grid = MakeVolume("sphere", 24);
  Clustering c = BlockClustering(grid, 4);
  // Clusters with no voxel face on the background: their sites are not pushed (PushBoundarySites)
  // and stay where they are put.
  std::vector<char> boundary(c.Sites.size(), 0);
  const auto& d = grid.Geometry.Dims;
  for (int k = 0; k < d[2]; ++k)
    for (int j = 0; j < d[1]; ++j)
      for (int i = 0; i < d[0]; ++i)
      {
        const int id = c.ClusterId[grid.Geometry.Index(i, j, k)];
        const int n[6][3] = { { i - 1, j, k },
          { i + 1, j, k },
          { i, j - 1, k },
          { i, j + 1, k },
          { i, j, k - 1 },
          { i, j, k + 1 } };
        for (const auto& q : n)
        {
          if (id >= 0 && LabelAt(grid, q[0], q[1], q[2]) == Outside)
          {
            boundary[id] = 1;
          }
        }
      }
  std::vector<int> interior;
  for (std::size_t s = 0; s < boundary.size(); ++s)
  {
    if (!boundary[s])
    {
      interior.push_back(static_cast<int>(s));
    }
  }
  ASSERT_GE(interior.size(), 3u);
  c.Sites[interior[1]].Position = c.Sites[interior[0]].Position;
  c.Sites[interior[2]].Position = c.Sites[interior[0]].Position;
  const DualResult r = Mesh(grid, c);
  ExpectValid(r, c.Sites.size());
  EXPECT_EQ(r.Statistics.MovedDuplicateSites, 2u);
  EXPECT_FALSE(r.Message.empty());
  // Moved a quarter of the way to their centroids (here a block's width away): a tiny step
  // left tets with a near-zero edge, which the optimizer cannot raise where it keeps the
  // voxel faces (JHU 2 mm N 20000 with the fit off: 0.002 deg).
  std::vector<Vec3> moved;
  for (std::size_t v = 0; v < r.SiteOfVertex.size(); ++v)
    for (int s = 0; s < 3; ++s)
      if (r.SiteOfVertex[v] == interior[s])
        moved.push_back(r.Mesh.Points[v]);
  ASSERT_EQ(moved.size(), 3u);
  for (int a = 0; a < 3; ++a)
    for (int b = a + 1; b < 3; ++b)
      EXPECT_GT(Distance(moved[a], moved[b]), 0.5) << a << " " << b;
}

TEST(DualTetrahedralizer, AnIsolatedSiteIsRescuedIntoTheMesh)
{
  // A 6^3 block of voxels and a lone voxel 5 voxels away: the lone cluster's Delaunay tets
  // cover background only, yet its site must be a vertex.
  LabelGrid grid;
  grid.Geometry.Dims = { 16, 8, 8 };
  std::vector<int> raw(grid.Geometry.NumberOfVoxels(), 0);
  for (int k = 1; k <= 6; ++k)
    for (int j = 1; j <= 6; ++j)
      for (int i = 1; i <= 6; ++i)
        raw[grid.Geometry.Index(i, j, k)] = 1;
  raw[grid.Geometry.Index(12, 4, 4)] = 1;
  grid.SetFromLabels(raw.data(), 0);
  const Clustering c = BlockClustering(grid, 2);
  const DualResult r = Mesh(grid, c);
  ExpectValid(r, c.Sites.size());
  EXPECT_GE(r.Statistics.RescuedSites, 1u);
}

TEST(DualTetrahedralizer, ReflectedAnisotropicGridGivesTheSameVolumes)
{
  LabelGrid grid = MakeVolume("torus", 32);
  const Clustering plain = BlockClustering(grid, 3);
  const DualResult a = Mesh(grid, plain);
  // A rotation about z by 90 degrees composed with a mirror (det -1): world lengths unchanged.
  grid.Geometry.Direction = { 0, 1, 0, 1, 0, 0, 0, 0, -1 };
  grid.Geometry.Origin = { 5, -7, 11 };
  const Clustering mirrored = BlockClustering(grid, 3);
  const DualResult b = Mesh(grid, mirrored);
  ExpectValid(b, mirrored.Sites.size());
  ASSERT_EQ(b.Statistics.MaterialVolume.size(), 1u);
  EXPECT_NEAR(b.Statistics.VoxelVolume[0], a.Statistics.VoxelVolume[0], 1e-6);
  EXPECT_NEAR(b.Statistics.MaterialVolume[0] / a.Statistics.MaterialVolume[0], 1.0, 0.01);
  EXPECT_NEAR(b.Statistics.MisplacedVoxelFraction, a.Statistics.MisplacedVoxelFraction, 0.01);
}

TEST(DualTetrahedralizer, RealClusteringOfTheSphereAgreesWithItsDual)
{
  // The clustering core on the paper's first case (500 vertices on 50^3).
  const LabelGrid grid = MakeVolume("sphere", 50);
  ClusteringParameters cp;
  cp.NumberOfClusters = 500;
  Progress progress;
  const ClusteringResult cr = DiscreteCVD(cp).Run(grid, {}, progress);
  ASSERT_NE(cr.Reason, StopReason::Error) << cr.Message;
  const DualResult r = Mesh(grid, { cr.ClusterId, cr.Sites });
  ExpectValid(r, 500u);
  // Measured (2026-12-14, this test): agreement 0.83, volume -4.3 %, misplaced 4.2 %.
  EXPECT_GT(r.Statistics.DualAgreement, 0.7);
  EXPECT_LT(MaxRelativeVolumeError(r), 0.06);
  EXPECT_LT(r.Statistics.MisplacedVoxelFraction, 0.06);
  EXPECT_LT(
    HausdorffToSphere(r.Mesh, { 0, 0, 0 }, 100.0, 1.0).Hausdorff, 0.01 * 200.0 * std::sqrt(3.0));
}

TEST(DualTetrahedralizer, RandomBlobVolumesClusteredByTheCoreGiveValidMeshes)
{
  // The clustering core on every tenth of the 200 random volumes above (all 200 take ~7 s of
  // CPU, too long for the suite; they passed on 2026-12-14 with no fallback repair).
  for (std::uint32_t seed = 1; seed <= 200; seed += 10)
  {
    const int n = 16 + static_cast<int>(seed % 3) * 4;
    const LabelGrid grid = MakeRandomBlobs(n, 1 + static_cast<int>(seed % 4), seed);
    if (grid.NumberOfDomainVoxels() < 64)
    {
      continue;
    }
    ClusteringParameters cp;
    cp.NumberOfClusters = 40 + static_cast<int>(seed % 5) * 30;
    cp.Seed = seed;
    Progress progress;
    const ClusteringResult cr = DiscreteCVD(cp).Run(grid, {}, progress);
    SCOPED_TRACE(seed);
    ASSERT_NE(cr.Reason, StopReason::Error) << cr.Message;
    ExpectValid(Mesh(grid, { cr.ClusterId, cr.Sites }), cr.Sites.size());
    if (HasFailure())
    {
      break;
    }
  }
}

namespace
{
// A spherical shell of label 1, radii [inner, outer) in voxels, centred in an n^3 grid.
LabelGrid SphereShell(int n, double inner, double outer)
{
  LabelGrid grid;
  grid.Geometry.Dims = { n, n, n };
  std::vector<int> raw(grid.Geometry.NumberOfVoxels(), 0);
  const double c = 0.5 * (n - 1);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
      {
        const double r = std::sqrt((i - c) * (i - c) + (j - c) * (j - c) + (k - c) * (k - c));
        raw[grid.Geometry.Index(i, j, k)] = r >= inner && r < outer ? 1 : 0;
      }
  grid.SetFromLabels(raw.data(), 0);
  return grid;
}

DualResult ClusterAndMesh(const LabelGrid& grid, int clusters, std::uint32_t seed, int threads = 0)
{
  ClusteringParameters cp;
  cp.NumberOfClusters = clusters;
  cp.Seed = seed;
  Progress progress;
  const ClusteringResult cr = DiscreteCVD(cp).Run(grid, {}, progress);
  EXPECT_NE(cr.Reason, StopReason::Error) << cr.Message;
  return Mesh(grid, { cr.ClusterId, cr.Sites }, threads);
}

// Valid (CheckTetMesh), and every label's mesh volume at most 1.5 times its voxel volume; a
// label far off its voxels (either way) is named in the warnings.
void ExpectNoOvergrowth(const DualResult& r)
{
  ASSERT_EQ(r.Reason, StopReason::Converged) << r.Message;
  const ValidityReport report = CheckTetMesh(r.Mesh);
  EXPECT_TRUE(report.Valid()) << report.Summary();
  const MeshLabelAgreement& a = r.Statistics.Agreement;
  for (std::size_t m = 0; m < a.Labels.size(); ++m)
  {
    SCOPED_TRACE(m);
    const LabelAgreement& l = a.Labels[m];
    EXPECT_LE(l.MeshVolume, VolumeWarningFactor * l.VoxelVolume) << r.Message;
    if (l.MeshVolume * VolumeWarningFactor < l.VoxelVolume)
    {
      EXPECT_NE(r.Message.find("voxel volume"), std::string::npos) << r.Message;
    }
  }
  EXPECT_EQ(a.MultiplyCoveredVoxels, 0u);
  EXPECT_EQ(r.Mesh.Points.size(), r.SiteOfVertex.size());
}

// The dual's agreement figures come from its label vote's cell coverage (MeasureVoxels): the
// same counts as rasterising the mesh again (MeasureLabelAgreement), volumes to rounding.
void ExpectAgreementAsMeasured(const LabelGrid& grid, const DualResult& r)
{
  const MeshLabelAgreement& a = r.Statistics.Agreement;
  const MeshLabelAgreement b = MeasureLabelAgreement(grid, r.Mesh, 1);
  EXPECT_EQ(a.ForegroundVoxels, b.ForegroundVoxels);
  EXPECT_EQ(a.MisclassifiedVoxels, b.MisclassifiedVoxels);
  EXPECT_EQ(a.UncoveredVoxels, b.UncoveredVoxels);
  EXPECT_EQ(a.BackgroundVoxelsInTets, b.BackgroundVoxelsInTets);
  EXPECT_EQ(b.MultiplyCoveredVoxels, 0u);
  EXPECT_EQ(a.MedianVolumeError, b.MedianVolumeError);
  ASSERT_EQ(a.Labels.size(), b.Labels.size());
  for (std::size_t m = 0; m < a.Labels.size(); ++m)
  {
    SCOPED_TRACE(m);
    EXPECT_EQ(a.Labels[m].Voxels, b.Labels[m].Voxels);
    EXPECT_EQ(a.Labels[m].VoxelsRight, b.Labels[m].VoxelsRight);
    EXPECT_EQ(a.Labels[m].CoveredVoxels, b.Labels[m].CoveredVoxels);
    EXPECT_EQ(a.Labels[m].MeshVolume, b.Labels[m].MeshVolume);
  }
}
} // namespace

TEST(DualTetrahedralizer, AOneVoxelShellDoesNotGrowIntoItsHollow)
{
  // Issue 11: a sphere shell with a 1-voxel wall at N = 343 gave a mesh 3.5 times its voxels
  // (here 8.3 times: the fallback filled the hollow ball), with no warning. The wall's sites all
  // lie on its mid-surface (beta_p of a voxel with faces on both sides is its centre), so no
  // Delaunay tet lies in the wall; the dual pushes them out to the outer faces (the net normal
  // of a wall's cluster points outwards), so the wall gets tets between the two. Measured
  // (2026-12-23, this test): mesh 0.31x the voxels before the push (with the warning), 0.70x
  // after, background voxels in tets 9 % and 24 % of the foreground.
  const LabelGrid grid = SphereShell(64, 25, 26);
  const DualResult r = ClusterAndMesh(grid, 343, 0);
  ExpectNoOvergrowth(r);
  ExpectAgreementAsMeasured(grid, r);
  EXPECT_LT(
    r.Statistics.Agreement.BackgroundVoxelsInTets, r.Statistics.Agreement.ForegroundVoxels / 2);
  // The same mesh whatever the thread count, sites left out included.
  const DualResult one = ClusterAndMesh(grid, 343, 0, 1);
  EXPECT_EQ(one.Mesh.Tets, r.Mesh.Tets);
  EXPECT_EQ(one.Mesh.Material, r.Mesh.Material);
  EXPECT_EQ(one.SiteOfVertex, r.SiteOfVertex);
  // Sites left out are counted, named in the warning and the rest stay consistent.
  if (r.Statistics.DroppedSites > 0)
  {
    EXPECT_NE(r.Message.find("left out"), std::string::npos) << r.Message;
    EXPECT_EQ(r.Mesh.Points.size() + r.Statistics.DroppedSites, 343u);
  }
}

TEST(DualTetrahedralizer, AThickShellAndRandomLabelVolumesKeepTheirVolumes)
{
  // A 3-voxel wall is resolved at N = 1000: volume and labels right.
  {
    SCOPED_TRACE("shell");
    const LabelGrid grid = SphereShell(48, 17, 20);
    const DualResult r = ClusterAndMesh(grid, 1000, 0);
    ExpectNoOvergrowth(r);
    // Measured (2026-12-23, this test) with the boundary sites at their voxel faces' means:
    // misclassified 0.180, median volume error 0.171, background 0.018 (the coarse mesh inside
    // the wall); with the sites pushed out towards their outermost faces (PushBoundarySites):
    // 0.085, 0.070, 0.021.
    EXPECT_LT(r.Statistics.Agreement.Misclassification, 0.12);
    EXPECT_LT(r.Statistics.Agreement.MedianVolumeError, 0.12);
    EXPECT_LT(r.Statistics.Agreement.BackgroundFraction, 0.05);
  }
  // Random balls of 1-4 labels (touching each other and the border) at about 30 voxels per
  // cluster: valid, no overgrown label, misclassification bounded.
  for (std::uint32_t seed = 11; seed <= 16; ++seed)
  {
    SCOPED_TRACE(seed);
    const LabelGrid grid = MakeRandomBlobs(40, 1 + static_cast<int>(seed % 4), seed);
    const int clusters = std::max(20, static_cast<int>(grid.NumberOfDomainVoxels() / 30));
    const DualResult r = ClusterAndMesh(grid, clusters, seed);
    ExpectNoOvergrowth(r);
    ExpectAgreementAsMeasured(grid, r);
    // Measured 0.10 .. 0.35 over these seeds (2026-12-17, this test), almost all of it voxels
    // in no tet (the coarse mesh inside the labels), background in tets at most 0.9 %; with the
    // boundary sites pushed out (2026-12-23): 0.051 .. 0.252, background at most 0.8 %.
    EXPECT_LT(r.Statistics.Agreement.Misclassification, 0.3);
    EXPECT_LT(r.Statistics.Agreement.BackgroundFraction, 0.05);
  }
}

TEST(DualTetrahedralizer, AOneVoxelSheetBesideABallIsMeshedRatherThanGrown)
{
  // Issue 11, fuzz seed 1 volume 1827 in small: a sheet one voxel thick (label 2, i = 6, spacing
  // 1 x 0.5 x 0.5, 1012 voxels) 2 units from a ball (label 1, 455 voxels). The sheet's sites all
  // lie on its mid-plane, so its Delaunay tets reach from the plane to the ball across the
  // background. The repair used to keep every rescued sheet site at any cost and filled the
  // background around them: measured before the change (2026-12-23, this test) at N 200 / 250 /
  // 300, background voxels in tets 63 / 79 / 84 % of the foreground, the sheet at 1.23 / 1.27 /
  // 1.62x its voxels, the whole mesh 1.07 / 1.25 / 1.33x, no site left out. With a site worth
  // what its rescue may cost: 8-10 % background, the ball at 0.77-0.84 of its volume, the sheet
  // at 0.21-0.28 with 30-64 sites left out, 59-61 % misclassified. With the boundary sites pushed
  // out (PushBoundarySites), a sheet's cluster to one of its two faces (alternately): 2.9-3.5 %
  // background, the ball at 0.87-0.91, the sheet at 0.75-0.83, 5-12 % misclassified, no site
  // left out.
  LabelGrid grid;
  grid.Geometry.Dims = { 24, 48, 24 };
  grid.Geometry.Spacing = { 1.0, 0.5, 0.5 };
  std::vector<int> raw(grid.Geometry.NumberOfVoxels(), 0);
  for (int k = 0; k < 24; ++k)
    for (int j = 0; j < 48; ++j)
      for (int i = 0; i < 24; ++i)
      {
        const Vec3 p = grid.Geometry.Centre(i, j, k);
        const double d2 =
          (p[0] - 11) * (p[0] - 11) + (p[1] - 12) * (p[1] - 12) + (p[2] - 6) * (p[2] - 6);
        if (d2 <= 9)
        {
          raw[grid.Geometry.Index(i, j, k)] = 1;
        }
        else if (i == 6 && j >= 1 && j <= 46 && k >= 1 && k <= 22)
        {
          raw[grid.Geometry.Index(i, j, k)] = 2;
        }
      }
  grid.SetFromLabels(raw.data(), 0);
  ASSERT_EQ(grid.LabelValues, (std::vector<long long>{ 1, 2 }));
  for (int clusters : { 200, 250, 300 })
  {
    SCOPED_TRACE(clusters);
    const DualResult r = ClusterAndMesh(grid, clusters, 0);
    ExpectNoOvergrowth(r);
    const MeshLabelAgreement& a = r.Statistics.Agreement;
    double mesh = 0, voxels = 0;
    for (const LabelAgreement& l : a.Labels)
    {
      mesh += l.MeshVolume;
      voxels += l.VoxelVolume;
    }
    EXPECT_LE(mesh, 1.3 * voxels); // the fuzz harness's bound for the whole mesh
    EXPECT_LT(a.BackgroundFraction, 0.1);
    // The ball (resolvable: 455 voxels, 3 units thick) and the sheet with most of their volume.
    EXPECT_GT(a.Labels[0].MeshVolume, 0.8 * a.Labels[0].VoxelVolume);
    EXPECT_GT(a.Labels[1].MeshVolume, 0.6 * a.Labels[1].VoxelVolume);
    EXPECT_LT(a.Misclassification, 0.2);
    EXPECT_EQ(r.Mesh.Points.size() + r.Statistics.DroppedSites, static_cast<std::size_t>(clusters));
  }
}

TEST(DualTetrahedralizer, ARepairAtAJunctionOfPinchedMaterialsDoesNotFillTheStar)
{
  // Issue 11, JHU 2 mm at N 5000: a site where two materials were pinched took the 62 cells of
  // its star, 3346 background voxels, and its label grew to 32x its voxels. Every option that
  // fixed the first material left the second pinched and was priced out (a flat 1e9); filling
  // the whole finite star (a uniform star is never pinched) won at any cost. Here the star of
  // the centre: 8 octant cells, material 0 in two opposite octants of the upper half, material
  // 1 in two of the lower half (each pinched at the centre), the other four cells background
  // holding 100 background voxels each. Measured before the change (2026-12-23, this test):
  // all 8 cells given material 0, 400 background voxels in tets.
  std::vector<Vec3> points{ { 0, 0, 0 } };
  for (int a = 0; a < 3; ++a)
  {
    for (double s : { -4.0, 4.0 })
    {
      Vec3 p{ 0, 0, 0 };
      p[a] = s;
      points.push_back(p);
    }
  }
  dual::CellComplex complex;
  std::string error;
  ASSERT_TRUE(dual::TriangulateSites(points, complex, error)) << error;
  dual::CellCoverage coverage;
  coverage.Histograms.resize(complex.NumberOfCells());
  coverage.CentroidLabel.assign(complex.NumberOfCells(), Outside);
  std::vector<std::int32_t> labels(complex.NumberOfCells(), Outside);
  std::vector<int> background;
  for (int c = 0; c < complex.NumberOfCells(); ++c)
  {
    if (complex.IsInfinite(c))
    {
      continue;
    }
    Vec3 centroid{ 0, 0, 0 };
    for (int v : complex.Cells[c])
    {
      for (int a = 0; a < 3; ++a)
      {
        centroid[a] += points[v][a];
      }
    }
    const bool x = centroid[0] > 0, y = centroid[1] > 0, z = centroid[2] > 0;
    std::int32_t m = Outside;
    if (z && x == y)
    {
      m = 0; // (+,+,+) and (-,-,+): not face neighbours
    }
    else if (!z && x != y)
    {
      m = 1; // (+,-,-) and (-,+,-)
    }
    labels[c] = m;
    coverage.CentroidLabel[c] = m;
    coverage.Histograms[c].push_back({ m, m == Outside ? 100 : 1 });
    if (m == Outside)
    {
      background.push_back(c);
    }
  }
  ASSERT_EQ(background.size(), 4u);
  const std::vector<std::int32_t> siteMaterial(points.size(), 0);
  const std::vector<double> siteVoxels(points.size(), 2.0);
  dual::ManifoldRepair repair(complex, coverage, siteMaterial, siteVoxels, 16, labels);
  dual::RepairCounts counts;
  Progress progress;
  ASSERT_EQ(repair.Run(ProgressRange(&progress), counts), dual::RepairOutcome::Done);
  EXPECT_EQ(counts.FallbackRepairs, 0u);
  for (int c : background)
  {
    EXPECT_EQ(labels[c], Outside) << "cell " << c << " of 100 background voxels was filled";
  }
  // The repaired labels: every material a 2-manifold (CheckTetMesh on the labelled cells).
  TetMesh mesh;
  mesh.Points = points;
  for (int c = 0; c < complex.NumberOfCells(); ++c)
  {
    if (labels[c] >= 0)
    {
      mesh.Tets.push_back(complex.Cells[c]);
      mesh.Material.push_back(labels[c]);
    }
  }
  ASSERT_FALSE(mesh.Tets.empty());
  std::vector<char> used(points.size(), 0);
  for (const auto& t : mesh.Tets)
  {
    for (int v : t)
    {
      used[v] = 1;
    }
  }
  // Vertices left without a cell are left out of the mesh (as ExtractMesh does).
  std::vector<int> index(points.size(), -1);
  TetMesh compact;
  for (std::size_t v = 0; v < points.size(); ++v)
  {
    if (used[v])
    {
      index[v] = static_cast<int>(compact.Points.size());
      compact.Points.push_back(points[v]);
    }
  }
  for (std::size_t t = 0; t < mesh.Tets.size(); ++t)
  {
    const auto& v = mesh.Tets[t];
    compact.Tets.push_back({ index[v[0]], index[v[1]], index[v[2]], index[v[3]] });
    compact.Material.push_back(mesh.Material[t]);
  }
  const ValidityReport report = CheckTetMesh(compact);
  EXPECT_TRUE(report.Valid()) << report.Summary();
}

TEST(DualTetrahedralizer, AThinSlabAtASmallVertexCountStillGivesAMesh)
{
  // Fuzz seed 3 volume 309 in small: a box 10 x 3 x 10 voxels, spacing 4.83 x 1 x 2.74, at
  // N 39. Every cluster spans the 3 voxels of the thin axis, every site (the mean of its beta_p)
  // lay on the mid-plane: "the sites do not span 3D" and no mesh (measured before the change,
  // 2026-12-23). A thin part's cluster now has its site on one of the two faces.
  LabelGrid grid;
  grid.Geometry.Dims = { 14, 7, 14 };
  grid.Geometry.Spacing = { 4.8339738596437805, 1.0, 2.742824965983851 };
  std::vector<int> raw(grid.Geometry.NumberOfVoxels(), 0);
  for (int k = 2; k < 12; ++k)
    for (int j = 2; j < 5; ++j)
      for (int i = 2; i < 12; ++i)
      {
        raw[grid.Geometry.Index(i, j, k)] = 3;
      }
  grid.SetFromLabels(raw.data(), 0);
  const DualResult r = ClusterAndMesh(grid, 39, 0);
  ASSERT_EQ(r.Reason, StopReason::Converged) << r.Message;
  ExpectNoOvergrowth(r);
  EXPECT_GT(r.Statistics.Agreement.Labels[0].MeshVolume,
    0.2 * r.Statistics.Agreement.Labels[0].VoxelVolume);
}

TEST(DualTetrahedralizer, NoSiteDeepInsideIsLeftOnTheBoundary)
{
  // The torus of TestSurfaceFitting through the default chain (MakeDualMesh). A Delaunay cell
  // between three boundary sites and a site 2.7-3 voxels deep lost its label (torus 100^3: a
  // vote of 5 voxel centres, 3 on the background; torus 80^3 without the push of step 1: the
  // sliver peel of a flat cell covering none), and the deep site was a boundary vertex beyond
  // the surface fit's reach: measured 2.98 and 2.69 voxels before the pit fill, 0.47 and 0.39
  // after (2026-12-23). Algorithm.md section 4, step 4.
  for (const auto& [n, vertices] : { std::pair<int, int>{ 80, 2000 }, { 100, 3000 } })
  {
    SCOPED_TRACE(n);
    const LabelGrid grid = MakeVolume("torus", n);
    const DualResult r = MakeDualMesh(grid, vertices);
    ASSERT_EQ(r.Reason, StopReason::Converged) << r.Message;
    EXPECT_TRUE(CheckTetMesh(r.Mesh).Valid()) << CheckTetMesh(r.Mesh).Summary();
    std::map<std::array<int, 3>, int> faces; // boundary faces: those of one tet
    for (const auto& t : r.Mesh.Tets)
    {
      for (const auto& f : TetFaces)
      {
        std::array<int, 3> key{ t[f[0]], t[f[1]], t[f[2]] };
        std::sort(key.begin(), key.end());
        ++faces[key];
      }
    }
    double far = 0;
    for (const auto& [key, count] : faces)
    {
      for (int v : key)
      {
        const Vec3& p = r.Mesh.Points[v];
        const double torus = std::hypot(60.0 - std::hypot(p[0], p[1]), p[2]) - 28.0;
        far = count == 1 ? std::max(far, std::abs(torus) / grid.Geometry.Spacing[0]) : far;
      }
    }
    EXPECT_LT(far, 1.0);
  }
}
