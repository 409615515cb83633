// The shared image-to-mesh agreement (Common/Misclassification) on meshes whose answer is known
// exactly: boxes of Kuhn-subdivided cubes against voxel grids.
#include "Common/MeshValidity.h"
#include "Common/Misclassification.h"
#include "Common/TetQuality.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

using namespace voxeltet;

namespace
{
// A box [lo, hi] (grid coordinates) of nx x ny x nz cubes, each cut into the 6 Kuhn tets along
// its main diagonal (a conforming mesh), positively oriented, in world coordinates of geo.
// Cube (a, b, c) gets material material(a, b, c).
template<typename F>
TetMesh KuhnBox(const GridGeometry& geo,
  const Vec3& lo,
  const Vec3& hi,
  const std::array<int, 3>& n,
  F material)
{
  TetMesh mesh;
  auto id = [&n](int a, int b, int c) { return (c * (n[1] + 1) + b) * (n[0] + 1) + a; };
  for (int c = 0; c <= n[2]; ++c)
    for (int b = 0; b <= n[1]; ++b)
      for (int a = 0; a <= n[0]; ++a)
      {
        const Vec3 g{ lo[0] + (hi[0] - lo[0]) * a / n[0],
          lo[1] + (hi[1] - lo[1]) * b / n[1],
          lo[2] + (hi[2] - lo[2]) * c / n[2] };
        mesh.Points.push_back(geo.ToWorld(g));
      }
  const int perms[6][3] = {
    { 0, 1, 2 }, { 0, 2, 1 }, { 1, 0, 2 }, { 1, 2, 0 }, { 2, 0, 1 }, { 2, 1, 0 }
  };
  for (int c = 0; c < n[2]; ++c)
    for (int b = 0; b < n[1]; ++b)
      for (int a = 0; a < n[0]; ++a)
        for (const auto& p : perms)
        {
          int x[3] = { a, b, c };
          std::array<int, 4> t;
          t[0] = id(x[0], x[1], x[2]);
          for (int s = 0; s < 3; ++s)
          {
            ++x[p[s]];
            t[s + 1] = id(x[0], x[1], x[2]);
          }
          const auto& q = mesh.Points;
          if (SignedVolume(q[t[0]], q[t[1]], q[t[2]], q[t[3]]) < 0)
          {
            std::swap(t[2], t[3]);
          }
          mesh.Tets.push_back(t);
          mesh.Material.push_back(material(a, b, c));
        }
  return mesh;
}

// A grid of dims voxels, label 1 in the box [i0, i1) x [j0, j1) x [k0, k1) of voxel indices,
// background elsewhere.
LabelGrid BoxGrid(const std::array<int, 3>& dims,
  const Vec3& spacing,
  const std::array<int, 6>& box)
{
  LabelGrid grid;
  grid.Geometry.Dims = dims;
  grid.Geometry.Spacing = spacing;
  std::vector<int> raw(grid.Geometry.NumberOfVoxels(), 0);
  for (int k = box[4]; k < box[5]; ++k)
    for (int j = box[2]; j < box[3]; ++j)
      for (int i = box[0]; i < box[1]; ++i)
        raw[grid.Geometry.Index(i, j, k)] = 1;
  grid.SetFromLabels(raw.data(), 0);
  return grid;
}

} // namespace

