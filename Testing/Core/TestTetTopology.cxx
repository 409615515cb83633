#include "Common/MeshValidity.h"
#include "Common/TetQuality.h"
#include "Flips/Flips.h"
#include "Flips/TetTopology.h"
#include "SampleMeshes.h" // Testing/Common

#include "FlipTestUtilities.h"

#include <gtest/gtest.h>

using namespace voxeltet;

namespace
{
TetMesh Bipyramid(const Vec3& d, const Vec3& e)
{
  TetMesh mesh;
  mesh.Points = { { 0, 0, 0 }, { 1, 0, 0 }, { 0, 1, 0 }, d, e };
  for (int apex : { 3, 4 })
  {
    std::array<int, 4> t{ 0, 1, 2, apex };
    const auto& p = mesh.Points;
    if (SignedVolume(p[t[0]], p[t[1]], p[t[2]], p[t[3]]) < 0)
    {
      std::swap(t[2], t[3]);
    }
    mesh.Tets.push_back(t);
    mesh.Material.push_back(0);
  }
  return mesh;
}
} // namespace

TEST(TetTopology, KuhnGridHasBoundaryAndInterfaceFacesAsExpected)
{
  const TetMesh mesh = MakeKuhnGrid(2, 0.0, 1);
  ASSERT_EQ(mesh.Tets.size(), 48u);
  ASSERT_TRUE(CheckTetMesh(mesh).Valid());
  TetTopology topo(mesh);
  int boundary = 0, interface = 0;
  for (int t = 0; t < topo.NumberOfSlots(); ++t)
  {
    for (int f = 0; f < 4; ++f)
    {
      const int n = topo.Neighbor(t, f);
      boundary += n < 0;
      interface += n >= 0 && topo.Material(n) != topo.Material(t);
      if (n >= 0)
      {
        EXPECT_TRUE(std::find(&topo.Tet(n)[0], &topo.Tet(n)[0] + 4, topo.Tet(t)[f]) ==
                    &topo.Tet(n)[0] + 4); // the apex across a face is not in the neighbour
      }
    }
  }
  EXPECT_EQ(boundary, 6 * 4 * 2);  // 6 cube faces, 4 squares each, 2 triangles a square
  EXPECT_EQ(interface, 2 * 4 * 2); // x = 0: 4 squares, 2 triangles, seen from both sides
}

TEST(TetTopology, EdgeRingsArePositivelyOrientedCycles)
{
  const TetMesh mesh = MakeKuhnGrid(2, 0.2, 5);
  TetTopology topo(mesh);
  std::vector<int> tets, ring;
  int closedRings = 0, openRings = 0;
  for (int t = 0; t < topo.NumberOfSlots(); ++t)
  {
    for (const auto& e : TetEdges)
    {
      const int a = topo.Tet(t)[e[0]], b = topo.Tet(t)[e[1]];
      const bool closed = topo.EdgeRing(a, b, tets, ring);
      ASSERT_FALSE(tets.empty());
      ASSERT_EQ(ring.size(), tets.size() + (closed ? 0 : 1));
      closedRings += closed;
      openRings += !closed;
      for (std::size_t i = 0; i < tets.size(); ++i)
      {
        const int c = ring[i], d = ring[(i + 1) % ring.size()];
        EXPECT_GT(ExactOrientation(topo.Point(a), topo.Point(b), topo.Point(c), topo.Point(d)), 0);
        EXPECT_GE(topo.IndexOf(tets[i], c), 0);
        EXPECT_GE(topo.IndexOf(tets[i], d), 0);
      }
    }
  }
  EXPECT_GT(closedRings, 0);
  EXPECT_GT(openRings, 0);
}

