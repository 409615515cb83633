#include "Common/TetQuality.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace voxeltet;

namespace
{
const double Regular = std::acos(1.0 / 3.0) * 180.0 / M_PI; // 70.5288 degrees

TetQualities RegularTet()
{
  return ComputeQualities({ 1, 1, 1 }, { -1, 1, -1 }, { 1, -1, -1 }, { -1, -1, 1 });
}
} // namespace

TEST(TetQuality, RegularTetHasOptimalMeasures)
{
  const TetQualities q = RegularTet();
  EXPECT_NEAR(q.MinDihedral, Regular, 1e-9);
  EXPECT_NEAR(q.MaxDihedral, Regular, 1e-9);
  EXPECT_NEAR(q.RadiusRatio, 1.0, 1e-12);
  EXPECT_NEAR(q.MeanRatio, 1.0, 1e-12);
}

TEST(TetQuality, RightCornerTetHasKnownAngles)
{
  const TetQualities q = ComputeQualities({ 0, 0, 0 }, { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 });
  EXPECT_NEAR(q.MinDihedral, std::acos(1.0 / std::sqrt(3.0)) * 180.0 / M_PI, 1e-9); // 54.7356
  EXPECT_NEAR(q.MaxDihedral, 90.0, 1e-9);
  EXPECT_GT(q.RadiusRatio, 0.0);
  EXPECT_LT(q.RadiusRatio, 1.0);
}

TEST(TetQuality, SliverHasTinyMinAndHugeMaxDihedral)
{
  // Four points almost on a square: a flat sliver.
  const TetQualities q = ComputeQualities({ 0, 0, 0 }, { 1, 0, 0 }, { 1, 1, 1e-3 }, { 0, 1, 0 });
  EXPECT_LT(q.MinDihedral, 1.0);
  EXPECT_GT(q.MaxDihedral, 179.0);
  EXPECT_LT(q.MeanRatio, 0.05);
  EXPECT_LT(q.RadiusRatio, 0.05);
}

TEST(TetQuality, InvertedTetIsWorst)
{
  const TetQualities q = ComputeQualities({ 0, 0, 0 }, { 0, 1, 0 }, { 1, 0, 0 }, { 0, 0, 1 });
  EXPECT_EQ(q.MinDihedral, 0.0);
  EXPECT_EQ(q.MaxDihedral, 180.0);
  EXPECT_EQ(q.MeanRatio, 0.0);
}

TEST(TetQuality, MeasuresAreScaleAndRotationInvariant)
{
  const TetQualities a =
    ComputeQualities({ 0, 0, 0 }, { 2, 0.1, 0 }, { 0.3, 1.5, 0.2 }, { 0.1, 0.4, 1.1 });
  const double s = 37.0;
  // 90-degree rotation about z then scale.
  const TetQualities b = ComputeQualities({ 0, 0, 0 },
    { -0.1 * s, 2 * s, 0 },
    { -1.5 * s, 0.3 * s, 0.2 * s },
    { -0.4 * s, 0.1 * s, 1.1 * s });
  EXPECT_NEAR(a.MinDihedral, b.MinDihedral, 1e-9);
  EXPECT_NEAR(a.MaxDihedral, b.MaxDihedral, 1e-9);
  EXPECT_NEAR(a.RadiusRatio, b.RadiusRatio, 1e-12);
  EXPECT_NEAR(a.MeanRatio, b.MeanRatio, 1e-12);
}

TEST(TetQuality, SummaryCountsBadTets)
{
  TetMesh mesh;
  mesh.Points = { { 0, 0, 0 }, { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 }, { 1, 1, 1e-3 } };
  mesh.Tets = { { 0, 1, 2, 3 }, { 0, 1, 4, 2 } };
  const QualitySummary s = SummarizeQuality(mesh);
  EXPECT_EQ(s.NumberOfTets, 2u);
  EXPECT_EQ(s.Below6, 1u);
  EXPECT_EQ(s.Below18, 1u);
  EXPECT_NEAR(s.Q1.Max, 54.7356, 1e-3);
}
