// The sub-voxel target surfaces (Filters/Core/Surface, Documentation/Algorithm.md section 5.1):
// points of the voxel-face staircase of exactly known shapes, projected onto the target, land on
// the exact surface (mean signed distance <= 0.1 voxel, largest <= 0.5 voxel), and the target
// respects the voxel labels (no centre flipped, nothing found away from the labels' surface).
#include "Common/SyntheticVolumes.h"
#include "Common/Vec3.h"
#include "Surface/GreyIsoSurface.h"
#include "Surface/SmoothLabelSurface.h"
#include "SurfaceTestUtilities.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

using namespace voxeltet;
using namespace voxeltet::surfacetest;

namespace
{
struct Projected
{
  Spread Distance; // signed distance to the exact surface, in voxels
  std::size_t Failed = 0, Total = 0;
};

Projected ProjectStaircase(const LabelGrid& grid,
  const SurfaceTarget& target,
  std::int32_t a,
  std::int32_t b,
  const SignedDistance& exact)
{
  const double voxel = grid.Geometry.Spacing[0];
  std::vector<double> distances;
  Projected r;
  for (const Vec3& p : StaircasePoints(grid, a, b, 3000))
  {
    Vec3 q;
    ++r.Total;
    if (!target.ProjectOntoPatch(a, b, p, 2.0 * voxel, q))
    {
      ++r.Failed;
      continue;
    }
    distances.push_back(exact(q) / voxel);
  }
  r.Distance = SpreadOf(distances);
  return r;
}

void ExpectOnSurface(const Projected& r, const std::string& what)
{
  SCOPED_TRACE(what);
  std::cout << what << ": " << r.Total << " staircase points, " << r.Failed
            << " not projected, signed distance mean " << r.Distance.Mean << " max "
            << r.Distance.MaxAbs << " rms " << r.Distance.Rms << " voxel\n";
  EXPECT_GT(r.Total, 100u);
  EXPECT_LE(r.Failed, r.Total / 100); // the surface is found near (almost) every face
  EXPECT_LE(std::abs(r.Distance.Mean), 0.1);
  EXPECT_LE(r.Distance.MaxAbs, 0.5);
}
} // namespace

TEST(SubVoxelSurface, SphereStaircaseProjectsOntoTheSphere)
{
  for (int n : { 40, 60, 100 })
  {
    const LabelGrid grid = MakeVolume("sphere", n);
    const SmoothLabelSurface target(grid, 1.0);
    ExpectOnSurface(
      ProjectStaircase(grid, target, Outside, 0, Sphere(100.0)), "sphere " + std::to_string(n));
  }
}

TEST(SubVoxelSurface, TorusStaircaseProjectsOntoTheTorus)
{
  for (int n : { 50, 80, 120 })
  {
    const LabelGrid grid = MakeVolume("torus", n);
    const SmoothLabelSurface target(grid, 1.0);
    ExpectOnSurface(
      ProjectStaircase(grid, target, Outside, 0, Torus()), "torus " + std::to_string(n));
  }
}

TEST(SubVoxelSurface, NestedSpheresGiveBothSurfaces)
{
  const LabelGrid grid = MakeVolume("two-materials", 80); // material 0 inside, 1 the shell
  const SmoothLabelSurface target(grid, 1.0);
  ExpectOnSurface(ProjectStaircase(grid, target, 0, 1, Sphere(50.0)), "interface r = 50");
  ExpectOnSurface(ProjectStaircase(grid, target, Outside, 1, Sphere(100.0)), "boundary r = 100");
  // The outer boundary of the inner ball does not exist: it never touches the background.
  Vec3 q;
  EXPECT_FALSE(target.ProjectOntoPatch(Outside, 0, { 50.0, 0, 0 }, 5.0, q));
}