TEST(TetTopology, TwoThreeThenThreeTwoRestoresTheMesh)
{
  const TetMesh mesh = Bipyramid({ 0.3, 0.3, 1 }, { 0.3, 0.3, -1 });
  TetTopology topo(mesh);
  const FlipContext context{ topo };
  std::vector<FlipCandidate> candidates;
  FaceFlip23::Propose(context, 0, candidates);
  ASSERT_EQ(candidates.size(), 1u);
  ASSERT_TRUE(topo.IsValidReplacement(candidates[0].Old, candidates[0].New, SurfaceChange::None));
  topo.Replace(candidates[0].Old, candidates[0].New);
  const TetMesh three = topo.ToMesh();
  ASSERT_EQ(three.Tets.size(), 3u);
  EXPECT_TRUE(CheckTetMesh(three).Valid()) << CheckTetMesh(three).Summary();
  EXPECT_EQ(fliptest::ExactVolumes(three), fliptest::ExactVolumes(mesh));
  EXPECT_EQ(fliptest::SurfaceFaces(three), fliptest::SurfaceFaces(mesh));

  TetTopology back(three);
  const FlipContext backContext{ back };
  candidates.clear();
  EdgeRemovalFlip::Propose(backContext, 0, candidates);
  ASSERT_FALSE(candidates.empty());
  EXPECT_EQ(candidates[0].Kind, FlipKind::Flip32);
  ASSERT_TRUE(back.IsValidReplacement(candidates[0].Old, candidates[0].New, SurfaceChange::None));
  back.Replace(candidates[0].Old, candidates[0].New);
  const TetMesh two = back.ToMesh();
  EXPECT_EQ(two.Tets.size(), 2u);
  EXPECT_EQ(fliptest::SurfaceFaces(two), fliptest::SurfaceFaces(mesh));
}

TEST(TetTopology, RejectsAReplacementThatWouldInvertATet)
{
  // The segment joining the apexes misses the shared triangle: a 2-3 flip is impossible.
  const TetMesh mesh = Bipyramid({ 2, 2, 1 }, { 2, 2, -1 });
  ASSERT_TRUE(CheckTetMesh(mesh).Valid());
  TetTopology topo(mesh);
  const FlipContext context{ topo };
  std::vector<FlipCandidate> candidates;
  FaceFlip23::Propose(context, 0, candidates);
  for (const auto& c : candidates)
  {
    EXPECT_FALSE(topo.IsValidReplacement(c.Old, c.New, SurfaceChange::None));
  }
}

TEST(TetTopology, RejectsAReplacementThatChangesTheCavitySurface)
{
  const TetMesh mesh = Bipyramid({ 0.3, 0.3, 1 }, { 0.3, 0.3, -1 });
  TetTopology topo(mesh);
  // One of the two tets alone does not fill the cavity of both.
  std::vector<NewTet> one{ { mesh.Tets[0], 0 } };
  EXPECT_FALSE(topo.IsValidReplacement({ 0, 1 }, one, SurfaceChange::None));
  EXPECT_FALSE(topo.IsValidReplacement({ 0, 1 }, one, SurfaceChange::DomainBoundary));
  std::vector<NewTet> same{ { mesh.Tets[0], 0 }, { mesh.Tets[1], 0 } };
  EXPECT_TRUE(topo.IsValidReplacement({ 0, 1 }, same, SurfaceChange::None));
}

