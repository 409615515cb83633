// The benchmark's own test for its real-data cases (Benchmarks/CTLikeVolume.h, RealData.h): the
// generated CT-like volume depends on its seed only and has the structures it promises (a mostly
// background anisotropic image, four labels, a wall two voxels thin, vessels two to three voxels
// wide), the dihedral-angle histogram counts six angles per tet in the right bins, and the
// driver reads the CLI's stage times.
#include "CTLikeVolume.h"
#include "RealData.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace
{
int LabelAt(const voxeltet::LabelGrid& grid, int i, int j, int k)
{
  const auto m = grid.Material[grid.Geometry.Index(i, j, k)];
  return m < 0 ? 0 : static_cast<int>(grid.LabelValues[m]);
}

/// Bounding boxes (extent along i and j) of the 4-connected components of `label` in slice k.
std::vector<std::pair<int, int>> ComponentExtents(const voxeltet::LabelGrid& grid, int label, int k)
{
  const auto& d = grid.Geometry.Dims;
  std::vector<char> seen(static_cast<std::size_t>(d[0]) * d[1], 0);
  std::vector<std::pair<int, int>> extents;
  for (int j0 = 0; j0 < d[1]; ++j0)
    for (int i0 = 0; i0 < d[0]; ++i0)
    {
      if (seen[j0 * d[0] + i0] || LabelAt(grid, i0, j0, k) != label)
        continue;
      int iMin = i0, iMax = i0, jMin = j0, jMax = j0;
      std::vector<std::pair<int, int>> stack = { { i0, j0 } };
      seen[j0 * d[0] + i0] = 1;
      while (!stack.empty())
      {
        const auto [i, j] = stack.back();
        stack.pop_back();
        iMin = std::min(iMin, i), iMax = std::max(iMax, i);
        jMin = std::min(jMin, j), jMax = std::max(jMax, j);
        const int next[4][2] = { { i - 1, j }, { i + 1, j }, { i, j - 1 }, { i, j + 1 } };
        for (const auto& n : next)
          if (n[0] >= 0 && n[0] < d[0] && n[1] >= 0 && n[1] < d[1] && !seen[n[1] * d[0] + n[0]] &&
              LabelAt(grid, n[0], n[1], k) == label)
          {
            seen[n[1] * d[0] + n[0]] = 1;
            stack.push_back({ n[0], n[1] });
          }
      }
      extents.push_back({ iMax - iMin + 1, jMax - jMin + 1 });
    }
  return extents;
}
/// Seed 1, generated once for the tests below (about 3 s of CPU).
const voxeltet::LabelGrid& SeedOne()
{
  static const voxeltet::LabelGrid grid = voxeltet::MakeCTLikeVolume(1);
  return grid;
}
} // namespace

TEST(CTLikeVolume, IsLargeMostlyBackgroundAnisotropicAndSeeded)
{
  const auto& a = SeedOne();
  EXPECT_EQ(a.Geometry.Dims, (std::array<int, 3>{ 400, 400, 160 }));
  EXPECT_EQ(a.Geometry.Spacing, (voxeltet::Vec3{ 0.7, 0.7, 2.0 }));
  EXPECT_EQ(a.LabelValues, (std::vector<long long>{ 1, 2, 3, 4 }));
  const double foreground =
    static_cast<double>(a.NumberOfDomainVoxels()) / a.Geometry.NumberOfVoxels();
  EXPECT_GT(foreground, 0.15);
  EXPECT_LT(foreground, 0.4);
  EXPECT_NE(a.Material, voxeltet::MakeCTLikeVolume(2).Material);
}

TEST(CTLikeVolume, WallIsTwoVoxelsThinAndVesselsTwoToThreeWide)
{
  const auto& grid = SeedOne();
  // Along the row through the body's axis the wall is crossed radially: runs of exactly 2.
  int runs = 0;
  for (int k : { 40, 80, 120 })
  {
    int run = 0;
    for (int i = 0; i <= 400; ++i)
    {
      if (i < 400 && LabelAt(grid, i, 200, k) == 4)
      {
        ++run;
        continue;
      }
      if (run > 0)
      {
        EXPECT_EQ(run, 2) << "slice " << k << " ends at " << i;
        ++runs;
      }
      run = 0;
    }
  }
  EXPECT_EQ(runs, 6); // both sides of three slices
  // The trunks cross every slice of the body: components 2 or 3 voxels across.
  const auto vessels = ComponentExtents(grid, 3, 30); // z = 60 mm: below the organ's branches
  EXPECT_GE(vessels.size(), 5u);
  for (const auto& [wi, wj] : vessels)
  {
    EXPECT_GE(std::max(wi, wj), 2);
    EXPECT_LE(std::max(wi, wj), 4); // 3 wide, plus one where the trunk is oblique
  }
}

TEST(DihedralHistogram, CountsSixAnglesPerTetInTheirBins)
{
  voxeltet::TetMesh regular;
  const double h = std::sqrt(2.0 / 3.0), r = 1.0 / std::sqrt(3.0);
  regular.Points = { { r, 0, 0 }, { -r / 2, 0.5, 0 }, { -r / 2, -0.5, 0 }, { 0, 0, h } };
  regular.Tets = { { 0, 1, 2, 3 } };
  auto bins = voxeltet::DihedralHistogram(regular);
  ASSERT_EQ(bins.size(), 18u);
  EXPECT_EQ(bins[7], 6u); // acos(1/3) = 70.53 degrees
  // A flat tet (a vertex just above the opposite face): angles near 0 and near 180 degrees.
  voxeltet::TetMesh flat;
  flat.Points = { { 0, 0, 0 }, { 1, 0, 0 }, { 0, 1, 0 }, { 0.3, 0.3, 0.001 } };
  flat.Tets = { { 0, 1, 2, 3 } };
  bins = voxeltet::DihedralHistogram(flat);
  std::size_t total = 0;
  for (const auto n : bins)
    total += n;
  EXPECT_EQ(total, 6u);
  EXPECT_EQ(bins[0], 3u);
  EXPECT_EQ(bins[17], 3u);
}

// The driver reads the CLI's stage lines (voxeltet.cxx) for the time column: with and without
// the CPU and memory tail, and not the stage's other report lines.
TEST(RealDataBenchmark, ReadsTheStageTimesOfTheCliReport)
{
  std::string stage;
  double seconds = 0;
  EXPECT_TRUE(voxeltet::ParseStageTime(
    "clustering: 218.884 s (cpu 101.501 s), peak memory 560 MiB", stage, seconds));
  EXPECT_EQ(stage, "clustering");
  EXPECT_DOUBLE_EQ(seconds, 218.884);
  double peak = 0;
  EXPECT_TRUE(voxeltet::ParseStageTime(
    "optimizer: 39.9 s (cpu 52.0 s), peak memory 206 MiB", stage, seconds, &peak));
  EXPECT_EQ(stage, "optimizer");
  EXPECT_DOUBLE_EQ(peak, 206.0);
  EXPECT_TRUE(voxeltet::ParseStageTime("dual: 0.5 s", stage, seconds, &peak));
  EXPECT_EQ(stage, "dual");
  EXPECT_DOUBLE_EQ(peak, -1.0);
  EXPECT_FALSE(voxeltet::ParseStageTime("clustering: 5000 clusters, 9 passes", stage, seconds));
  EXPECT_FALSE(voxeltet::ParseStageTime("density: 8688 medial voxels", stage, seconds));
  EXPECT_FALSE(voxeltet::ParseStageTime("dual: 0.5 s and more", stage, seconds));
}
