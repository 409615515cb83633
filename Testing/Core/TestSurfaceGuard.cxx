// The optimizer's global validity guard (Flips/SurfaceGuard.h): exact triangle-pair tests with
// the shared-vertex cases, and the index of domain-boundary faces kept by TetTopology.
#include "Common/MeshValidity.h"
#include "Common/TetQuality.h"
#include "Flips/SurfaceGuard.h"
#include "Flips/TetTopology.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <vector>

using namespace voxeltet;

namespace
{
using Tri = std::array<Vec3, 3>;
using Ids = std::array<int, 3>;

bool Improper(const Ids& ia, const Tri& a, const Ids& ib, const Tri& b)
{
  // The test is symmetric: check both orders.
  const bool ab = TrianglesIntersectImproperly(ia, a, ib, b);
  const bool ba = TrianglesIntersectImproperly(ib, b, ia, a);
  EXPECT_EQ(ab, ba);
  return ab;
}

/// Appends the tet {a,b,c,d}, positively ordered.
void AddTet(TetMesh& mesh, std::array<int, 4> t)
{
  const auto& p = mesh.Points;
  if (SignedVolume(p[t[0]], p[t[1]], p[t[2]], p[t[3]]) < 0)
  {
    std::swap(t[2], t[3]);
  }
  mesh.Tets.push_back(t);
  mesh.Material.push_back(0);
}

/// Three separate tets: A = 0..3 near the origin, B = 4..7 above it (z in [2, 3]), and a
/// small C = 8..11 far to the side.
TetMesh ThreeTets()
{
  TetMesh mesh;
  mesh.Points = { { 0, 0, 0 },
    { 1, 0, 0 },
    { 0, 1, 0 },
    { 0.2, 0.2, 1 },
    { -1, -1, 2 },
    { 3, -1, 2 },
    { -1, 3, 2 },
    { 0.3, 0.3, 3 },
    { 9, 8, 2 },
    { 10, 8, 2 },
    { 9, 9, 2 },
    { 9.5, 8.5, 3 } };
  AddTet(mesh, { 0, 1, 2, 3 });
  AddTet(mesh, { 4, 5, 6, 7 });
  AddTet(mesh, { 8, 9, 10, 11 });
  return mesh;
}

/// Orientation of tet t with vertex v at p.
int OrientationWith(const TetTopology& topo, int t, int v, const Vec3& p)
{
  Vec3 q[4];
  for (int i = 0; i < 4; ++i)
  {
    q[i] = topo.Tet(t)[i] == v ? p : topo.Point(topo.Tet(t)[i]);
  }
  return ExactOrientation(q[0], q[1], q[2], q[3]);
}
} // namespace

TEST(SurfaceGuard, TrianglePairsWithoutSharedVertices)
{
  const Tri a{ Vec3{ 0, 0, 0 }, Vec3{ 1, 0, 0 }, Vec3{ 0, 1, 0 } };
  EXPECT_FALSE(
    Improper({ 0, 1, 2 }, a, { 3, 4, 5 }, { Vec3{ 0, 0, 1 }, { 1, 0, 1 }, { 0, 1, 1 } }));
  // Crossing, and touching at one point (a vertex on the other's face, not shared).
  EXPECT_TRUE(Improper(
    { 0, 1, 2 }, a, { 3, 4, 5 }, { Vec3{ 0.2, 0.2, -1 }, { 0.2, 0.2, 1 }, { 0.5, -1, 0 } }));
  EXPECT_TRUE(
    Improper({ 0, 1, 2 }, a, { 3, 4, 5 }, { Vec3{ 0.2, 0.2, 0 }, { 0.2, 0.2, 1 }, { 1, 1, 1 } }));
}