// The solve's secant steps and its unchecked last step (Algorithm.md section 5.1, Projection)
// end where the corrected, deblurred level of the patch is within the solve's tolerance (1e-3 of
// the spacing, first order): measured on the torus's curved staircase and the nested spheres'
// interface.
TEST(SubVoxelSurface, ProjectionsEndOnTheirPatch)
{
  for (const char* name : { "torus", "two-materials" })
  {
    const LabelGrid grid = MakeVolume(name, 60);
    const SmoothLabelSurface target(grid, 1.0);
    const double voxel = grid.Geometry.Spacing[0];
    const std::int32_t a = std::string(name) == "torus" ? Outside : 0;
    const std::int32_t b = std::string(name) == "torus" ? 0 : 1;
    double worst = 0;
    std::size_t found = 0;
    for (const Vec3& p : StaircasePoints(grid, a, b, 2000))
    {
      Vec3 q, gradient;
      if (target.ProjectOntoPatch(a, b, p, 2.0 * voxel, q))
      {
        ++found;
        const double level = target.PatchLevel(a, b, q, gradient);
        worst = std::max(worst, std::abs(level) / std::sqrt(Dot(gradient, gradient)) / voxel);
      }
    }
    std::cout << name << ": " << found << " projected, largest first-order distance to the patch "
              << worst << " voxel\n";
    EXPECT_GT(found, 100u);
    EXPECT_LE(worst, 1e-3);
  }
}

TEST(SubVoxelSurface, AnisotropicSpacingUsesWorldUnits)
{
  const LabelGrid grid = MakeVolume("anisotropic", 60); // spacing (s, s, 2.5 s)
  const SmoothLabelSurface target(grid, 1.0);
  const double mean = std::cbrt(grid.Geometry.VoxelVolume());
  EXPECT_NEAR(target.Sigma(), mean, 1e-9);
  std::vector<double> distances;
  std::size_t failed = 0;
  const double coarse = grid.Geometry.Spacing[2];
  for (const Vec3& p : StaircasePoints(grid, Outside, 0, 3000))
  {
    Vec3 q;
    if (!target.ProjectOntoPatch(Outside, 0, p, 2.0 * coarse, q))
    {
      ++failed;
      continue;
    }
    distances.push_back(Sphere(100.0)(q) / coarse); // in the coarse voxels
  }
  const Spread s = SpreadOf(distances);
  std::cout << "anisotropic: mean " << s.Mean << " max " << s.MaxAbs << " coarse voxel, " << failed
            << " not projected\n";
  EXPECT_LE(std::abs(s.Mean), 0.1);
  EXPECT_LE(s.MaxAbs, 0.5);
  EXPECT_LE(failed, s.Count / 100);
}

TEST(SubVoxelSurface, TheTargetFlipsNoVoxelCentre)
{
  // A plate one voxel thick: a Gaussian of one voxel smooths it below one half everywhere, so
  // the smoothed surface alone would lose it; the centre correction keeps every centre of the
  // plate inside and its surface about the plate's faces. The one global scale (the adaptive
  // one smooths the plate less, ThinLayersKeepTheirThickness): the correction is what is tested.
  const LabelGrid plate = MakeVolume("thin-plate-1", 40);
  const SmoothLabelSurface target(plate, 1.0, false);
  const double s = plate.Geometry.Spacing[0];
  EXPECT_LT(target.Indicator(0, { 0, 0, 0 }), 0.5); // the raw smoothed indicator
  std::vector<double> offFace;
  std::size_t failed = 0;
  for (const Vec3& p : StaircasePoints(plate, Outside, 0))
  {
    Vec3 q;
    if (std::abs(p[2]) < 0.25 * s || std::max(std::abs(p[0]), std::abs(p[1])) > 70.0)
    {
      continue; // the plate's rim
    }
    if (!target.ProjectOntoPatch(Outside, 0, p, 2.0 * s, q))
    {
      ++failed;
      continue;
    }
    offFace.push_back((std::abs(q[2]) - 0.5 * s) / s);
  }
  const Spread d = SpreadOf(offFace);
  std::cout << "plate: " << d.Count << " points, " << failed << " not projected, off the faces"
            << " mean " << d.Mean << " max " << d.MaxAbs << " voxel\n";
  EXPECT_GT(d.Count, 1000u);
  EXPECT_EQ(failed, 0u);
  EXPECT_LE(d.MaxAbs, 0.5);
  // Every centre keeps its label: Outside - plate is negative at the plate's centres and
  // positive at the centres next to them.
  Vec3 gradient;
  for (double x : { -50.0, 0.0, 30.0 })
  {
    EXPECT_LT(target.PatchLevel(Outside, 0, { x, 0.3 * x, 0.0 }, gradient), 0.0);
    EXPECT_GT(target.PatchLevel(Outside, 0, { x, 0.3 * x, s }, gradient), 0.0);
  }
  // Away from any surface nothing is found within the radius.
  const LabelGrid sphere = MakeVolume("sphere", 40);
  const SmoothLabelSurface round(sphere, 1.0);
  Vec3 q;
  EXPECT_FALSE(round.ProjectOntoPatch(Outside, 0, { 0, 0, 0 }, 10.0, q));
  EXPECT_FALSE(round.ProjectOntoPatch(Outside, 0, { 80.0, 0, 0 }, 5.0, q)); // 20 mm inside
  EXPECT_TRUE(round.ProjectOntoPatch(Outside, 0, { 98.0, 0, 0 }, 5.0, q));
  EXPECT_NEAR(std::hypot(q[0], q[1], q[2]), 100.0, 0.5 * sphere.Geometry.Spacing[0]);
}

