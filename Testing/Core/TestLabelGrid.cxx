#include "Common/LabelGrid.h"
#include "Common/SyntheticVolumes.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

using namespace voxeltet;

TEST(LabelGrid, LabelsAreCompactedInAscendingOrder)
{
  LabelGrid g;
  g.Geometry.Dims = { 5, 1, 1 };
  const long long raw[5] = { 0, 1000000000000LL, 7, 0, 7 };
  g.SetFromLabels(raw, 0);
  ASSERT_EQ(g.NumberOfMaterials(), 2);
  EXPECT_EQ(g.LabelValues[0], 7);
  EXPECT_EQ(g.LabelValues[1], 1000000000000LL);
  EXPECT_EQ(g.Material[0], Outside);
  EXPECT_EQ(g.Material[1], 1);
  EXPECT_EQ(g.Material[2], 0);
  EXPECT_EQ(g.NumberOfDomainVoxels(), 3u);
}

TEST(LabelGrid, NonZeroBackgroundLabel)
{
  LabelGrid g;
  g.Geometry.Dims = { 3, 1, 1 };
  const int raw[3] = { 0, 5, 5 };
  g.SetFromLabels(raw, 5);
  ASSERT_EQ(g.NumberOfMaterials(), 1);
  EXPECT_EQ(g.LabelValues[0], 0);
  EXPECT_EQ(g.Material[1], Outside);
}

TEST(LabelGrid, WorldAndGridCoordinatesRoundTrip)
{
  GridGeometry g;
  g.Origin = { 1, 2, 3 };
  g.Direction = { 0, -1, 0, 1, 0, 0, 0, 0, 1 }; // 90 degrees about z
  const Vec3 p{ 4, 5, 6 };
  const Vec3 w = g.ToWorld(p);
  EXPECT_DOUBLE_EQ(w[0], 1 - 5);
  EXPECT_DOUBLE_EQ(w[1], 2 + 4);
  const Vec3 back = g.ToGrid(w);
  for (int a = 0; a < 3; ++a)
  {
    EXPECT_NEAR(back[a], p[a], 1e-12);
  }
}

TEST(SyntheticVolumes, SphereVolumeMatchesItsDiameter)
{
  const LabelGrid g = MakeVolume("sphere", 60);
  const double volume = g.NumberOfDomainVoxels() * g.Geometry.VoxelVolume();
  const double exact = 4.0 / 3.0 * M_PI * 100.0 * 100.0 * 100.0;
  EXPECT_NEAR(volume / exact, 1.0, 0.02);
}

TEST(SyntheticVolumes, EveryNamedVolumeHasADomain)
{
  for (const auto& name : SyntheticVolumeNames())
  {
    const LabelGrid g = MakeVolume(name, 24);
    EXPECT_GT(g.NumberOfDomainVoxels(), 0u) << name;
    EXPECT_GE(g.NumberOfMaterials(), 1) << name;
  }
  EXPECT_EQ(MakeVolume("two-materials", 24).NumberOfMaterials(), 2);
  EXPECT_THROW(MakeVolume("nothing", 24), std::invalid_argument);
}

TEST(SyntheticVolumes, ThinPlatesHaveTheirThickness)
{
  for (const auto& [name, layers] :
    { std::pair<std::string, int>{ "thin-plate", 2 }, { "thin-plate-1", 1 } })
  {
    const LabelGrid g = MakeVolume(name, 40);
    const auto& d = g.Geometry.Dims;
    int count = 0;
    for (int k = 0; k < d[2]; ++k)
    {
      count += g.Material[g.Geometry.Index(d[0] / 2, d[1] / 2, k)] != Outside;
    }
    EXPECT_EQ(count, layers) << name;
  }
}

TEST(SyntheticVolumes, RandomBlobsAreDeterministic)
{
  EXPECT_EQ(MakeRandomBlobs(20, 3, 7).Material, MakeRandomBlobs(20, 3, 7).Material);
  EXPECT_NE(MakeRandomBlobs(20, 3, 7).Material, MakeRandomBlobs(20, 3, 8).Material);
}