TEST(SurfaceGuard, TrianglePairsSharingOneVertex)
{
  const Tri a{ Vec3{ 0, 0, 0 }, Vec3{ 1, 0, 0 }, Vec3{ 0, 1, 0 } };
  // Another plane, meeting only at the shared vertex.
  EXPECT_FALSE(
    Improper({ 0, 1, 2 }, a, { 0, 4, 5 }, { Vec3{ 0, 0, 0 }, { -1, 0, 1 }, { 0, -1, 1 } }));
  // Another plane, the opposite edge piercing a.
  EXPECT_TRUE(
    Improper({ 0, 1, 2 }, a, { 0, 4, 5 }, { Vec3{ 0, 0, 0 }, { 0.3, 0.3, 1 }, { 0.3, 0.3, -1 } }));
  // Another plane through an edge direction of a, leaning over it: they share a segment.
  EXPECT_TRUE(Improper({ 0, 1, 2 }, a, { 0, 4, 5 }, { Vec3{ 0, 0, 0 }, { 2, 0, 0 }, { 0, 0, 1 } }));
  // Coplanar, disjoint sectors; sectors touching along a ray; one sector inside the other.
  EXPECT_FALSE(
    Improper({ 0, 1, 2 }, a, { 0, 4, 5 }, { Vec3{ 0, 0, 0 }, { -1, 0, 0 }, { 0, -1, 0 } }));
  EXPECT_TRUE(
    Improper({ 0, 1, 2 }, a, { 0, 4, 5 }, { Vec3{ 0, 0, 0 }, { 2, 0, 0 }, { 1, -1, 0 } }));
  EXPECT_TRUE(
    Improper({ 0, 1, 2 }, a, { 0, 4, 5 }, { Vec3{ 0, 0, 0 }, { 0.1, 0.05, 0 }, { 0.05, 0.1, 0 } }));
  // Coplanar, sectors adjacent at the apex only (a's edge and the other's are opposite rays).
  EXPECT_FALSE(
    Improper({ 0, 1, 2 }, a, { 0, 4, 5 }, { Vec3{ 0, 0, 0 }, { -1, 0, 0 }, { 1, -1, 0 } }));
}

TEST(SurfaceGuard, TrianglePairsSharingAnEdge)
{
  const Tri a{ Vec3{ 0, 0, 0 }, Vec3{ 1, 0, 0 }, Vec3{ 0, 1, 0 } };
  EXPECT_FALSE(
    Improper({ 0, 1, 2 }, a, { 0, 1, 5 }, { Vec3{ 0, 0, 0 }, { 1, 0, 0 }, { 0, 1, 1 } }));
  EXPECT_FALSE(
    Improper({ 0, 1, 2 }, a, { 0, 1, 5 }, { Vec3{ 0, 0, 0 }, { 1, 0, 0 }, { 0, -1, 0 } }));
  // Folded onto a (coplanar, the same side of the edge).
  EXPECT_TRUE(
    Improper({ 0, 1, 2 }, a, { 0, 1, 5 }, { Vec3{ 0, 0, 0 }, { 1, 0, 0 }, { 0.2, 0.3, 0 } }));
  // The same triangle twice.
  EXPECT_TRUE(Improper({ 0, 1, 2 }, a, { 2, 0, 1 }, { a[2], a[0], a[1] }));
}

TEST(SurfaceGuard, RefusesAMoveThatIsValidInItsStarButOverlapsElsewhere)
{
  TetTopology topo(ThreeTets());
  topo.EnableSurfaceGuard();
  ASSERT_NE(topo.Guard(), nullptr);
  EXPECT_EQ(topo.Guard()->NumberOfFaces(), 12u);
  EXPECT_EQ(topo.Guard()->CountImproperPairs(topo), 0u);
  // The apex of A pushed into B: A stays positive (a star check accepts it), the tets overlap.
  const Vec3 inside{ 0.2, 0.2, 2.5 };
  EXPECT_GT(OrientationWith(topo, 0, 3, inside), 0);
  EXPECT_FALSE(topo.SurfaceStaysEmbedded(3, inside));
  EXPECT_GT(topo.Guard()->Refusals(), 0u);
  // Just below B: fine.
  EXPECT_TRUE(topo.SurfaceStaysEmbedded(3, { 0.2, 0.2, 1.9 }));
  EXPECT_EQ(topo.Guard()->Refusals(), 1u);
}

TEST(SurfaceGuard, FollowsMovesAndReplacements)
{
  TetTopology topo(ThreeTets());
  topo.EnableSurfaceGuard();
  // A's apex moves far, under C: its faces are indexed at their new place, so C's vertex
  // pushed into the new A (far from A's old cells) is refused.
  topo.SetPoint(3, { 10, 10, 0.5 });
  const Vec3 insideA{ 1.0 / 30 + 9, 1.0 / 30 + 9, 0.45 }; // 0.9 of the way to A's apex
  EXPECT_GT(OrientationWith(topo, 2, 10, insideA), 0);
  EXPECT_FALSE(topo.SurfaceStaysEmbedded(10, insideA));
  EXPECT_TRUE(topo.SurfaceStaysEmbedded(10, { 9, 9, 1.5 }));
  // Remove B (a peel): its faces leave the index, and a move into its old place is fine.
  topo.Replace({ 1 }, {});
  EXPECT_EQ(topo.Guard()->NumberOfFaces(), 8u);
  topo.SetPoint(3, { 0.2, 0.2, 1 });
  EXPECT_TRUE(topo.SurfaceStaysEmbedded(3, { 0.2, 0.2, 2.5 }));
  EXPECT_EQ(topo.Guard()->CountImproperPairs(topo), 0u);
}