TEST(SubVoxelSurface, JunctionCurveOfThreeMaterials)
{
  // Two half balls (x < 0: label 1, x >= 0: label 2) in the background: their three
  // materials meet on the circle x = 0, y^2 + z^2 = 100^2 (up to the voxel placement of the
  // plane: the plane between the centres at x = -s/2 and x = +s/2 is exactly x = 0).
  LabelGrid grid;
  const int n = 60;
  const double s = 220.0 / n;
  grid.Geometry.Dims = { n, n, n };
  grid.Geometry.Spacing = { s, s, s };
  grid.Geometry.Origin = { -0.5 * (n - 1) * s, -0.5 * (n - 1) * s, -0.5 * (n - 1) * s };
  std::vector<int> raw(grid.Geometry.NumberOfVoxels(), 0);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
      {
        const Vec3 w = grid.Geometry.ToWorld(grid.Geometry.Centre(i, j, k));
        if (w[0] * w[0] + w[1] * w[1] + w[2] * w[2] <= 100.0 * 100.0)
        {
          raw[grid.Geometry.Index(i, j, k)] = w[0] < 0 ? 1 : 2;
        }
      }
  grid.SetFromLabels(raw.data(), 0);
  const SmoothLabelSurface target(grid, 1.0);
  std::vector<double> offCircle;
  for (int step = 0; step < 64; ++step)
  {
    const double angle = step * 2 * M_PI / 64;
    // Start a voxel off the circle, in x and radially.
    const Vec3 p{
      0.6 * s, (100.0 - 0.7 * s) * std::cos(angle), (100.0 - 0.7 * s) * std::sin(angle)
    };
    Vec3 q;
    ASSERT_TRUE(target.ProjectOntoCurve({ Outside, 0, 1 }, p, 2.5 * s, q)) << angle;
    offCircle.push_back(std::hypot(q[0], std::hypot(q[1], q[2]) - 100.0) / s);
  }
  const Spread d = SpreadOf(offCircle);
  std::cout << "junction circle: mean distance " << d.Mean << " max " << d.MaxAbs << " voxel\n";
  EXPECT_LE(d.Mean, 0.25);
  EXPECT_LE(d.MaxAbs, 0.5);
}

