// The interface relabel (Documentation/Algorithm.md section 5, "interface slivers") on a
// hand-built case with an exact answer: a flat tet (a sliver of an octahedron, its four
// vertices on junction curves or corners) between materials inside a cube. The cube around the
// octahedron is cut into face cones, edge wedges and vertex pyramids: the top half at y > 0 is
// A (the sliver's material), the top half at y < 0 B, the bottom half C, and each vertex
// pyramid a material of its own (D the +y one). No move or flip raises the sliver (every
// face of it is an interface, or in A's case its only link to A); relabelled to C (its two
// bottom faces, the larger share) it is inside C and a 3-2 flip removes it. With the relabel
// the min dihedral rises above a floor, every material keeps its volume within
// MaterialVolumeBudget::TotalFraction, no label vanishes, the mesh stays valid (materials
// manifold) and does not depend on the thread count; without it the sliver stays.
// The same sliver under the octahedron's top half alone (one tet of A, one of B) has two faces
// on the domain boundary and one on each of A and B: the relabel does not apply (it has a
// domain-boundary face), and the peel did not while an interface face would become domain
// boundary. The peel now removes it within A's volume budget; without it the sliver stays.
#include "Common/MeshValidity.h"
#include "FlipTestUtilities.h"
#include "Flips/FlipOptimizer.h"
#include "Flips/InterfaceRelabel.h"
#include "Flips/VertexConstraint.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

using namespace voxeltet;

namespace
{
constexpr double L = 4.0;    // half the cube's side
constexpr double H = 0.03;   // the sliver's vertices at z = +-H
constexpr double Floor = 15; // degrees: the min dihedral with the relabel (measured 16.05)
enum
{
  A = 1,
  B = 2,
  C = 3,
  D = 4
};

void AddTet(TetMesh& mesh, std::array<int, 4> t, int m)
{
  const auto& p = mesh.Points;
  if (SignedVolume(p[t[0]], p[t[1]], p[t[2]], p[t[3]]) < 0)
  {
    std::swap(t[2], t[3]);
  }
  mesh.Tets.push_back(t);
  mesh.Material.push_back(m);
}

/// Material of an outer tet from its centroid (top half split at y = 0, bottom half C).
int OuterMaterial(const TetMesh& mesh, const std::array<int, 4>& t)
{
  Vec3 c{ 0, 0, 0 };
  for (int v : t)
  {
    for (int a = 0; a < 3; ++a)
    {
      c[a] += 0.25 * mesh.Points[v][a];
    }
  }
  return c[2] > 1e-9 ? (c[1] > 0 ? A : B) : C;
}

TetMesh SliverInCube()
{
  TetMesh mesh;
  // The octahedron: 0 +x, 1 +y, 2 -x, 3 -y (the sliver 0123), 4 +z, 5 -z.
  mesh.Points = {
    { 1, 0, H }, { 0, 1, -H }, { -1, 0, H }, { 0, -1, -H }, { 0, 0, 1 }, { 0, 0, -1 }
  };
  auto corner = [&](int sx, int sy, int sz) { return 6 + (sx > 0) + 2 * (sy > 0) + 4 * (sz > 0); };
  for (int k = 0; k < 8; ++k)
  {
    mesh.Points.push_back({ k & 1 ? L : -L, k & 2 ? L : -L, k & 4 ? L : -L });
  }
  AddTet(mesh, { 0, 1, 2, 3 }, A);
  AddTet(mesh, { 4, 0, 2, 1 }, A);
  AddTet(mesh, { 4, 0, 2, 3 }, B);
  AddTet(mesh, { 5, 1, 3, 0 }, C);
  AddTet(mesh, { 5, 1, 3, 2 }, C);
  const int xs[2] = { 2, 0 }, ys[2] = { 3, 1 }, zs[2] = { 5, 4 }; // vertex of axis side -, +
  std::vector<std::array<int, 4>> outer;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
    {
      const int sx = 2 * i - 1, sy = 2 * j - 1;
      for (int k = 0; k < 2; ++k)
      {
        const int sz = 2 * k - 1;
        outer.push_back({ xs[i], ys[j], zs[k], corner(sx, sy, sz) });             // face cone
        outer.push_back({ xs[i], zs[k], corner(sx, -1, sz), corner(sx, 1, sz) }); // x-z wedge
        outer.push_back({ ys[j], zs[k], corner(-1, sy, sz), corner(1, sy, sz) }); // y-z wedge
      }
      outer.push_back({ xs[i], ys[j], corner(sx, sy, -1), corner(sx, sy, 1) }); // x-y wedge
    }
  // The x-z and y-z wedges were added twice (once per j, once per i): keep one of each.
  std::sort(outer.begin(), outer.end());
  outer.erase(std::unique(outer.begin(), outer.end()), outer.end());
  for (const auto& t : outer)
  {
    AddTet(mesh, t, OuterMaterial(mesh, t));
  }
  // Vertex pyramids: the axis vertex and its cube face, split along one diagonal.
  for (int axis = 0; axis < 3; ++axis)
    for (int s = -1; s <= 1; s += 2)
    {
      const int v = axis == 0 ? xs[s > 0] : axis == 1 ? ys[s > 0] : zs[s > 0];
      auto c = [&](int u, int w) {
        return axis == 0 ? corner(s, u, w) : axis == 1 ? corner(u, s, w) : corner(u, w, s);
      };
      const std::array<int, 4> p = { v, c(-1, -1), c(1, -1), c(1, 1) },
                               q = { v, c(-1, -1), c(1, 1), c(-1, 1) };
      const int m = axis == 1 && s > 0 ? D : D + 1 + 2 * axis + (s > 0);
      AddTet(mesh, p, m);
      AddTet(mesh, q, m);
    }
  return mesh;
}

/// The sliver (tet 0, A) under the top half of the octahedron: (4,0,2,1) of A, (4,0,2,3) of B;
/// far away, a tet of A and one of B on the two sides of an equilateral triangle of side 30 give
/// both materials the volume, and the pair A/B the interface area, whose budgets
/// (MaterialVolumeBudget::TotalFraction) the sliver fits.
TetMesh SliverUnderPyramid()
{
  TetMesh mesh;
  mesh.Points = { { 1, 0, H }, { 0, 1, -H }, { -1, 0, H }, { 0, -1, -H }, { 0, 0, 1 } };
  AddTet(mesh, { 0, 1, 2, 3 }, A);
  AddTet(mesh, { 4, 0, 2, 1 }, A);
  AddTet(mesh, { 4, 0, 2, 3 }, B);
  constexpr double S = 30, X = 20;
  const double h = S * std::sqrt(2.0 / 3.0);
  mesh.Points.push_back({ X, 0, 0 });
  mesh.Points.push_back({ X + S, 0, 0 });
  mesh.Points.push_back({ X + S / 2, S * std::sqrt(3.0) / 2, 0 });
  mesh.Points.push_back({ X + S / 2, S / (2 * std::sqrt(3.0)), h });
  mesh.Points.push_back({ X + S / 2, S / (2 * std::sqrt(3.0)), -h });
  AddTet(mesh, { 5, 6, 7, 8 }, A);
  AddTet(mesh, { 5, 6, 7, 9 }, B);
  return mesh;
}

FlipOptimizerResult Optimise(const TetMesh& mesh, bool relabel, int threads, bool peel = true)
{
  FlipOptimizerParameters p;
  p.NumberOfThreads = threads;
  p.RelabelInterfaceSlivers = relabel;
  p.RemoveBoundarySlivers = peel; // the boundary peels
  Progress progress;
  return FlipOptimizer(p).Run(mesh, nullptr, nullptr, progress);
}
} // namespace