TEST(SurfaceGuard, PeelExposesFacesThatAreIndexed)
{
  // Two tets sharing the face (0,1,2) at z = 0, apexes 3 above and 4 below, and a small tet C
  // further below. Peeling the lower tet exposes (0,1,2): C's apex pushed up through it (into
  // the upper tet) is refused, into the emptied space it is fine.
  TetMesh mesh;
  mesh.Points = { { 0, 0, 0 },
    { 2, 0, 0 },
    { 0, 2, 0 },
    { 0.5, 0.5, 1 },
    { 0.5, 0.5, -1 },
    { 0.3, 0.3, -2 },
    { 0.6, 0.3, -2 },
    { 0.3, 0.6, -2 },
    { 0.4, 0.4, -1.5 } };
  AddTet(mesh, { 0, 1, 2, 3 });
  AddTet(mesh, { 0, 1, 2, 4 });
  AddTet(mesh, { 5, 6, 7, 8 });
  TetTopology topo(mesh);
  topo.EnableSurfaceGuard();
  EXPECT_EQ(topo.Guard()->NumberOfFaces(), 10u);
  EXPECT_FALSE(topo.SurfaceStaysEmbedded(8, { 0.4, 0.4, -0.2 })); // into the lower tet
  topo.Replace({ 1 }, {});
  EXPECT_EQ(topo.Guard()->NumberOfFaces(), 8u);
  EXPECT_GT(OrientationWith(topo, 2, 8, { 0.4, 0.4, 0.2 }), 0);
  EXPECT_FALSE(topo.SurfaceStaysEmbedded(8, { 0.4, 0.4, 0.2 }));
  EXPECT_TRUE(topo.SurfaceStaysEmbedded(8, { 0.4, 0.4, -0.2 }));
}

/// The shell between a tetrahedral void (0..3) and the same tet scaled 4x about its centroid
/// (4..7): per void face a prism of three tets, split by the lower vertex ids so that the
/// prisms agree on their shared quads.
TetMesh ShellAroundTetrahedralVoid()
{
  TetMesh mesh;
  mesh.Points = { { 0, 0, 0 }, { 1, 0, 0 }, { 0, 1, 0 }, { 0.25, 0.25, 0.6 } };
  const Vec3 c{ 0.3125, 0.3125, 0.15 };
  for (int i = 0; i < 4; ++i)
  {
    const Vec3& p = mesh.Points[i];
    mesh.Points.push_back(
      { c[0] + 4 * (p[0] - c[0]), c[1] + 4 * (p[1] - c[1]), c[2] + 4 * (p[2] - c[2]) });
  }
  for (const auto& f : TetFaces)
  {
    std::array<int, 3> v{ f[0], f[1], f[2] };
    std::sort(v.begin(), v.end());
    const int a = v[0], b = v[1], d = v[2];
    AddTet(mesh, { a, b, d, d + 4 });
    AddTet(mesh, { a, b, b + 4, d + 4 });
    AddTet(mesh, { a, a + 4, b + 4, d + 4 });
  }
  return mesh;
}