TEST(SubVoxelSurface, SkullGreyValuesGiveTheTrilinearIsoSurface)
{
  GridGeometry g;
  std::vector<float> values;
  if (!ReadFloatInr(VOXELTET_SKULL_INR, g, values))
  {
    GTEST_SKIP() << "skull_2.9.inr (CGAL demo data) not found";
  }
  LabelGrid labels;
  labels.Geometry = g;
  std::vector<int> binary(values.size());
  for (std::size_t p = 0; p < values.size(); ++p)
  {
    binary[p] = values[p] >= 2.9f ? 1 : 0; // UseIsoValue's thresholding
  }
  labels.SetFromLabels(binary.data(), 0);
  const GreyIsoSurface target(g, values, 2.9);
  const double voxel = std::min({ g.Spacing[0], g.Spacing[1], g.Spacing[2] });
  std::size_t failed = 0, total = 0;
  std::vector<double> distances;
  for (const Vec3& p : StaircasePoints(labels, Outside, 0, 3000))
  {
    Vec3 q;
    ++total;
    if (!target.ProjectOntoPatch(Outside, 0, p, 2.0 * voxel, q))
    {
      ++failed;
      continue;
    }
    // First-order distance to {value = iso}: |g - iso| / |grad g|.
    Vec3 gradient;
    const double level = target.PatchLevel(Outside, 0, q, gradient);
    distances.push_back(
      std::abs(level) / std::hypot(gradient[0], gradient[1], gradient[2]) / voxel);
  }
  const Spread s = SpreadOf(distances);
  std::cout << "skull: " << total << " staircase points, " << failed << " not projected, distance"
            << " to the iso-surface max " << s.MaxAbs << " voxel\n";
  EXPECT_GT(total, 1000u);
  EXPECT_LE(failed, total / 50);
  EXPECT_LE(s.MaxAbs, 0.25);
}

namespace
{
/// The smoothed indicators themselves (SmoothLabelSurface::Evaluate is protected).
class ProbeSurface : public SmoothLabelSurface
{
public:
  using SmoothLabelSurface::CentreNeedsNoRaise;
  using SmoothLabelSurface::Evaluate;
  using SmoothLabelSurface::SmoothLabelSurface;
};

/// SmoothLabelSurface::Evaluate written out voxel by voxel: each voxel of the stencil
/// (+-3.5 sigma + 1/2 voxel) adds its Gaussian mass (products of cdf differences) and their
/// derivatives; a patch's first value gets the curvature shift of SmoothLabelSurface.h.
void EvaluateByVoxel(const LabelGrid& grid,
  double sigma,
  const std::vector<std::int32_t>& m,
  const Vec3& x,
  std::vector<double>& values,
  std::vector<Vec3>& gradients)
{
  const int count = static_cast<int>(m.size());
  values.assign(count, 0.0);
  gradients.assign(count, Vec3{ 0, 0, 0 });
  std::array<std::vector<double>, 3> w, d, d2;
  std::array<int, 3> first{};
  for (int a = 0; a < 3; ++a)
  {
    const double u = x[a] / grid.Geometry.Spacing[a], s = sigma / grid.Geometry.Spacing[a];
    first[a] = static_cast<int>(std::floor(u - 3.5 * s - 0.5));
    const int last = static_cast<int>(std::ceil(u + 3.5 * s + 0.5));
    for (int i = first[a]; i <= last; ++i)
    {
      const double t0 = (u - (i - 0.5)) / s, t1 = (u - (i + 0.5)) / s;
      const double p0 = std::exp(-0.5 * t0 * t0) / std::sqrt(2 * M_PI);
      const double p1 = std::exp(-0.5 * t1 * t1) / std::sqrt(2 * M_PI);
      w[a].push_back(0.5 * std::erfc(-t0 / std::sqrt(2.0)) - 0.5 * std::erfc(-t1 / std::sqrt(2.0)));
      d[a].push_back((p0 - p1) / sigma);
      d2[a].push_back((t1 * p1 - t0 * p0) / (sigma * sigma));
    }
  }
  double h[6] = { 0, 0, 0, 0, 0, 0 };
  for (std::size_t k = 0; k < w[2].size(); ++k)
    for (std::size_t j = 0; j < w[1].size(); ++j)
      for (std::size_t i = 0; i < w[0].size(); ++i)
      {
        const int vi = first[0] + int(i), vj = first[1] + int(j), vk = first[2] + int(k);
        const auto& dims = grid.Geometry.Dims;
        const bool in =
          vi >= 0 && vj >= 0 && vk >= 0 && vi < dims[0] && vj < dims[1] && vk < dims[2];
        const std::int32_t label = in ? grid.Material[grid.Geometry.Index(vi, vj, vk)] : Outside;
        const auto q = std::find(m.begin(), m.end(), label) - m.begin();
        if (q == count)
          continue;
        values[q] += w[0][i] * w[1][j] * w[2][k];
        gradients[q][0] += d[0][i] * w[1][j] * w[2][k];
        gradients[q][1] += w[0][i] * d[1][j] * w[2][k];
        gradients[q][2] += w[0][i] * w[1][j] * d[2][k];
        const double sign = q == 0 ? 1.0 : -1.0;
        h[0] += sign * d2[0][i] * w[1][j] * w[2][k];
        h[1] += sign * w[0][i] * d2[1][j] * w[2][k];
        h[2] += sign * w[0][i] * w[1][j] * d2[2][k];
        h[3] += sign * d[0][i] * d[1][j] * w[2][k];
        h[4] += sign * d[0][i] * w[1][j] * d[2][k];
        h[5] += sign * w[0][i] * d[1][j] * d[2][k];
      }
  if (count != 2)
    return;
  const Vec3 g{ gradients[0][0] - gradients[1][0],
    gradients[0][1] - gradients[1][1],
    gradients[0][2] - gradients[1][2] };
  const double g2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2], norm = std::sqrt(g2);
  if (!(g2 > 1e-24))
    return;
  const double gHg = h[0] * g[0] * g[0] + h[1] * g[1] * g[1] + h[2] * g[2] * g[2] +
                     2 * (h[3] * g[0] * g[1] + h[4] * g[0] * g[2] + h[5] * g[1] * g[2]);
  const double curvature = -((h[0] + h[1] + h[2]) / norm - gHg / (g2 * norm));
  const double cap = SmoothLabelSurface::DeblurCap * sigma;
  values[0] += std::clamp(0.5 * sigma * sigma * curvature, -cap, cap) * norm;
}
} // namespace

