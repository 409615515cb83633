#include "Common/LabelGrid.h"
#include "Common/SyntheticVolumes.h"

#include <gtest/gtest.h>

#include <cmath>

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