TEST(Misclassification, ACubeOnTheVoxelFacesIsExact)
{
  // 4 x 3 x 5 voxels of label 1 in an 8^3 grid of spacing (1, 2, 0.5); the mesh is their union
  // of voxel boxes (faces half-way between centres), 2 x 3 x 2 cubes.
  const LabelGrid grid = BoxGrid({ 8, 8, 8 }, { 1, 2, 0.5 }, { 2, 6, 1, 4, 3, 8 });
  const TetMesh mesh = KuhnBox(grid.Geometry,
    { 1.5 * 1, 0.5 * 2, 2.5 * 0.5 },
    { 5.5 * 1, 3.5 * 2, 7.5 * 0.5 },
    { 2, 3, 2 },
    [](int, int, int) { return 0; });
  ASSERT_TRUE(CheckTetMesh(mesh).Valid());
  const MeshLabelAgreement a = MeasureLabelAgreement(grid, mesh, 1);
  ASSERT_EQ(a.Labels.size(), 1u);
  EXPECT_EQ(a.ForegroundVoxels, 60u);
  EXPECT_EQ(a.MisclassifiedVoxels, 0u);
  EXPECT_EQ(a.UncoveredVoxels, 0u);
  EXPECT_EQ(a.BackgroundVoxelsInTets, 0u);
  EXPECT_EQ(a.MultiplyCoveredVoxels, 0u);
  EXPECT_EQ(a.Labels[0].VoxelsRight, 60u);
  EXPECT_EQ(a.Labels[0].CoveredVoxels, 60u);
  EXPECT_NEAR(a.Labels[0].VoxelVolume, 60.0, 1e-12);
  EXPECT_NEAR(a.Labels[0].MeshVolume, 60.0, 1e-9);
  EXPECT_NEAR(a.Labels[0].VolumeError, 0.0, 1e-9);
  EXPECT_EQ(a.Misclassification, 0.0);
  EXPECT_NEAR(a.MedianVolumeError, 0.0, 1e-9);
}

TEST(Misclassification, CentresOnFacesEdgesAndCornersAreCountedOnceByTheHalfOpenRule)
{
  // The box [1, 4]^3 through voxel centres, cut into 3^3 cubes: its vertices, edges and faces
  // all go through centres. The symbolic perturbation p + (e, e^2, e^3) puts a centre inside iff
  // each coordinate is in [1, 4): 27 centres, none twice.
  const LabelGrid grid = BoxGrid({ 6, 6, 6 }, { 1, 1, 1 }, { 1, 5, 1, 5, 1, 5 });
  const TetMesh mesh =
    KuhnBox(grid.Geometry, { 1, 1, 1 }, { 4, 4, 4 }, { 3, 3, 3 }, [](int, int, int) { return 0; });
  const MeshLabelAgreement a = MeasureLabelAgreement(grid, mesh, 1);
  EXPECT_EQ(a.MultiplyCoveredVoxels, 0u);
  EXPECT_EQ(a.Labels[0].CoveredVoxels, 27u);
  EXPECT_EQ(a.Labels[0].VoxelsRight, 27u);
  EXPECT_EQ(a.ForegroundVoxels, 64u);
  EXPECT_EQ(a.UncoveredVoxels, 37u);
  EXPECT_EQ(a.MisclassifiedVoxels, 37u);
  EXPECT_NEAR(a.Misclassification, 37.0 / 64.0, 1e-15);
  EXPECT_NEAR(a.Labels[0].MeshVolume, 27.0, 1e-9);
  EXPECT_NEAR(a.Labels[0].VolumeError, 27.0 / 64.0 - 1.0, 1e-12);
}