TEST(InterfaceRelabel, AJunctionSliverGoesWithinTheBudgetAndTheMaterialsStay)
{
  const TetMesh mesh = SliverInCube();
  ASSERT_TRUE(CheckTetMesh(mesh).Valid()) << CheckTetMesh(mesh).Summary();
  const std::map<int, double> before = fliptest::Volumes(mesh);
  double total = 0;
  for (const auto& [m, v] : before)
  {
    total += v;
  }
  ASSERT_NEAR(total, 8 * L * L * L, 1e-9);
  const FlipOptimizerResult off = Optimise(mesh, false, 1);
  const FlipOptimizerResult on = Optimise(mesh, true, 1);
  ASSERT_NE(on.Reason, StopReason::Error) << on.Message;
  const int relabel = static_cast<int>(FlipKind::InterfaceRelabel);
  EXPECT_EQ(off.Flips[relabel], 0u);
  EXPECT_EQ(on.Flips[relabel], 1u);
  EXPECT_TRUE(CheckTetMesh(on.Mesh).Valid()) << CheckTetMesh(on.Mesh).Summary();
  EXPECT_TRUE(CheckTetMesh(off.Mesh).Valid()) << CheckTetMesh(off.Mesh).Summary();
  std::cout << "min dihedral: input " << on.Before.Q1.Min << ", off " << off.After.Q1.Min << ", on "
            << on.After.Q1.Min << " deg\n";
  EXPECT_LT(off.After.Q1.Min, 5.0); // the sliver (4.85 deg) stays
  EXPECT_GE(on.After.Q1.Min, Floor);
  const std::map<int, double> after = fliptest::Volumes(on.Mesh);
  ASSERT_EQ(before.size(), after.size()); // no label vanishes
  for (const auto& [m, v] : before)
  {
    EXPECT_LE(std::abs(after.at(m) - v), MaterialVolumeBudget::TotalFraction * v) << m;
  }
  const FlipOptimizerResult two = Optimise(mesh, true, 2);
  EXPECT_EQ(two.Mesh.Tets, on.Mesh.Tets);
  EXPECT_EQ(two.Mesh.Material, on.Mesh.Material);
}