TEST(LabelGrid, DomainBoxHasItsMarginAndAlignment)
{
  const std::array<int, 3> dims{ 100, 40, 30 };
  std::vector<unsigned char> inside(static_cast<std::size_t>(dims[0]) * dims[1] * dims[2], 0);
  const auto at = [&dims](int i, int j, int k)
  { return (static_cast<std::size_t>(k) * dims[1] + j) * dims[0] + i; };
  inside[at(50, 20, 3)] = 1;
  inside[at(60, 22, 5)] = 1;
  const VoxelBox box = DomainBox(
    dims, [&inside](std::size_t p) { return inside[p] != 0; }, 4, 16);
  // x: [50 - 4 = 46 -> 32, 61 + 4 = 65); y: [16 -> 16, 27); z: [0 (clamped), 10).
  EXPECT_EQ(box.Lower, (std::array<int, 3>{ 32, 16, 0 }));
  EXPECT_EQ(box.Upper, (std::array<int, 3>{ 65, 27, 10 }));
  EXPECT_EQ(box.NumberOfVoxels(), 33u * 11u * 10u);
  const VoxelBox none = DomainBox(
    dims, [](std::size_t) { return false; }, 4, 16);
  EXPECT_TRUE(none.Empty());
  EXPECT_EQ(none.NumberOfVoxels(), 0u);
  // The upper side is clamped to the image.
  inside[at(99, 39, 29)] = 1;
  const VoxelBox full = DomainBox(
    dims, [&inside](std::size_t p) { return inside[p] != 0; }, 4, 1);
  EXPECT_EQ(full.Upper, dims);
  EXPECT_EQ(full.Lower, (std::array<int, 3>{ 46, 16, 0 }));
}

TEST(LabelGrid, CropAndUncropRoundTrip)
{
  GridCrop crop;
  crop.FullDims = { 7, 5, 4 };
  crop.Box.Lower = { 2, 1, 1 };
  crop.Box.Upper = { 6, 4, 3 };
  std::vector<int> full(crop.FullNumberOfVoxels());
  for (std::size_t p = 0; p < full.size(); ++p)
  {
    full[p] = static_cast<int>(p);
  }
  std::vector<int> part(crop.Box.NumberOfVoxels());
  CropVoxels(full.data(), crop.FullDims, crop.Box, part.data());
  EXPECT_EQ(part.front(), (1 * 5 + 1) * 7 + 2);
  EXPECT_EQ(part.back(), (2 * 5 + 3) * 7 + 5);
  std::vector<int> back(full.size(), 0);
  UncropVoxels(part.data(), crop, -1, back.data());
  for (int k = 0; k < 4; ++k)
    for (int j = 0; j < 5; ++j)
      for (int i = 0; i < 7; ++i)
      {
        const std::size_t p = (static_cast<std::size_t>(k) * 5 + j) * 7 + i;
        const bool in = i >= 2 && i < 6 && j >= 1 && j < 4 && k >= 1 && k < 3;
        EXPECT_EQ(back[p], in ? full[p] : -1) << i << " " << j << " " << k;
      }
}

TEST(LabelGrid, CropGeometryKeepsWorldPositions)
{
  GridGeometry g;
  g.Dims = { 20, 30, 40 };
  g.Spacing = { 0.5, 2.0, 1.5 };
  g.Origin = { 1, 2, 3 };
  g.Direction = { 0, -1, 0, 1, 0, 0, 0, 0, 1 };
  VoxelBox box;
  box.Lower = { 4, 6, 8 };
  box.Upper = { 10, 20, 30 };
  const GridGeometry c = CropGeometry(g, box);
  EXPECT_EQ(c.Dims, (std::array<int, 3>{ 6, 14, 22 }));
  EXPECT_EQ(c.Spacing, g.Spacing);
  EXPECT_EQ(c.Direction, g.Direction);
  const Vec3 inFull = g.ToWorld(g.Centre(7, 9, 11));
  const Vec3 inCrop = c.ToWorld(c.Centre(3, 3, 3));
  for (int a = 0; a < 3; ++a)
  {
    EXPECT_NEAR(inCrop[a], inFull[a], 1e-12);
  }
}