TEST(Misclassification, WrongLabelsBackgroundAndOverlapsAreCounted)
{
  // Two labels: x < 4 is label 1, x >= 4 label 2, in an 8 x 4 x 4 grid filled completely.
  LabelGrid grid;
  grid.Geometry.Dims = { 8, 4, 4 };
  std::vector<int> raw(grid.Geometry.NumberOfVoxels());
  for (std::size_t p = 0; p < raw.size(); ++p)
  {
    raw[p] = p % 8 < 4 ? 1 : 2;
  }
  grid.SetFromLabels(raw.data(), 0);
  // The mesh covers the voxels of the box [-0.5, 7.5] x [-0.5, 3.5]^2 as 8 x 4 x 4 cubes, one per
  // voxel; cubes of the column a = 3 get material 1 (index 1, label 2) instead of 0.
  TetMesh mesh = KuhnBox(grid.Geometry,
    { -0.5, -0.5, -0.5 },
    { 7.5, 3.5, 3.5 },
    { 8, 4, 4 },
    [](int a, int, int) { return a < 3 ? 0 : 1; });
  MeshLabelAgreement a = MeasureLabelAgreement(grid, mesh, 1);
  EXPECT_EQ(a.ForegroundVoxels, 128u);
  EXPECT_EQ(a.MisclassifiedVoxels, 16u);
  EXPECT_EQ(a.Labels[0].VoxelsRight, 48u);
  EXPECT_EQ(a.Labels[1].VoxelsRight, 64u);
  EXPECT_EQ(a.Labels[1].CoveredVoxels, 80u);
  EXPECT_NEAR(a.Labels[0].VolumeError, -0.25, 1e-12);
  EXPECT_NEAR(a.Labels[1].VolumeError, 0.25, 1e-12);
  EXPECT_NEAR(a.MedianVolumeError, 0.25, 1e-12);
  EXPECT_EQ(a.MultiplyCoveredVoxels, 0u);

  // Background in tets: clear the voxels of x = 7; duplicate the first cube's 6 tets (overlap).
  for (int k = 0; k < 4; ++k)
    for (int j = 0; j < 4; ++j)
      raw[grid.Geometry.Index(7, j, k)] = 0;
  grid.SetFromLabels(raw.data(), 0);
  for (int t = 0; t < 6; ++t)
  {
    mesh.Tets.push_back(mesh.Tets[t]);
    mesh.Material.push_back(1);
  }
  a = MeasureLabelAgreement(grid, mesh, 2);
  EXPECT_EQ(a.ForegroundVoxels, 112u);
  EXPECT_EQ(a.BackgroundVoxelsInTets, 16u);
  EXPECT_EQ(a.MultiplyCoveredVoxels, 1u); // the centre of voxel (0, 0, 0)
  EXPECT_EQ(a.MisclassifiedVoxels, 16u);  // the first tet by index (material 0) counts
  EXPECT_NEAR(a.BackgroundFraction, 16.0 / 112.0, 1e-15);

  // A material index the grid does not have is another label; bad input throws.
  mesh.Material[0] = 7;
  EXPECT_NO_THROW(MeasureLabelAgreement(grid, mesh, 1));
  mesh.Material.pop_back();
  EXPECT_THROW(MeasureLabelAgreement(grid, mesh, 1), std::invalid_argument);
}