TEST(InterfaceRelabel, TheOutputClassesAreTheLoweredOnes)
{
  // Given the mesher's classes (here: those of the input mesh), the relabel lowers the classes
  // of the sliver's vertices; the output shows the lowered classes, not the given ones.
  const TetMesh mesh = SliverInCube();
  const TetTopology input(mesh);
  const std::vector<std::uint8_t> given = DeriveVertexClasses(input, nullptr);
  FlipOptimizerParameters p;
  p.NumberOfThreads = 1;
  Progress progress;
  const FlipOptimizerResult on = FlipOptimizer(p).Run(mesh, &given, nullptr, progress);
  ASSERT_NE(on.Reason, StopReason::Error) << on.Message;
  EXPECT_EQ(on.Flips[static_cast<int>(FlipKind::InterfaceRelabel)], 1u);
  const TetTopology output(on.Mesh);
  EXPECT_EQ(on.VertexClasses, DeriveVertexClasses(output, nullptr));
  int lowered = 0;
  for (int v = 0; v < 4; ++v)
  {
    EXPECT_LE(on.VertexClasses[v], given[v]) << v;
    lowered += on.VertexClasses[v] < given[v];
  }
  EXPECT_GE(lowered, 1);
}

TEST(InterfaceRelabel, ABoundarySliverWithInterfaceFacesIsPeeledWithinTheBudget)
{
  const TetMesh mesh = SliverUnderPyramid();
  const std::map<int, double> before = fliptest::Volumes(mesh);
  const double sliver = SignedVolume(mesh.Points[mesh.Tets[0][0]],
    mesh.Points[mesh.Tets[0][1]],
    mesh.Points[mesh.Tets[0][2]],
    mesh.Points[mesh.Tets[0][3]]);
  ASSERT_GT(sliver, 0.0);
  ASSERT_TRUE(CheckTetMesh(mesh).Valid()) << CheckTetMesh(mesh).Summary();
  const FlipOptimizerResult off = Optimise(mesh, true, 1, false);
  const FlipOptimizerResult on = Optimise(mesh, true, 1);
  ASSERT_NE(on.Reason, StopReason::Error) << on.Message;
  EXPECT_TRUE(CheckTetMesh(on.Mesh).Valid()) << CheckTetMesh(on.Mesh).Summary();
  std::cout << "min dihedral: input " << on.Before.Q1.Min << ", off " << off.After.Q1.Min << ", on "
            << on.After.Q1.Min << " deg\n";
  EXPECT_LT(off.After.Q1.Min, 6.0); // the sliver stays (smoothing moves it 4.85 -> 5.04)
  EXPECT_EQ(off.Flips[static_cast<int>(FlipKind::InterfaceRelabel)], 0u);
  EXPECT_EQ(on.Flips[static_cast<int>(FlipKind::BoundaryPeel)], 1u);
  EXPECT_EQ(on.Mesh.Tets.size() + 1, mesh.Tets.size());
  EXPECT_GE(on.After.Q1.Min, Floor);
  // A loses the sliver, within its budget; no label vanishes. The surface vertices then slide
  // (chords of the same surface): every volume within the budget of the interface changes.
  const std::map<int, double> after = fliptest::Volumes(on.Mesh);
  ASSERT_EQ(before.size(), after.size());
  EXPECT_LE(sliver, MaterialVolumeBudget::TotalFraction * before.at(A));
  EXPECT_LE(after.at(A), before.at(A) - sliver + 1e-9);
  for (const auto& [m, v] : before)
  {
    EXPECT_LE(std::abs(after.at(m) - v), MaterialVolumeBudget::TotalFraction * v) << m;
  }
  const FlipOptimizerResult two = Optimise(mesh, true, 2);
  EXPECT_EQ(two.Mesh.Tets, on.Mesh.Tets);
}

// Section 5, the rescue: a rescued tet that covers no voxel of its material goes, whatever the
// volume budget, to the neighbouring material whose voxel centres it covers; the sliver covers
// the one voxel centre of the image, at the origin.
TEST(InterfaceRelabel, WithTheImageAnUnsupportedTetGoesToTheMaterialOfItsVoxels)
{
  const TetMesh mesh = SliverInCube();
  const TetTopology topo(mesh);
  ASSERT_EQ(topo.Material(0), A); // the sliver
  MaterialVolumeBudget budget(topo);
  ASSERT_TRUE(FindInterfaceRelabel(topo, budget, 0, 20.0).has_value());
  budget.Charge(A, budget.Volume(A)); // A's budget spent: the plain relabel is refused
  EXPECT_FALSE(FindInterfaceRelabel(topo, budget, 0, 20.0).has_value());
  LabelGrid grid;
  grid.Geometry.Dims = { 1, 1, 1 };
  grid.LabelValues = { 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10 };
  for (const std::int32_t m : { B, C })
  {
    grid.Material = { m };
    const auto b = FindInterfaceRelabel(topo, budget, 0, 20.0, &grid);
    ASSERT_TRUE(b.has_value()) << m;
    EXPECT_EQ(*b, m); // B shares less face area with the sliver than C: the voxels decide
  }
  grid.Material = { D }; // a material the sliver has no face on
  EXPECT_FALSE(FindInterfaceRelabel(topo, budget, 0, 20.0, &grid).has_value());
}