TEST(SubVoxelSurface, RunSumsEqualTheVoxelByVoxelSums)
{
  // Evaluate sums a run of equal labels along x as the difference of the cdf at its two ends:
  // the same sums as voxel by voxel, up to rounding. Random blocks of three materials and
  // background on an anisotropic grid; points inside, near the sides and beyond the grid, and
  // voxel centres.
  LabelGrid grid;
  grid.Geometry.Dims = { 14, 11, 9 };
  grid.Geometry.Spacing = { 1.0, 1.3, 0.8 };
  grid.LabelValues = { 1, 2, 3 };
  grid.Material.resize(grid.Geometry.NumberOfVoxels());
  std::uint64_t seed = 12345;
  auto random = [&seed]()
  {
    seed = seed * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(seed >> 11) / 9007199254740992.0;
  };
  for (std::size_t v = 0; v < grid.Material.size(); ++v)
  {
    // Runs along x of random length: mostly the previous voxel's label.
    grid.Material[v] =
      v > 0 && random() < 0.7 ? grid.Material[v - 1] : static_cast<std::int32_t>(random() * 4) - 1;
  }
  const std::vector<std::vector<std::int32_t>> sets{
    { 0 }, { Outside, 0 }, { 0, 1 }, { 1, 2 }, { Outside, 0, 1 }, { 0, 1, 2 }
  };
  for (double sigma : { 0.6, 1.0, 2.5 })
  {
    const ProbeSurface surface(grid, sigma, false); // the one global scale
    for (int trial = 0; trial < 260; ++trial)
    {
      // The last 60 at voxel centres, whose axis weights come from a table (Centre).
      const Vec3 x =
        trial < 200
          ? Vec3{ (random() * 18 - 2) * 1.0, (random() * 15 - 2) * 1.3, (random() * 13 - 2) * 0.8 }
          : grid.Geometry.Centre(static_cast<int>(random() * 16) - 1,
              static_cast<int>(random() * 13) - 1,
              static_cast<int>(random() * 11) - 1);
      for (const auto& m : sets)
      {
        std::vector<double> expected, values(m.size());
        std::vector<Vec3> expectedGradients, gradients(m.size());
        EvaluateByVoxel(grid, surface.Sigma(), m, x, expected, expectedGradients);
        surface.Evaluate(m.data(), static_cast<int>(m.size()), x, values.data(), gradients.data());
        for (std::size_t q = 0; q < m.size(); ++q)
        {
          EXPECT_NEAR(values[q], expected[q], 1e-12);
          for (int a = 0; a < 3; ++a)
            EXPECT_NEAR(gradients[q][a], expectedGradients[q][a], 1e-11);
        }
      }
    }
  }
}