TEST(Misclassification, IsIndependentOfTheThreadCountAndOfAReflectingDirection)
{
  // Random labels on a 30 x 20 x 25 grid, anisotropic, and a mesh of 14 x 9 x 12 cubes that does
  // not line up with the voxels, with random materials; then the same in a mirrored frame.
  LabelGrid grid;
  grid.Geometry.Dims = { 30, 20, 25 };
  grid.Geometry.Spacing = { 0.7, 1.3, 2.1 };
  std::mt19937 rng(3);
  std::vector<int> raw(grid.Geometry.NumberOfVoxels());
  for (int& r : raw)
  {
    r = static_cast<int>(rng() % 4);
  }
  grid.SetFromLabels(raw.data(), 0);
  std::vector<int> cubeMaterial(14 * 9 * 12);
  for (int& m : cubeMaterial)
  {
    m = static_cast<int>(rng() % 3);
  }
  auto material = [&cubeMaterial](int a, int b, int c)
  { return cubeMaterial[(c * 9 + b) * 14 + a]; };
  const Vec3 lo{ 1.1, -0.3, 3.3 }, hi{ 18.3, 20.9, 49.0 };
  const TetMesh mesh = KuhnBox(grid.Geometry, lo, hi, { 14, 9, 12 }, material);
  const MeshLabelAgreement one = MeasureLabelAgreement(grid, mesh, 1);
  const MeshLabelAgreement two = MeasureLabelAgreement(grid, mesh, 2);
  EXPECT_EQ(one.MultiplyCoveredVoxels, 0u);
  EXPECT_GT(one.MisclassifiedVoxels, 0u);
  EXPECT_EQ(one.MisclassifiedVoxels, two.MisclassifiedVoxels);
  EXPECT_EQ(one.BackgroundVoxelsInTets, two.BackgroundVoxelsInTets);
  EXPECT_EQ(one.UncoveredVoxels, two.UncoveredVoxels);
  std::size_t covered = 0;
  for (int m = 0; m < 3; ++m)
  {
    EXPECT_EQ(one.Labels[m].VoxelsRight, two.Labels[m].VoxelsRight);
    EXPECT_EQ(one.Labels[m].CoveredVoxels, two.Labels[m].CoveredVoxels);
    covered += one.Labels[m].CoveredVoxels;
  }
  // Every centre in the box is in exactly one tet: count them directly.
  std::size_t inBox = 0, foreground = 0;
  for (int k = 0; k < 25; ++k)
    for (int j = 0; j < 20; ++j)
      for (int i = 0; i < 30; ++i)
      {
        const Vec3 c = grid.Geometry.Centre(i, j, k);
        const bool in = c[0] > lo[0] && c[0] < hi[0] && c[1] > lo[1] && c[1] < hi[1] &&
                        c[2] > lo[2] && c[2] < hi[2];
        inBox += in ? 1 : 0;
        foreground += grid.Material[grid.Geometry.Index(i, j, k)] >= 0 ? 1 : 0;
      }
  EXPECT_EQ(one.ForegroundVoxels, foreground);
  EXPECT_EQ(covered, inBox);

  LabelGrid mirrored = grid;
  mirrored.Geometry.Direction = { 0, 1, 0, 1, 0, 0, 0, 0, -1 };
  mirrored.Geometry.Origin = { 5, -7, 11 };
  const TetMesh mirroredMesh = KuhnBox(mirrored.Geometry, lo, hi, { 14, 9, 12 }, material);
  const MeshLabelAgreement m = MeasureLabelAgreement(mirrored, mirroredMesh, 2);
  EXPECT_EQ(m.MisclassifiedVoxels, one.MisclassifiedVoxels);
  EXPECT_EQ(m.BackgroundVoxelsInTets, one.BackgroundVoxelsInTets);
  EXPECT_NEAR(m.MedianVolumeError, one.MedianVolumeError, 1e-9);
}

TEST(Misclassification, CentresOnEdgesOfRoundedCoordinatesAreCountedExactlyOnce)
{
  // Spacing 0.1 and cube corners at 0.05 + 0.1 k: nothing is exact in binary, and every voxel
  // centre is the centre of a cube, on the main diagonal that its 6 Kuhn tets share (and on 3
  // of their faces). Floating-point planes alone order the faces' crossings inconsistently
  // there; the exact predicates put each centre in exactly one tet.
  LabelGrid grid;
  grid.Geometry.Dims = { 24, 20, 22 };
  grid.Geometry.Spacing = { 0.1, 0.1, 0.1 };
  grid.Geometry.Origin = { 0.3, -0.7, 0.1 };
  std::vector<int> raw(grid.Geometry.NumberOfVoxels(), 1);
  grid.SetFromLabels(raw.data(), 0);
  const std::array<int, 3> cubes{ 22, 18, 20 }; // centres 1..22, 1..18, 1..20 inside
  const Vec3 lo{ 0.05, 0.05, 0.05 };
  const Vec3 hi{ 0.05 + 0.1 * cubes[0], 0.05 + 0.1 * cubes[1], 0.05 + 0.1 * cubes[2] };
  const TetMesh mesh = KuhnBox(grid.Geometry, lo, hi, cubes, [](int, int, int) { return 0; });
  for (int threads : { 1, 2 })
  {
    const MeshLabelAgreement a = MeasureLabelAgreement(grid, mesh, threads);
    EXPECT_EQ(a.MultiplyCoveredVoxels, 0u);
    EXPECT_EQ(a.Labels[0].CoveredVoxels, static_cast<std::size_t>(cubes[0] * cubes[1] * cubes[2]));
  }
}
