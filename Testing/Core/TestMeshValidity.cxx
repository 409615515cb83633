#include "Common/MeshValidity.h"
#include "Common/TetQuality.h"

#include <gtest/gtest.h>

using namespace voxeltet;

namespace
{
// A cube split into 6 positive tets around the diagonal 0-6 (Kuhn triangulation).
TetMesh KuhnCube()
{
  TetMesh m;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i)
        m.Points.push_back({ double(i), double(j), double(k) });
  // vertex id = i + 2j + 4k; the 6 paths from 0 to 7 along the axes
  const int axes[6][3] = {
    { 1, 2, 4 }, { 1, 4, 2 }, { 2, 1, 4 }, { 2, 4, 1 }, { 4, 1, 2 }, { 4, 2, 1 }
  };
  for (const auto& a : axes)
  {
    std::array<int, 4> t{ 0, a[0], a[0] + a[1], 7 };
    if (SignedVolume(m.Points[t[0]], m.Points[t[1]], m.Points[t[2]], m.Points[t[3]]) < 0)
    {
      std::swap(t[1], t[2]);
    }
    m.Tets.push_back(t);
  }
  m.Material.assign(6, 0);
  return m;
}
} // namespace

TEST(MeshValidity, KuhnCubeIsValid)
{
  const ValidityReport r = CheckTetMesh(KuhnCube());
  EXPECT_TRUE(r.Valid()) << r.Summary();
  EXPECT_EQ(r.BoundaryFaces, 12u);
}

TEST(MeshValidity, InvertedTetIsReported)
{
  TetMesh m = KuhnCube();
  std::swap(m.Tets[0][0], m.Tets[0][1]);
  const ValidityReport r = CheckTetMesh(m);
  EXPECT_FALSE(r.Valid());
  EXPECT_EQ(r.NonPositiveTets, 1u);
}

TEST(MeshValidity, DuplicatedTetIsOverlapAndOverShared)
{
  TetMesh m = KuhnCube();
  m.Tets.push_back(m.Tets[2]);
  m.Material.push_back(0);
  const ValidityReport r = CheckTetMesh(m);
  EXPECT_FALSE(r.Valid());
  EXPECT_GT(r.OverSharedFaces + r.MisorientedFaces, 0u);
  EXPECT_GT(r.OverlappingTets, 0u);
}

TEST(MeshValidity, MissingTetOpensTheBoundaryNowhere)
{
  // Removing a tet leaves a closed boundary (a cube with a notch) : still a valid mesh.
  TetMesh m = KuhnCube();
  m.Tets.erase(m.Tets.begin());
  m.Material.erase(m.Material.begin());
  const ValidityReport r = CheckTetMesh(m);
  EXPECT_TRUE(r.Valid()) << r.Summary();
}

TEST(MeshValidity, TwoMaterialsShareTheirInterface)
{
  TetMesh m = KuhnCube();
  m.Material = { 0, 0, 0, 1, 1, 1 };
  const ValidityReport r = CheckTetMesh(m);
  EXPECT_GT(r.InterfaceFaces, 0u);
  // Three tets of a Kuhn cube around the diagonal form a closed region: both are manifold.
  EXPECT_EQ(r.NonManifoldEdges, 0u) << r.Summary();
}

TEST(MeshValidity, PinchedMaterialIsNonManifold)
{
  // Two tets touching at a single vertex form a pinched (non-manifold) region.
  TetMesh m;
  m.Points = {
    { 0, 0, 0 }, { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 }, { -1, 0, 0 }, { 0, -1, 0 }, { 0, 0, -1 }
  };
  m.Tets = { { 0, 1, 2, 3 }, { 0, 4, 5, 6 } };
  if (SignedVolume(m.Points[0], m.Points[4], m.Points[5], m.Points[6]) < 0)
  {
    std::swap(m.Tets[1][1], m.Tets[1][2]);
  }
  m.Material = { 0, 0 };
  const ValidityReport r = CheckTetMesh(m);
  EXPECT_EQ(r.NonManifoldVertices, 1u) << r.Summary();
  EXPECT_FALSE(r.Valid());
}

TEST(MeshValidity, UnusedVertexIsReported)
{
  TetMesh m = KuhnCube();
  m.Points.push_back({ 5, 5, 5 });
  EXPECT_EQ(CheckTetMesh(m).UnusedVertices, 1u);
}

TEST(MeshValidity, ExactOrientationOfTheUnitTetIsPositive)
{
  EXPECT_EQ(ExactOrientation({ 0, 0, 0 }, { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 }), 1);
  EXPECT_EQ(ExactOrientation({ 0, 0, 0 }, { 1, 0, 0 }, { 0, 1, 0 }, { 1, 1, 0 }), 0);
}