TEST(SurfaceGuard, RefusesAMoveThatTurnsAVoidInsideOut)
{
  // Fuzz volume 11/73 with the surface fit: a vertex of a tetrahedral void crossed the void's
  // opposite face. The four void faces still meet only in their edges at the end (a check of
  // the end positions accepted it), but the void turned inside out and the tets around it
  // overlapped. The path of the vertex crosses the face: refused.
  const TetMesh mesh = ShellAroundTetrahedralVoid();
  ASSERT_TRUE(CheckTetMesh(mesh).Valid()) << CheckTetMesh(mesh).Summary();
  TetTopology topo(mesh);
  topo.EnableSurfaceGuard();
  EXPECT_EQ(topo.Guard()->NumberOfFaces(), 8u);
  EXPECT_EQ(topo.Guard()->CountImproperPairs(topo), 0u);
  const Vec3 through{ 0.25, 0.25, -0.2 };
  EXPECT_FALSE(topo.SurfaceStaysEmbedded(3, through));
  // The end positions alone are embedded: the four faces of the inverted void meet properly.
  const Tri down{ Vec3{ 0, 0, 0 }, Vec3{ 1, 0, 0 }, through };
  EXPECT_FALSE(Improper(
    { 0, 1, 3 }, down, { 0, 1, 2 }, Tri{ mesh.Points[0], mesh.Points[1], mesh.Points[2] }));
  // Moves that keep the void a void are fine, also one that ends close to the face.
  EXPECT_TRUE(topo.SurfaceStaysEmbedded(3, { 0.3, 0.25, 0.7 }));
  EXPECT_TRUE(topo.SurfaceStaysEmbedded(3, { 0.25, 0.25, 0.05 }));
  EXPECT_EQ(topo.Guard()->Refusals(), 1u);
}

TEST(SurfaceGuard, FacesNearFindsWhatAScanFinds)
{
  // The grid query behind every check (FacesNear): on 300 small random tets (1200 boundary
  // faces), random boxes find exactly the boundary faces whose bounding boxes meet them, as a
  // scan of all faces does; also after moves (faces re-indexed) and after removing tets.
  std::uint64_t seed = 7;
  auto random = [&seed]()
  {
    seed = seed * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(seed >> 11) / 9007199254740992.0;
  };
  TetMesh mesh;
  for (int t = 0; t < 300; ++t)
  {
    const Vec3 c{ 20 * random(), 20 * random(), 20 * random() };
    const double size = 0.2 + 1.5 * random();
    const int base = static_cast<int>(mesh.Points.size());
    mesh.Points.push_back(c);
    mesh.Points.push_back({ c[0] + size, c[1], c[2] });
    mesh.Points.push_back({ c[0], c[1] + size, c[2] });
    mesh.Points.push_back({ c[0] + size * random(), c[1] + size * random(), c[2] + size });
    AddTet(mesh, { base, base + 1, base + 2, base + 3 });
  }
  TetTopology topo(mesh);
  topo.EnableSurfaceGuard();
  auto scan = [&topo](const SurfaceGuard::Box& box)
  {
    std::vector<int> found;
    for (int t = 0; t < topo.NumberOfSlots(); ++t)
      for (int f = 0; f < 4 && topo.Alive(t); ++f)
      {
        Vec3 lo = topo.Point(topo.Tet(t)[TetFaces[f][0]]), hi = lo;
        for (int k = 1; k < 3; ++k)
          for (int a = 0; a < 3; ++a)
          {
            lo[a] = std::min(lo[a], topo.Point(topo.Tet(t)[TetFaces[f][k]])[a]);
            hi[a] = std::max(hi[a], topo.Point(topo.Tet(t)[TetFaces[f][k]])[a]);
          }
        bool meet = true;
        for (int a = 0; a < 3; ++a)
          meet = meet && lo[a] <= box.Hi[a] && box.Lo[a] <= hi[a];
        if (meet)
          found.push_back(4 * t + f);
      }
    return found;
  };
  auto compare = [&](int queries)
  {
    std::size_t total = 0;
    for (int q = 0; q < queries; ++q)
    {
      SurfaceGuard::Box box;
      for (int a = 0; a < 3; ++a)
      {
        const double x = 24 * random() - 2, w = 4 * random() * random();
        box.Lo[a] = x;
        box.Hi[a] = x + w;
      }
      std::vector<int> found;
      topo.Guard()->FacesNear(box, found);
      std::sort(found.begin(), found.end());
      EXPECT_EQ(found, scan(box));
      total += found.size();
    }
    EXPECT_GT(total, 0u); // the boxes do find faces
  };
  compare(300);
  for (int m = 0; m < 200; ++m)
  {
    const int v = static_cast<int>(random() * mesh.Points.size());
    Vec3 p = topo.Point(v);
    p[static_cast<int>(random() * 3)] += 0.3 * (random() - 0.5);
    if (OrientationWith(topo, topo.VertexTets(v)[0], v, p) > 0)
      topo.SetPoint(v, p);
  }
  compare(300);
  topo.Replace({ 3, 50, 51, 299 }, {});
  EXPECT_EQ(topo.Guard()->NumberOfFaces(), 4u * 296);
  compare(300);
}
