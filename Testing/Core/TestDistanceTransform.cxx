// The exact distance transforms of the Density stage against brute force.
#include "Density/DistanceTransform.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

using namespace voxeltet;

namespace
{
LabelGrid RandomGrid(std::array<int, 3> dims,
  Vec3 spacing,
  int labels,
  double background,
  std::uint32_t seed)
{
  LabelGrid grid;
  grid.Geometry.Dims = dims;
  grid.Geometry.Spacing = spacing;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<int> raw(grid.Geometry.NumberOfVoxels());
  for (int& v : raw)
  {
    v = uniform(rng) < background ? 0 : 1 + static_cast<int>(rng() % labels);
  }
  grid.SetFromLabels(raw.data(), 0);
  return grid;
}

/// All boundary-face midpoints, by enumerating every pair of 6-neighbours.
std::vector<Vec3> BruteForceFaces(const LabelGrid& grid)
{
  const GridGeometry& g = grid.Geometry;
  std::vector<Vec3> faces;
  for (int k = 0; k < g.Dims[2]; ++k)
    for (int j = 0; j < g.Dims[1]; ++j)
      for (int i = 0; i < g.Dims[0]; ++i)
        for (int a = 0; a < 3; ++a)
        {
          int n[3] = { i, j, k };
          ++n[a];
          if (n[a] < g.Dims[a] &&
              grid.Material[g.Index(i, j, k)] != grid.Material[g.Index(n[0], n[1], n[2])])
          {
            Vec3 c = g.Centre(i, j, k);
            c[a] += 0.5 * g.Spacing[a];
            faces.push_back(c);
          }
        }
  return faces;
}

double Distance(const Vec3& a, const Vec3& b)
{
  return std::sqrt(
    (a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

void ExpectEqualsBruteForce(const LabelGrid& grid)
{
  const GridGeometry& g = grid.Geometry;
  const std::vector<Vec3> faces = BruteForceFaces(grid);
  const DistanceField field = BoundaryDistanceTransform(grid, 2);
  ASSERT_EQ(field.NumberOfBoundaryFaces, faces.size());
  const FaceIndexer indexer(g);
  for (int k = 0; k < g.Dims[2]; ++k)
    for (int j = 0; j < g.Dims[1]; ++j)
      for (int i = 0; i < g.Dims[0]; ++i)
      {
        const Vec3 c = g.Centre(i, j, k);
        double best = std::numeric_limits<double>::infinity();
        for (const Vec3& f : faces)
        {
          best = std::min(best, Distance(c, f));
        }
        const std::size_t p = g.Index(i, j, k);
        ASSERT_NE(field.Feature[p], NoFeature);
        EXPECT_NEAR(field.Distance[p], best, 1e-5 * best) << i << " " << j << " " << k;
        // The feature is a nearest face itself, not only a face at the right distance.
        EXPECT_NEAR(Distance(c, indexer.Position(field.Feature[p])), best, 1e-5 * best);
      }
}
} // namespace

TEST(DistanceTransform, EqualsBruteForceOnRandomVolumes)
{
  for (std::uint32_t seed = 1; seed <= 6; ++seed)
  {
    // Sparse to dense boundaries: mostly background with a few labels, up to noise.
    const double background = 0.5 + 0.08 * seed;
    ExpectEqualsBruteForce(RandomGrid({ 9, 7, 8 }, { 1, 1, 1 }, 1 + seed % 3, background, seed));
  }
}

TEST(DistanceTransform, EqualsBruteForceWithAnisotropicSpacing)
{
  for (std::uint32_t seed = 11; seed <= 14; ++seed)
  {
    ExpectEqualsBruteForce(RandomGrid({ 8, 10, 6 }, { 0.7, 1.9, 3.1 }, 2, 0.93, seed));
  }
}

TEST(DistanceTransform, SingleFaceGivesTheDistanceToItsMidpoint)
{
  LabelGrid grid; // two voxels of different labels: one face at x = 0.5 s
  grid.Geometry.Dims = { 2, 1, 1 };
  grid.Geometry.Spacing = { 2.0, 1.0, 1.0 };
  const int raw[2] = { 0, 1 };
  grid.SetFromLabels(raw, 0);
  const DistanceField field = BoundaryDistanceTransform(grid, 1);
  EXPECT_EQ(field.NumberOfBoundaryFaces, 1u);
  EXPECT_FLOAT_EQ(field.Distance[0], 1.0f);
  EXPECT_FLOAT_EQ(field.Distance[1], 1.0f);
}

TEST(DistanceTransform, NoBoundaryLeavesEveryVoxelWithoutFeature)
{
  LabelGrid grid;
  grid.Geometry.Dims = { 4, 3, 2 };
  const std::vector<int> raw(24, 3);
  grid.SetFromLabels(raw.data(), 0);
  const DistanceField field = BoundaryDistanceTransform(grid, 2);
  EXPECT_EQ(field.NumberOfBoundaryFaces, 0u);
  for (std::uint32_t f : field.Feature)
  {
    EXPECT_EQ(f, NoFeature);
  }
}

TEST(DistanceTransform, IndependentOfTheThreadCount)
{
  const LabelGrid grid = RandomGrid({ 31, 17, 23 }, { 1, 1.5, 0.8 }, 3, 0.97, 5);
  const DistanceField one = BoundaryDistanceTransform(grid, 1);
  const DistanceField two = BoundaryDistanceTransform(grid, 2);
  EXPECT_EQ(one.Feature, two.Feature);
  EXPECT_EQ(one.Distance, two.Distance);
}

TEST(DistanceTransform, SiteTransformEqualsBruteForce)
{
  GridGeometry g;
  g.Dims = { 9, 6, 7 };
  g.Spacing = { 1.3, 0.6, 2.2 };
  std::mt19937 rng(3);
  std::vector<std::uint8_t> site(g.NumberOfVoxels());
  for (auto& s : site)
  {
    s = rng() % 29 == 0 ? 1 : 0;
  }
  std::vector<float> squared;
  std::vector<std::uint32_t> nearest;
  SiteDistanceTransform(g, site, 2, squared, nearest);
  for (std::size_t p = 0; p < site.size(); ++p)
  {
    int i, j, k;
    g.IJK(p, i, j, k);
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t q = 0; q < site.size(); ++q)
    {
      int a, b, c;
      g.IJK(q, a, b, c);
      const double d = Distance(g.Centre(i, j, k), g.Centre(a, b, c));
      best = site[q] ? std::min(best, d * d) : best;
    }
    ASSERT_NE(nearest[p], NoFeature);
    EXPECT_TRUE(site[nearest[p]]);
    EXPECT_NEAR(squared[p], best, 1e-5 * best + 1e-6);
  }
}

TEST(DistanceTransform, FaceIdsRoundTripAndTheirLimitIsKnown)
{
  GridGeometry g;
  g.Dims = { 1024, 1024, 512 };
  const FaceIndexer big(g);
  EXPECT_TRUE(big.Fits());
  int x, y, z;
  big.Decode(big.Pack(2047 - 1, 2046, 1021), x, y, z);
  EXPECT_EQ(x, 2046);
  EXPECT_EQ(y, 2046);
  EXPECT_EQ(z, 1021);
  EXPECT_NE(big.Pack(2046, 2046, 1022), NoFeature);
  g.Dims = { 1025, 1024, 512 };
  EXPECT_FALSE(FaceIndexer(g).Fits());
}