TEST(SubVoxelSurface, CentresWithoutRaiseNeedNone)
{
  // CentreNeedsNoRaise skips the centre correction (ImplicitSurface::Corrected) where a block
  // of voxels around a centre proves it needless: there, for every set of materials holding
  // the centre's label, the uncorrected functions (deblurred, for a patch) already put that
  // label ahead of the others by CentreMargin. Blocky random labels (runs along x, layers
  // copied along y and z) give many such centres near others.
  LabelGrid grid;
  grid.Geometry.Dims = { 24, 20, 18 };
  grid.Geometry.Spacing = { 1.0, 1.0, 1.0 };
  grid.LabelValues = { 1, 2, 3 };
  grid.Material.resize(grid.Geometry.NumberOfVoxels());
  std::uint64_t seed = 777;
  auto random = [&seed]()
  {
    seed = seed * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(seed >> 11) / 9007199254740992.0;
  };
  const auto& d = grid.Geometry.Dims;
  for (int k = 0; k < d[2]; ++k)
    for (int j = 0; j < d[1]; ++j)
      for (int i = 0; i < d[0]; ++i)
      {
        const std::size_t v = grid.Geometry.Index(i, j, k);
        const bool copy = (j > 0 && random() < 0.85) || (k > 0 && random() < 0.85);
        grid.Material[v] =
          copy ? grid.Material[grid.Geometry.Index(i, j > 0 ? j - 1 : j, j > 0 ? k : k - 1)]
          : i > 0 && random() < 0.8 ? grid.Material[v - 1]
                                    : static_cast<std::int32_t>(random() * 4) - 1;
      }
  const std::vector<std::vector<std::int32_t>> sets{
    { Outside, 0 }, { 0, 1 }, { 1, 2 }, { Outside, 2 }, { Outside, 0, 1 }, { 0, 1, 2 }
  };
  std::size_t skipped = 0, checked = 0;
  for (double sigma : { 0.5, 1.0 })
  {
    const ProbeSurface surface(grid, sigma);
    for (int k = -1; k <= d[2]; ++k)
      for (int j = -1; j <= d[1]; ++j)
        for (int i = -1; i <= d[0]; ++i)
        {
          const std::int32_t label = MaterialAt(grid, i, j, k);
          if (!surface.CentreNeedsNoRaise(i, j, k, label))
          {
            continue;
          }
          ++skipped;
          for (const auto& m : sets)
          {
            const auto own = std::find(m.begin(), m.end(), label) - m.begin();
            if (own == static_cast<long>(m.size()))
            {
              continue;
            }
            std::vector<double> values(m.size());
            std::vector<Vec3> gradients(m.size());
            surface.Evaluate(m.data(),
              static_cast<int>(m.size()),
              grid.Geometry.Centre(i, j, k),
              values.data(),
              gradients.data());
            for (std::size_t q = 0; q < m.size(); ++q)
            {
              ++checked;
              if (static_cast<long>(q) != own)
              {
                EXPECT_GE(values[own] - values[q], ImplicitSurface::CentreMargin);
              }
            }
          }
        }
  }
  std::cout << skipped << " centres need no raise, " << checked << " values checked\n";
  EXPECT_GT(skipped, 1000u);
  // A larger sigma: no block of at most 7^3 voxels holds the mass the proof needs.
  const ProbeSurface wide(grid, 2.5);
  EXPECT_FALSE(wide.CentreNeedsNoRaise(-5, -5, -5, Outside));
}

