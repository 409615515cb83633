// The Density stage core: medial axis, local feature size, sizing field and density map.
#include "Clustering/DiscreteCVD.h"
#include "Common/SyntheticVolumes.h"
#include "Common/Vec3.h"
#include "Density/DistanceTransform.h"
#include "Density/MedialAxis.h"
#include "Density/MedialAxisDensity.h"
#include "SampleMeshes.h" // Testing/Common

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <random>
#include <set>

using namespace voxeltet;

namespace
{
/// A box of a x b x c voxels (label 1) with a background margin of m voxels.
LabelGrid Box(int a, int b, int c, int m)
{
  LabelGrid grid;
  grid.Geometry.Dims = { a + 2 * m, b + 2 * m, c + 2 * m };
  const GridGeometry& g = grid.Geometry;
  std::vector<int> raw(g.NumberOfVoxels(), 0);
  for (int k = m; k < m + c; ++k)
    for (int j = m; j < m + b; ++j)
      for (int i = m; i < m + a; ++i)
        raw[g.Index(i, j, k)] = 1;
  grid.SetFromLabels(raw.data(), 0);
  return grid;
}

std::vector<std::uint8_t> MedialAxisOf(const LabelGrid& grid, double pruning)
{
  return ComputeMedialAxis(grid, BoundaryDistanceTransform(grid, 2), pruning, 2);
}

/// World position of a voxel of a synthetic volume (centred on the origin).
Vec3 World(const GridGeometry& g, std::size_t p)
{
  int i, j, k;
  g.IJK(p, i, j, k);
  return g.ToWorld(g.Centre(i, j, k));
}

double Norm(const Vec3& v)
{
  return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

/// The sphere of SyntheticVolumes with `count` 1-voxel bumps added just outside its surface.
LabelGrid NoisySphere(int n, int count, std::uint32_t seed)
{
  LabelGrid grid = MakeVolume("sphere", n);
  const GridGeometry& g = grid.Geometry;
  std::vector<std::int32_t> raw = RawLabels(grid);
  std::mt19937 rng(seed);
  int added = 0;
  while (added < count)
  {
    const std::size_t p = rng() % g.NumberOfVoxels();
    int i, j, k;
    g.IJK(p, i, j, k);
    const double r = Norm(World(g, p)) / g.Spacing[0];
    // A background voxel touching the surface along z becomes a bump.
    if (raw[p] == 0 && r < 100.0 / g.Spacing[0] + 1.0 && k > 0 && k + 1 < g.Dims[2] &&
        (raw[g.Index(i, j, k - 1)] != 0 || raw[g.Index(i, j, k + 1)] != 0))
    {
      raw[p] = 1;
      ++added;
    }
  }
  LabelGrid noisy;
  noisy.Geometry = g;
  noisy.SetFromLabels(raw.data(), 0);
  return noisy;
}

/// A rod of radius r voxels along x (from i = 4 to nx - 5, flat ends) in a grid of nx x w x w
/// voxels, its axis at (w - 1) / 2 in y and z: on a voxel row for an odd w, between rows for an
/// even w.
LabelGrid Rod(int nx, int w, double r)
{
  LabelGrid grid;
  grid.Geometry.Dims = { nx, w, w };
  const GridGeometry& g = grid.Geometry;
  std::vector<int> raw(g.NumberOfVoxels(), 0);
  const double c = 0.5 * (w - 1);
  for (int k = 0; k < w; ++k)
    for (int j = 0; j < w; ++j)
      for (int i = 4; i < nx - 4; ++i)
        raw[g.Index(i, j, k)] = std::hypot(j - c, k - c) <= r ? 1 : 0;
  grid.SetFromLabels(raw.data(), 0);
  return grid;
}

class Silent : public Progress
{
};

MedialAxisDensityResult RunDensity(const LabelGrid& grid,
  MedialAxisDensityParameters p,
  const std::vector<float>& user = {})
{
  Silent progress;
  return MedialAxisDensity(p).Run(grid, user, progress);
}
} // namespace

TEST(MedialAxis, OfABoxIsItsBisectorPlanesAndNothingOutside)
{
  const int m = 3;
  const LabelGrid grid = Box(20, 14, 9, m);
  const GridGeometry& g = grid.Geometry;
  const std::vector<std::uint8_t> medial =
    MedialAxisOf(grid, MedialAxisDensityParameters().MedialAxisPruning);
  std::size_t inside = 0;
  for (std::size_t p = 0; p < medial.size(); ++p)
  {
    int i, j, k;
    g.IJK(p, i, j, k);
    // Distances (in voxels) from the centre to the 6 faces of the box.
    double d[6] = {
      i - m + 0.5, m + 20 - 0.5 - i, j - m + 0.5, m + 14 - 0.5 - j, k - m + 0.5, m + 9 - 0.5 - k
    };
    std::sort(d, d + 6);
    const bool object = grid.Material[p] != Outside;
    if (medial[p])
    {
      // The outside of a convex box has no medial axis; inside, the two nearest faces of a
      // medial voxel are equally far, within a voxel.
      ASSERT_TRUE(object) << i << " " << j << " " << k;
      EXPECT_LE(d[1] - d[0], 1.0) << i << " " << j << " " << k;
      ++inside;
    }
    // Conversely a voxel exactly on a bisector, 2 voxels deep or more, is on the axis or next
    // to it (a 26-neighbour).
    if (object && d[0] == d[1] && d[0] >= 2.0)
    {
      bool near = false;
      for (int c = -1; c <= 1; ++c)
        for (int b = -1; b <= 1; ++b)
          for (int a = -1; a <= 1; ++a)
            near = near || medial[g.Index(i + a, j + b, k + c)];
      EXPECT_TRUE(near) << i << " " << j << " " << k;
    }
  }
  EXPECT_GT(inside, 100u);
}

TEST(MedialAxis, OfASphereIsItsCentreRegion)
{
  // At every resolution: the staircase of the voxelised surface makes no medial specks (at
  // 77, 100, 111, 150 and 200 voxels it did, before the speck removal).
  for (const int size : { 44, 77, 100, 111, 150 })
  {
    const LabelGrid grid = MakeVolume("sphere", size);
    const GridGeometry& g = grid.Geometry;
    const std::vector<std::uint8_t> medial =
      MedialAxisOf(grid, MedialAxisDensityParameters().MedialAxisPruning);
    std::size_t count = 0;
    for (std::size_t p = 0; p < medial.size(); ++p)
    {
      if (medial[p])
      {
        ASSERT_NE(grid.Material[p], Outside) << size;
        EXPECT_LE(Norm(World(g, p)), 2.0 * g.Spacing[0]) << size;
        ++count;
      }
    }
    EXPECT_GE(count, 1u) << size;
  }
}

TEST(MedialAxis, OfATorusIsItsCoreCircleWithinAVoxel)
{
  const LabelGrid grid = MakeVolume("torus", 56);
  const GridGeometry& g = grid.Geometry;
  const double s = g.Spacing[0];
  const std::vector<std::uint8_t> medial =
    MedialAxisOf(grid, MedialAxisDensityParameters().MedialAxisPruning);
  std::vector<Vec3> axis;
  for (std::size_t p = 0; p < medial.size(); ++p)
  {
    // The background has a medial axis too (the torus' axis of revolution): skip it.
    if (medial[p] && grid.Material[p] != Outside)
    {
      const Vec3 w = World(g, p);
      // Within a voxel's diagonal (the largest deviation measured on 2026-12-14 was 1.6 s:
      // the voxelised tube is not round).
      EXPECT_LE(std::hypot(std::hypot(w[0], w[1]) - 60.0, w[2]), std::sqrt(3.0) * s);
      axis.push_back(w);
    }
  }
  // Every point of the core circle has a medial voxel within a voxel.
  for (int step = 0; step < 72; ++step)
  {
    const double t = step * M_PI / 36;
    const Vec3 c{ 60.0 * std::cos(t), 60.0 * std::sin(t), 0.0 };
    double best = 1e9;
    for (const Vec3& w : axis)
    {
      best = std::min(best, Norm({ w[0] - c[0], w[1] - c[1], w[2] - c[2] }));
    }
    EXPECT_LE(best, std::sqrt(3.0) * s) << "angle " << step * 5;
  }
}

TEST(MedialAxis, PruningRemovesTheBranchesOfOneVoxelNoise)
{
  const LabelGrid grid = NoisySphere(44, 40, 7);
  const GridGeometry& g = grid.Geometry;
  const DistanceField distance = BoundaryDistanceTransform(grid, 2);
  // Medial voxels away from the centre region and deeper than the 1-voxel grooves and ridges
  // the bumps make themselves: branches grown from the bumps (inside and outside).
  const auto branches = [&](double pruning)
  {
    const std::vector<std::uint8_t> medial = ComputeMedialAxis(grid, distance, pruning, 2);
    std::size_t count = 0;
    for (std::size_t p = 0; p < medial.size(); ++p)
    {
      count +=
        medial[p] && Norm(World(g, p)) > 3.0 * g.Spacing[0] && distance.Distance[p] >= g.Spacing[0]
          ? 1
          : 0;
    }
    return count;
  };
  EXPECT_GT(branches(0.0), 1000u);
  EXPECT_EQ(branches(MedialAxisDensityParameters().MedialAxisPruning), 0u);
}

TEST(MedialAxis, OneVoxelThickPlateIsMedialEverywhere)
{
  const LabelGrid grid = MakeVolume("thin-plate-1", 40);
  const std::vector<std::uint8_t> medial =
    MedialAxisOf(grid, MedialAxisDensityParameters().MedialAxisPruning);
  std::size_t object = 0, marked = 0;
  for (std::size_t p = 0; p < medial.size(); ++p)
  {
    object += grid.Material[p] != Outside ? 1 : 0;
    marked += grid.Material[p] != Outside && medial[p] ? 1 : 0;
  }
  // Every voxel but the rim (where a fifth boundary face, the plate's edge, excludes it).
  EXPECT_GT(object, 500u);
  EXPECT_GE(marked, object * 9 / 10);
}

// A rod along a grid axis has its axis voxels tied between faces on two or four sides: the pair
// test marked none of them, and the rod's boundary took the feature size of the nearest medial
// voxel elsewhere (the synthetic tail at 100^3: up to 31.2 voxels at the rod's end against its
// radius of 2.3). The rod rule marks its axis (Documentation/Algorithm.md section 2).
TEST(MedialAxis, OfARodIsItsAxis)
{
  for (const double r : { 1.5, 2.0, 2.3, 2.5, 3.5, 6.0 })
    for (const int w : { 17, 18 })
    {
      if (r < 2 && w % 2 == 0)
      {
        continue; // a rod of 2 x 2 voxels: all boundary, no voxel has another one either side
      }
      const LabelGrid grid = Rod(60, w, r);
      const GridGeometry& g = grid.Geometry;
      const std::vector<std::uint8_t> medial =
        MedialAxisOf(grid, MedialAxisDensityParameters().MedialAxisPruning);
      const double c = 0.5 * (w - 1);
      for (int i = 12; i < g.Dims[0] - 12; ++i) // away from the ends' own branches
      {
        double nearest = HUGE_VAL;
        for (int k = 0; k < w; ++k)
          for (int j = 0; j < w; ++j)
            if (medial[g.Index(i, j, k)] && grid.Material[g.Index(i, j, k)] != Outside)
              nearest = std::min(nearest, std::hypot(j - c, k - c));
        EXPECT_LE(nearest, 1.0) << "radius " << r << ", width " << w << ", slice " << i;
      }
    }
}

// The rod of the synthetic tail (radius 2.27 voxels at 100^3): its boundary's feature size is
// about its radius all along it, not the distance to its root.
TEST(LocalFeatureSize, OfTheTailsRodIsItsRadius)
{
  const LabelGrid grid = MakeVolume("tail", 100);
  const GridGeometry& g = grid.Geometry;
  MedialAxisDensityParameters p;
  p.NumberOfVertices = 2000;
  const MedialAxisDensityResult result = RunDensity(grid, p);
  const double voxel = g.Spacing[0], radius = 5.0 / voxel;
  std::size_t rod = 0;
  double largest = 0;
  for (std::size_t q = 0; q < result.LocalFeatureSize.size(); ++q)
  {
    const Vec3 w = World(g, q);
    if (result.LocalFeatureSize[q] > 0 && w[0] > 20 && w[0] < 90) // the rod, beyond its root
    {
      ++rod;
      largest = std::max(largest, result.LocalFeatureSize[q] / voxel);
    }
  }
  EXPECT_GT(rod, 300u);
  EXPECT_LE(largest, 1.5 * radius) << "radius " << radius << " voxels";
}

// A thin rod oblique to the grid, tapering to a round end (the armadillo's ears: radius 2.8
// voxels at its root, 1.8 at the end's ball, the axis along (-0.5, 0.1, 0.86)), on a ball.
// Every voxel of its axis is within ShallowDepth of the boundary, and where the axis crosses
// the grid it breaks into groups under MinimumSpeckSize: the speck rule removed them and the
// end's feature size was the distance to the last group kept (the armadillo's ears: 10-15.6
// voxels within 6 of the apex, its rod's radius 2.2). Without the ridge test (Algorithm.md
// section 2) this end's feature size within 4 voxels of the apex was up to 21.7 voxels (the
// distance to the ball); with it at most 3.47.
TEST(LocalFeatureSize, OfAThinRodsTaperingEndIsItsRadius)
{
  const Vec3 root{ 28, 11, 12 }, axis = Normalized(Vec3{ -0.5, 0.1, 0.86 });
  const double length = 26, rootRadius = 2.8, endRadius = 1.8;
  const Vec3 apexCentre = Axpy(length, axis, root);
  const LabelGrid grid =
    MakeTaperedRod({ 40, 24, 48 }, root, axis, length, rootRadius, endRadius, 8);
  const GridGeometry& g = grid.Geometry;
  MedialAxisDensityParameters p;
  p.NumberOfVertices = 500;
  const MedialAxisDensityResult result = RunDensity(grid, p);
  const Vec3 apex = Axpy(endRadius, axis, apexCentre);
  double largest = 0;
  std::size_t end = 0;
  for (std::size_t q = 0; q < result.LocalFeatureSize.size(); ++q)
  {
    if (result.LocalFeatureSize[q] > 0 && Distance(World(g, q), apex) < 4)
    {
      ++end;
      largest = std::max(largest, double(result.LocalFeatureSize[q]));
    }
  }
  std::cout << end << " boundary voxels within 4 of the apex, feature size at most " << largest
            << " voxels\n";
  EXPECT_GT(end, 10u);
  EXPECT_LE(largest, 2 * rootRadius);
}

TEST(SizingField, IsKLipschitzAndClamped)
{
  const LabelGrid grid = MakeVolume("dumbbell", 48);
  const GridGeometry& g = grid.Geometry;
  MedialAxisDensityParameters p;
  p.Gradation = 0.3;
  p.MinimumSize = 12.0;
  p.MaximumSize = 20.0;
  const MedialAxisDensityResult r = RunDensity(grid, p);
  ASSERT_EQ(r.Reason, StopReason::Converged) << r.Message;
  bool lowerHit = false, upperHit = false;
  for (int k = 0; k < g.Dims[2]; ++k)
    for (int j = 0; j < g.Dims[1]; ++j)
      for (int i = 0; i < g.Dims[0]; ++i)
      {
        const std::size_t a = g.Index(i, j, k);
        if (grid.Material[a] == Outside)
        {
          EXPECT_EQ(r.Size[a], 0.0f);
          continue;
        }
        EXPECT_GE(r.Size[a], 12.0f);
        EXPECT_LE(r.Size[a], 20.0f);
        lowerHit = lowerHit || r.Size[a] == 12.0f;
        upperHit = upperHit || r.Size[a] == 20.0f;
        const int c[3] = { i, j, k };
        for (int axis = 0; axis < 3; ++axis)
        {
          if (c[axis] + 1 == g.Dims[axis])
          {
            continue;
          }
          const std::size_t b = a + (axis == 0 ? 1 : axis == 1 ? g.Dims[0] : g.Dims[0] * g.Dims[1]);
          if (grid.Material[b] != Outside)
          {
            EXPECT_LE(std::abs(r.Size[a] - r.Size[b]), p.Gradation * g.Spacing[axis] * 1.0001);
          }
        }
      }
  EXPECT_TRUE(lowerHit); // the rod (lfs 10) is clamped up to 12
  EXPECT_TRUE(upperHit); // the far sides of the balls (lfs 50) are clamped down to 20
}

TEST(SizingField, OnTheBoundaryOfASphereIsTheRadius)
{
  // At 100^3 the staircase specks of the medial axis once gave 10 % of the surface lfs < R / 3.
  for (const int size : { 50, 100 })
  {
    SCOPED_TRACE(size);
    const LabelGrid grid = MakeVolume("sphere", size);
    const GridGeometry& g = grid.Geometry;
    MedialAxisDensityParameters p;
    p.Gradation = 0.5;
    p.MinimumSize = 1e-3; // no clamp in effect
    const MedialAxisDensityResult r = RunDensity(grid, p);
    ASSERT_EQ(r.Reason, StopReason::Converged) << r.Message;
    double sum = 0;
    std::size_t count = 0;
    for (std::size_t q = 0; q < r.Size.size(); ++q)
    {
      if (r.LocalFeatureSize[q] > 0)
      {
        ASSERT_NEAR(r.Size[q], 100.0, 2.0 * g.Spacing[0]) << q;
        ASSERT_NEAR(r.LocalFeatureSize[q], 100.0, 2.0 * g.Spacing[0]) << q;
        sum += r.Size[q];
        ++count;
      }
    }
    ASSERT_GT(count, 1000u);
    EXPECT_NEAR(sum / count, 100.0, g.Spacing[0]);
    // At the centre h = lfs + K R (the digital radius' error of up to 2 voxels counts 1 + K times).
    const std::size_t centre = g.Index(g.Dims[0] / 2, g.Dims[1] / 2, g.Dims[2] / 2);
    EXPECT_NEAR(r.Size[centre], 100.0 * (1 + p.Gradation), (1 + p.Gradation) * 2.0 * g.Spacing[0]);
  }
}

TEST(Density, IntegralPredictsTheVertexBudget)
{
  const LabelGrid grid = MakeVolume("torus", 40);
  MedialAxisDensityParameters p;
  p.NumberOfVertices = 777;
  const MedialAxisDensityResult r = RunDensity(grid, p);
  ASSERT_EQ(r.Reason, StopReason::Converged) << r.Message;
  double predicted = 0, constant = 0;
  for (std::size_t q = 0; q < r.Density.size(); ++q)
  {
    if (grid.Material[q] == Outside)
    {
      EXPECT_EQ(r.Density[q], 0.0f);
      continue;
    }
    ASSERT_GT(r.Density[q], 0.0f);
    // rho = c h^-5 with one normalisation constant c for the whole volume.
    const double c = r.Density[q] * std::pow(double(r.Size[q]), 5.0);
    constant = constant == 0 ? c : constant;
    EXPECT_NEAR(c / constant, 1.0, 1e-5);
    predicted += std::pow(double(r.Density[q]), 0.6); // volumes in voxels
  }
  EXPECT_NEAR(predicted, 777.0, 777.0 * 1e-4);
}

TEST(Density, DoesNotDependOnTheScaleOfTheImage)
{
  // Sizes in voxel units: spacing 1e-8 (was "Density ... inf") and 1e9 (was "density is
  // zero") give the density of the same image at spacing 1, and the sizes scale with it.
  LabelGrid grid = MakeVolume("two-materials", 32);
  grid.Geometry.Spacing = { 1, 1, 1 };
  MedialAxisDensityParameters p;
  p.NumberOfVertices = 500;
  const MedialAxisDensityResult reference = RunDensity(grid, p);
  ASSERT_EQ(reference.Reason, StopReason::Converged) << reference.Message;
  for (const double scale : { 1e-8, 1e9 })
  {
    LabelGrid scaled = grid;
    scaled.Geometry.Spacing = { scale, scale, scale };
    const MedialAxisDensityResult r = RunDensity(scaled, p);
    ASSERT_EQ(r.Reason, StopReason::Converged) << r.Message;
    for (std::size_t q = 0; q < r.Density.size(); ++q)
    {
      ASSERT_TRUE(std::isfinite(r.Density[q])) << q;
      ASSERT_NEAR(r.Density[q], reference.Density[q], 1e-4 * reference.Density[q]) << q;
      ASSERT_NEAR(r.Size[q], reference.Size[q] * scale, 1e-4 * reference.Size[q] * scale) << q;
      ASSERT_EQ(r.MedialAxis[q], reference.MedialAxis[q]) << q;
    }
  }
}

TEST(Density, WithoutTheFeatureArraysIsTheSameDensity)
{
  // KeepFeatureArrays off (the filter without OutputFeatureArrays) frees the intermediate arrays
  // as soon as they are dead: the same Density to the bit, the four others empty; also with an
  // anisotropic spacing (the run in units of the finest spacing) and with a medial axis.
  for (const char* name : { "dumbbell", "anisotropic" })
  {
    const LabelGrid grid = MakeVolume(name, 40);
    MedialAxisDensityParameters p;
    p.NumberOfVertices = 600;
    const MedialAxisDensityResult kept = RunDensity(grid, p);
    p.KeepFeatureArrays = false;
    const MedialAxisDensityResult freed = RunDensity(grid, p);
    ASSERT_EQ(kept.Reason, StopReason::Converged) << kept.Message;
    ASSERT_EQ(freed.Reason, StopReason::Converged) << freed.Message;
    EXPECT_GT(kept.NumberOfMedialVoxels, 0u) << name;
    EXPECT_EQ(freed.NumberOfMedialVoxels, kept.NumberOfMedialVoxels) << name;
    EXPECT_EQ(freed.NumberOfSizingRounds, kept.NumberOfSizingRounds) << name;
    EXPECT_EQ(freed.Density, kept.Density) << name;
    EXPECT_EQ(kept.Size.size(), grid.Material.size()) << name;
    EXPECT_TRUE(freed.Distance.empty() && freed.MedialAxis.empty() &&
                freed.LocalFeatureSize.empty() && freed.Size.empty())
      << name;
  }
}

TEST(Density, UniformModeIsConstantAndUserDensityMultipliesIn)
{
  const LabelGrid grid = MakeVolume("dumbbell", 32);
  const std::size_t n = grid.Geometry.NumberOfVoxels();
  MedialAxisDensityParameters p;
  p.Uniform = true;
  p.NumberOfVertices = 300;
  const MedialAxisDensityResult uniform = RunDensity(grid, p);
  ASSERT_EQ(uniform.Reason, StopReason::Converged) << uniform.Message;
  std::vector<float> painted(n);
  for (std::size_t q = 0; q < n; ++q)
  {
    painted[q] = q % 3 == 0 ? 4.0f : 1.0f;
  }
  const MedialAxisDensityResult weighted = RunDensity(grid, p, painted);
  ASSERT_EQ(weighted.Reason, StopReason::Converged) << weighted.Message;
  float first = 0, ratio = 0;
  for (std::size_t q = 0; q < n; ++q)
  {
    if (grid.Material[q] == Outside)
    {
      continue;
    }
    first = first == 0 ? uniform.Density[q] : first;
    EXPECT_FLOAT_EQ(uniform.Density[q], first);
    ratio = ratio == 0 ? weighted.Density[q] / (painted[q] * uniform.Density[q]) : ratio;
    EXPECT_NEAR(weighted.Density[q] / (painted[q] * uniform.Density[q]), ratio, 1e-5 * ratio);
  }
}

TEST(MedialAxisDensity, IndependentOfTheThreadCount)
{
  const LabelGrid grid = MakeRandomBlobs(36, 3, 4);
  MedialAxisDensityParameters p;
  p.NumberOfThreads = 1;
  const MedialAxisDensityResult one = RunDensity(grid, p);
  p.NumberOfThreads = 2;
  const MedialAxisDensityResult two = RunDensity(grid, p);
  ASSERT_EQ(one.Reason, StopReason::Converged);
  EXPECT_EQ(one.Distance, two.Distance);
  EXPECT_EQ(one.MedialAxis, two.MedialAxis);
  EXPECT_EQ(one.LocalFeatureSize, two.LocalFeatureSize);
  EXPECT_EQ(one.Size, two.Size);
  EXPECT_EQ(one.Density, two.Density);
}

TEST(MedialAxisDensity, NoBoundaryGivesAUniformDensityAndAWarning)
{
  LabelGrid grid;
  grid.Geometry.Dims = { 6, 5, 4 };
  grid.Geometry.Spacing = { 2, 2, 2 };
  const std::vector<int> raw(120, 7);
  grid.SetFromLabels(raw.data(), 0);
  MedialAxisDensityParameters p;
  p.NumberOfVertices = 12;
  const MedialAxisDensityResult r = RunDensity(grid, p);
  ASSERT_EQ(r.Reason, StopReason::Converged);
  EXPECT_FALSE(r.Message.empty());
  EXPECT_EQ(r.NumberOfBoundaryFaces, 0u);
  for (std::size_t q = 0; q < 120; ++q)
  {
    EXPECT_EQ(r.Distance[q], -1.0f);
    EXPECT_EQ(r.MedialAxis[q], 0);
    EXPECT_FLOAT_EQ(r.Size[q], std::cbrt(960.0f / 12.0f));
    EXPECT_FLOAT_EQ(r.Density[q], r.Density[0]);
  }
}

TEST(MedialAxisDensity, BadInputIsAnError)
{
  LabelGrid background;
  background.Geometry.Dims = { 4, 4, 4 };
  const std::vector<int> zeros(64, 0);
  background.SetFromLabels(zeros.data(), 0);
  EXPECT_EQ(RunDensity(background, {}).Reason, StopReason::Error);

  const LabelGrid sphere = MakeVolume("sphere", 12);
  MedialAxisDensityParameters p;
  p.Gradation = 0.0;
  EXPECT_EQ(RunDensity(sphere, p).Reason, StopReason::Error);
  p.Gradation = -1.0;
  EXPECT_EQ(RunDensity(sphere, p).Reason, StopReason::Error);
  p = {};
  p.MinimumSize = 5.0;
  p.MaximumSize = 4.0;
  const MedialAxisDensityResult r = RunDensity(sphere, p);
  EXPECT_EQ(r.Reason, StopReason::Error);
  EXPECT_NE(r.Message.find("MinimumSize"), std::string::npos);
  EXPECT_TRUE(r.Density.empty());
  p = {};
  EXPECT_EQ(RunDensity(sphere, p, std::vector<float>(5, 1.0f)).Reason, StopReason::Error);
  EXPECT_EQ(
    RunDensity(sphere, p, std::vector<float>(12 * 12 * 12, 0.0f)).Reason, StopReason::Error);
}

TEST(MedialAxisDensity, AbortStopsTheRun)
{
  class Abort : public Progress
  {
  public:
    bool ShouldStop() override { return true; }
  } abort;
  const MedialAxisDensityResult r = MedialAxisDensity({}).Run(MakeVolume("sphere", 16), {}, abort);
  EXPECT_EQ(r.Reason, StopReason::Aborted);
}

// The workers of a step poll the stop flag (Common/Parallel.h): a stop asked for during the
// distance transform ends the run there, before the next phase is even reported; and a stop at
// any later poll gives Aborted too, never a partial result.
TEST(MedialAxisDensity, WorkersSeeTheStopWithinAStep)
{
  class StopAt : public Progress
  {
  public:
    explicit StopAt(int asks)
      : Asks(asks)
    {
    }
    void Report(double, const char* phase) override { this->Phases.push_back(phase); }
    bool ShouldStop() override { return ++this->Asked >= this->Asks; }
    int Asks, Asked = 0;
    std::vector<std::string> Phases;
  };
  const LabelGrid grid = MakeVolume("dumbbell", 24);
  MedialAxisDensityParameters p;
  p.NumberOfThreads = 2;
  StopAt first(1);
  const MedialAxisDensityResult r = MedialAxisDensity(p).Run(grid, {}, first);
  EXPECT_EQ(r.Reason, StopReason::Aborted);
  EXPECT_TRUE(r.Density.empty());
  ASSERT_EQ(first.Phases.size(), 1u);
  EXPECT_EQ(first.Phases[0], "Distance transform");
  // With one thread every poll is the calling thread's: the asks of a run are the same in every
  // run, and a stop at any of them (the first, the middle, the last) gives Aborted.
  p.NumberOfThreads = 1;
  StopAt never(1 << 30);
  ASSERT_EQ(MedialAxisDensity(p).Run(grid, {}, never).Reason, StopReason::Converged);
  ASSERT_GT(never.Asked, 10); // polled within the steps, not only between them
  for (int asks : { 2, never.Asked / 2, never.Asked })
  {
    StopAt later(asks);
    const MedialAxisDensityResult s = MedialAxisDensity(p).Run(grid, {}, later);
    EXPECT_EQ(s.Reason, StopReason::Aborted) << "stop at ask " << asks << " of " << never.Asked;
    EXPECT_TRUE(s.Density.empty());
  }
}

namespace
{
/// Distinct clusters among the domain voxels of the voxel layer nearest to x = 0: the rod's
/// cross-section in the middle of the dumbbell.
std::size_t ClustersAcrossTheRod(const LabelGrid& grid, const std::vector<float>& density)
{
  ClusteringParameters c;
  c.NumberOfClusters = 120;
  c.Seed = 3;
  Silent progress;
  const ClusteringResult r = DiscreteCVD(c).Run(grid, density, progress);
  EXPECT_NE(r.Reason, StopReason::Error) << r.Message;
  const GridGeometry& g = grid.Geometry;
  std::set<std::int32_t> clusters;
  for (int k = 0; k < g.Dims[2]; ++k)
    for (int j = 0; j < g.Dims[1]; ++j)
    {
      const std::size_t p = g.Index(g.Dims[0] / 2, j, k);
      if (grid.Material[p] != Outside)
      {
        clusters.insert(r.ClusterId[p]);
      }
    }
  return clusters.size();
}
} // namespace

TEST(MedialAxisDensity, DumbbellGetsThreeVerticesAcrossItsRodOnlyWithTheDensity)
{
  const LabelGrid grid = MakeVolume("dumbbell", 48);
  MedialAxisDensityParameters p;
  p.NumberOfVertices = 120;
  const MedialAxisDensityResult graded = RunDensity(grid, p);
  ASSERT_EQ(graded.Reason, StopReason::Converged) << graded.Message;
  p.Uniform = true;
  const MedialAxisDensityResult uniform = RunDensity(grid, p);
  EXPECT_GE(ClustersAcrossTheRod(grid, graded.Density), 3u);
  EXPECT_LT(ClustersAcrossTheRod(grid, uniform.Density), 3u);
}