TEST(TetTopology, ReplaceKeepsNeighboursConsistent)
{
  TetMesh mesh = MakeDelaunayBall(200, 11);
  TetTopology topo(mesh);
  const FlipContext context{ topo };
  int applied = 0;
  std::vector<FlipCandidate> candidates;
  for (int t = 0; t < topo.NumberOfSlots() && applied < 40; ++t)
  {
    if (!topo.Alive(t))
    {
      continue;
    }
    candidates.clear();
    FaceFlip23::Propose(context, t, candidates);
    EdgeRemovalFlip::Propose(context, t, candidates);
    for (const auto& c : candidates)
    {
      if (topo.IsValidReplacement(c.Old, c.New, c.Change))
      {
        topo.Replace(c.Old, c.New);
        ++applied;
        break;
      }
    }
  }
  ASSERT_GT(applied, 10);
  const TetMesh after = topo.ToMesh();
  EXPECT_TRUE(CheckTetMesh(after).Valid()) << CheckTetMesh(after).Summary();
  // The incremental adjacency equals the one rebuilt from scratch.
  TetTopology rebuilt(after);
  std::vector<int> slotOf(topo.NumberOfSlots(), -1);
  for (int t = 0, k = 0; t < topo.NumberOfSlots(); ++t)
  {
    slotOf[t] = topo.Alive(t) ? k++ : -1;
  }
  for (int t = 0; t < topo.NumberOfSlots(); ++t)
  {
    for (int f = 0; f < 4 && topo.Alive(t); ++f)
    {
      const int n = topo.Neighbor(t, f);
      ASSERT_TRUE(n < 0 || topo.Alive(n));
      EXPECT_EQ(n < 0 ? -1 : slotOf[n], rebuilt.Neighbor(slotOf[t], f));
    }
  }
}

TEST(TetTopology, AdjacencyIsMutualSharesTheFaceAndIsTheSameForAnyThreadCount)
{
  const TetMesh mesh = MakeDelaunayBall(1500, 5);
  const TetTopology one(mesh, 1), two(mesh, 2);
  int boundary = 0;
  for (int t = 0; t < one.NumberOfSlots(); ++t)
  {
    for (int f = 0; f < 4; ++f)
    {
      const int n = one.Neighbor(t, f);
      ASSERT_EQ(n, two.Neighbor(t, f));
      boundary += n < 0;
      if (n < 0)
      {
        continue;
      }
      // n holds the three vertices of face f, and sees t across the face opposite its apex.
      int shared = 0, apex = -1;
      for (int i = 0; i < 4; ++i)
      {
        const bool in = one.IndexOf(t, one.Tet(n)[i]) >= 0;
        shared += in;
        apex = in ? apex : i;
      }
      EXPECT_EQ(shared, 3);
      ASSERT_GE(apex, 0);
      EXPECT_EQ(one.Neighbor(n, apex), t);
    }
  }
  // The hull of a Delaunay ball: a closed triangulated sphere, F = 2V - 4 over its vertices.
  std::vector<char> onHull(mesh.Points.size(), 0);
  for (int t = 0; t < one.NumberOfSlots(); ++t)
  {
    for (int f = 0; f < 4; ++f)
    {
      for (int k = 0; k < 3 && one.Neighbor(t, f) < 0; ++k)
      {
        onHull[one.Tet(t)[TetFaces[f][k]]] = 1;
      }
    }
  }
  const int hullVertices = static_cast<int>(std::count(onHull.begin(), onHull.end(), 1));
  EXPECT_EQ(boundary, 2 * hullVertices - 4);
}

TEST(TetTopology, ManifoldTestWithASetOfRemovedTets)
{
  // Two tets on each side of the triangle (0,1,2): removing either keeps the other a closed
  // ball at every vertex; removing both leaves vertices 3 and 4 unused.
  const TetMesh mesh = Bipyramid({ 0.2, 0.2, 1 }, { 0.2, 0.2, -1 });
  const TetTopology topo(mesh);
  for (int v = 0; v < 3; ++v)
  {
    EXPECT_EQ(topo.MaterialsManifoldAt(v, 0), topo.MaterialsManifoldAt(v, std::vector<int>{ 0 }));
    EXPECT_TRUE(topo.MaterialsManifoldAt(v, std::vector<int>{ 1 }));
    EXPECT_FALSE(topo.MaterialsManifoldAt(v, std::vector<int>{ 0, 1 }));
  }
  EXPECT_FALSE(topo.MaterialsManifoldAt(3, std::vector<int>{ 0 })); // its only tet
  EXPECT_FALSE(topo.MaterialsManifoldAt(4, std::vector<int>{ 1 }));
  EXPECT_TRUE(topo.MaterialsManifoldAt(3, std::vector<int>{ 1 }));
}