namespace
{
/// 20^3 voxels of 1 mm: label 0 below a layer of label 1 `thickness` voxels thick (z from 8)
/// and label 2 above it; rod: instead a rod of label 1, 2 x 2 voxels, along x inside label 0.
LabelGrid ThinLayer(int thickness, bool rod)
{
  LabelGrid grid;
  grid.Geometry.Dims = { 20, 20, 20 };
  grid.LabelValues = { 1, 2, 3 };
  grid.Material.resize(grid.Geometry.NumberOfVoxels());
  for (int k = 0; k < 20; ++k)
    for (int j = 0; j < 20; ++j)
      for (int i = 0; i < 20; ++i)
        grid.Material[grid.Geometry.Index(i, j, k)] =
          rod ? (j >= 9 && j <= 10 && k >= 9 && k <= 10 ? 1 : 0)
              : (k < 8                ? 0
                  : k < 8 + thickness ? 1
                                      : 2);
  return grid;
}

/// The largest distance (voxels) from the faces between label 1 and its neighbours, away from
/// the grid's sides, to their projections onto the target; rod: the face centres only (the
/// target rounds the rod's edges). failed: the faces not projected.
double LargestOffFace(const LabelGrid& grid,
  const SmoothLabelSurface& target,
  bool rod,
  int& failed)
{
  double largest = 0;
  failed = 0;
  for (std::int32_t other : { 0, 2 })
  {
    const std::vector<Vec3> points = StaircasePoints(grid, 1, other);
    for (std::size_t n = 0; n < points.size(); n += rod ? 2 : 1)
    {
      const Vec3& p = points[n];
      if (std::min({ p[0], p[1], p[2] }) < 4 || std::max({ p[0], p[1], p[2] }) > 15)
      {
        continue;
      }
      Vec3 q;
      if (!target.ProjectOntoPatch(1, other, p, 2.0, q))
      {
        ++failed;
        continue;
      }
      largest = std::max(largest, std::hypot(q[0] - p[0], q[1] - p[1], q[2] - p[2]));
    }
  }
  return largest;
}
} // namespace

TEST(SubVoxelSurface, ThinLayersKeepTheirThickness)
{
  // A Gaussian of one voxel pulls the faces of a layer one voxel thick to 0.19 voxel from its
  // centres (so the mesh's chords leave them out: JHU's tracts, 1-3 voxels, section 5.1); the
  // thickness-adaptive scale smooths such a label less, so that its target stays on the voxel
  // faces of flat thin layers (within a quarter voxel), while a label thick along its normal
  // keeps the full scale (no centre of the spheres and tori lowered). Measured with the one
  // global scale: the layer of 1 voxel 0.31 voxel off its faces, the rod of 2 x 2 voxels 0.35
  // (adaptive: 0.015 and 0.11).
  for (const auto& [thickness, rod] :
    std::vector<std::pair<int, bool>>{ { 1, false }, { 2, false }, { 3, false }, { 2, true } })
  {
    SCOPED_TRACE((rod ? "rod " : "layer ") + std::to_string(thickness));
    const LabelGrid grid = ThinLayer(thickness, rod);
    const SmoothLabelSurface adaptive(grid, 1.0), global(grid, 1.0, false);
    int failed = 0, failedGlobal = 0;
    const double off = LargestOffFace(grid, adaptive, rod, failed);
    const double offGlobal = LargestOffFace(grid, global, rod, failedGlobal);
    std::cout << (rod ? "rod " : "layer ") << thickness << ": off the faces " << off
              << " voxel (global scale " << offGlobal << "), " << adaptive.NumberOfLoweredCentres()
              << " centres lowered, not projected " << failed << " / " << failedGlobal << "\n";
    EXPECT_EQ(failed, 0);
    EXPECT_LE(off, 0.25);
    if (thickness == 1 || rod)
    {
      EXPECT_GT(offGlobal, 0.25); // what the adaptive scale mends
    }
    // Every centre keeps its label against each neighbour.
    Vec3 gradient;
    for (int k = 4; k < 16; ++k)
    {
      const std::int32_t label = MaterialAt(grid, 10, 10, k);
      for (std::int32_t other : { 0, 1, 2 })
      {
        if (other != label)
        {
          EXPECT_GT(adaptive.PatchLevel(label, other, { 10, 10, double(k) }, gradient), 0.0);
        }
      }
    }
  }
  for (const char* name : { "sphere", "torus" })
    for (int n : { 50, 100 })
    {
      const LabelGrid shape = MakeVolume(name, n);
      EXPECT_EQ(SmoothLabelSurface(shape, 1.0).NumberOfLoweredCentres(), 0u) << name << " " << n;
    }
}
