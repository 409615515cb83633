// The synthetic volumes of SyntheticVolumes.h: each a predicate on world points (Cube, Ball, ...)
// sampled at the voxel centres (Sample); MakeVolume picks one by name, MakeRandomBlobs draws
// the fuzz volumes.
#include "Common/SyntheticVolumes.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <stdexcept>

namespace voxeltet
{
namespace
{
using Implicit = std::function<long long(double x, double y, double z)>;

double Sq(double x)
{
  return x * x;
}

// Samples f at the voxel centres of a grid centred on the origin.
LabelGrid Sample(std::array<int, 3> dims, Vec3 spacing, const Implicit& f)
{
  LabelGrid grid;
  grid.Geometry.Dims = dims;
  grid.Geometry.Spacing = spacing;
  for (int a = 0; a < 3; ++a)
  {
    grid.Geometry.Origin[a] = -0.5 * (dims[a] - 1) * spacing[a];
  }
  std::vector<long long> labels(grid.Geometry.NumberOfVoxels());
  for (int k = 0; k < dims[2]; ++k)
    for (int j = 0; j < dims[1]; ++j)
      for (int i = 0; i < dims[0]; ++i)
      {
        const Vec3 w = grid.Geometry.ToWorld(grid.Geometry.Centre(i, j, k));
        labels[grid.Geometry.Index(i, j, k)] = f(w[0], w[1], w[2]);
      }
  grid.SetFromLabels(labels.data(), 0);
  return grid;
}

LabelGrid Cube(int n, const Implicit& f)
{
  const double s = 220.0 / n;
  return Sample({ n, n, n }, { s, s, s }, f);
}

long long Ball(double x, double y, double z, double r)
{
  return Sq(x) + Sq(y) + Sq(z) <= r * r ? 1 : 0;
}
} // namespace

std::vector<std::string> SyntheticVolumeNames()
{
  return { "sphere",
    "two-materials",
    "torus",
    "thin-plate",
    "thin-plate-1",
    "border",
    "anisotropic",
    "dumbbell",
    "tail",
    "blobs" };
}

LabelGrid MakeVolume(const std::string& name, int n)
{
  if (n < 4)
  {
    throw std::invalid_argument("volume size must be at least 4 voxels");
  }
  if (name == "sphere")
  {
    return Cube(n, [](double x, double y, double z) { return Ball(x, y, z, 100.0); });
  }
  if (name == "two-materials")
  {
    return Cube(n,
      [](double x, double y, double z)
      {
        const double r2 = Sq(x) + Sq(y) + Sq(z);
        return r2 <= 50.0 * 50.0 ? 1LL : (r2 <= 100.0 * 100.0 ? 2LL : 0LL);
      });
  }
  if (name == "torus")
  {
    return Cube(n,
      [](double x, double y, double z)
      { return Sq(60.0 - std::hypot(x, y)) + Sq(z) <= 28.0 * 28.0 ? 1LL : 0LL; });
  }
  if (name == "thin-plate" || name == "thin-plate-1")
  {
    const double s = 220.0 / n;
    const double half = name == "thin-plate" ? s : 0.5 * s; // 2 or 1 voxel centres in |z| < half
    const bool odd = name == "thin-plate-1";
    const int nz = odd ? (n | 1) : (n & ~1); // parity so the plate is centred on voxel layers
    return Sample({ n, n, nz },
      { s, s, s },
      [half](double x, double y, double z)
      { return std::abs(x) <= 75.0 && std::abs(y) <= 75.0 && std::abs(z) < half ? 1LL : 0LL; });
  }
  if (name == "border")
  {
    const double s = 220.0 / n;
    return Sample({ n, n, n },
      { s, s, s },
      [s, n](double x, double y, double z) { return Ball(x + 0.5 * (n - 1) * s, y, z, 100.0); });
  }
  if (name == "anisotropic")
  {
    const double s = 220.0 / n;
    const int nz = std::max(4, static_cast<int>(std::lround(n / 2.5)));
    return Sample({ n, n, nz },
      { s, s, 220.0 / nz },
      [](double x, double y, double z) { return Ball(x, y, z, 100.0); });
  }
  if (name == "dumbbell")
  {
    return Cube(n,
      [](double x, double y, double z)
      {
        const bool balls = Ball(x - 55.0, y, z, 50.0) || Ball(x + 55.0, y, z, 50.0);
        const bool rod = std::abs(x) <= 55.0 && Sq(y) + Sq(z) <= 10.0 * 10.0;
        return balls || rod ? 1LL : 0LL;
      });
  }
  if (name == "tail")
  {
    return Cube(n,
      [](double x, double y, double z)
      {
        const double t = std::clamp(x, 0.0, 95.0); // the rod's axis point nearest (x, y, z)
        const bool rod = Sq(x - t) + Sq(y) + Sq(z) <= 5.0 * 5.0;
        return Ball(x + 40.0, y, z, 50.0) || rod ? 1LL : 0LL;
      });
  }
  if (name == "blobs")
  {
    return MakeRandomBlobs(n, 4, 1);
  }
  throw std::invalid_argument("unknown synthetic volume '" + name + "'");
}

LabelGrid MakeRandomBlobs(int n, int numberOfLabels, std::uint32_t seed)
{
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> centre(-60.0, 60.0), radius(25.0, 55.0);
  std::uniform_int_distribution<int> label(1, std::max(1, numberOfLabels));
  struct Blob
  {
    double X, Y, Z, R;
    long long Label;
  };
  std::vector<Blob> blobs;
  const int count = 2 + static_cast<int>(rng() % 4);
  for (int b = 0; b < count; ++b)
  {
    const double x = centre(rng), y = centre(rng), z = centre(rng), r = radius(rng);
    blobs.push_back({ x, y, z, r, static_cast<long long>(label(rng)) });
  }
  return Cube(n,
    [&blobs](double x, double y, double z)
    {
      long long result = 0; // later blobs paint over earlier ones
      for (const Blob& b : blobs)
      {
        if (Sq(x - b.X) + Sq(y - b.Y) + Sq(z - b.Z) <= b.R * b.R)
        {
          result = b.Label;
        }
      }
      return result;
    });
}

std::vector<std::int32_t> RawLabels(const LabelGrid& grid)
{
  std::vector<std::int32_t> raw(grid.Material.size());
  for (std::size_t p = 0; p < raw.size(); ++p)
  {
    raw[p] = grid.Material[p] == Outside
               ? 0
               : static_cast<std::int32_t>(grid.LabelValues[grid.Material[p]]);
  }
  return raw;
}
} // namespace voxeltet
