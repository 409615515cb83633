#include "CTLikeVolume.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace voxeltet
{
namespace
{
constexpr int Nx = 400, Ny = 400, Nz = 160;
constexpr double Sx = 0.7, Sy = 0.7, Sz = 2.0; // mm
constexpr double Cx = 0.5 * (Nx - 1) * Sx;     // the body's axis (mm)
constexpr double Cy = 0.5 * (Ny - 1) * Sy;
constexpr int BodyK0 = 8, BodyK1 = 152;                    // body slices [BodyK0, BodyK1)
constexpr int WallK0 = 20, WallK1 = 140;                   // wall slices
constexpr double WallDepth0 = 6 * Sx, WallDepth1 = 8 * Sx; // 2 voxels, radially in-plane
constexpr std::uint8_t Body = 1, Organ = 2, Vessel = 3, Wall = 4;

/// Uniform in [lo, hi) from the raw mt19937 output (the standard fixes it; the distributions
/// of <random> are implementation-defined, so they are not used).
struct Uniform
{
  std::mt19937 Engine;
  explicit Uniform(std::uint32_t seed)
    : Engine(seed)
  {
  }
  double operator()(double lo, double hi) { return lo + (hi - lo) * (Engine() / 4294967296.0); }
};

struct Point
{
  double X, Y, Z;
};

struct Tube
{
  std::vector<Point> Path; // polyline (mm)
  double Radius;           // mm
};

/// The body's outline: an ellipse whose semi-axes vary slowly along z, with three small
/// angular harmonics that drift with z.
struct BodyShape
{
  double A0, B0, AmpA, AmpB, PeriodA, PeriodB, PhaseA, PhaseB;
  double Harmonic[3], HarmonicPhase[3], HarmonicDrift[3];

  explicit BodyShape(Uniform& u)
  {
    A0 = 105, B0 = 77; // mm: 150 x 110 voxels
    AmpA = u(0.03, 0.06), AmpB = u(0.03, 0.06);
    PeriodA = u(150, 300), PeriodB = u(150, 300);
    PhaseA = u(0, 2 * M_PI), PhaseB = u(0, 2 * M_PI);
    for (int m = 0; m < 3; ++m)
    {
      Harmonic[m] = u(0.01, 0.025);
      HarmonicPhase[m] = u(0, 2 * M_PI);
      HarmonicDrift[m] = u(-0.01, 0.01); // rad per mm
    }
  }
  /// Radius of the outline at angle theta in the slice at height z (mm).
  double Radius(double theta, double z) const
  {
    const double a = A0 * (1 + AmpA * std::sin(2 * M_PI * z / PeriodA + PhaseA));
    const double b = B0 * (1 + AmpB * std::sin(2 * M_PI * z / PeriodB + PhaseB));
    const double c = std::cos(theta), s = std::sin(theta);
    double r = a * b / std::sqrt(b * b * c * c + a * a * s * s);
    double w = 1;
    for (int m = 0; m < 3; ++m)
      w += Harmonic[m] * std::cos((m + 2) * theta + HarmonicPhase[m] + HarmonicDrift[m] * z);
    return r * w;
  }
};

struct OrganShape
{
  Point Centre;
  double Ax, Ay, Az, Lobe, LobePhase;
  explicit OrganShape(Uniform& u)
  {
    Centre = { Cx + u(25, 35), Cy + u(-20, -10), u(150, 170) };
    Ax = u(42, 48), Ay = u(32, 38), Az = u(45, 55);
    Lobe = u(0.06, 0.1), LobePhase = u(0, 2 * M_PI);
  }
  bool Inside(double x, double y, double z) const
  {
    const double dx = (x - Centre.X) / Ax, dy = (y - Centre.Y) / Ay, dz = (z - Centre.Z) / Az;
    const double q = dx * dx + dy * dy + dz * dz;
    if (q >= 1.3 * 1.3)
      return false;
    const double lobe = 1 + Lobe * std::sin(3 * std::atan2(dy, dx) + LobePhase) * (1 - dz * dz);
    return q < lobe * lobe;
  }
};

/// Six trunks along z (the first through the organ) and eight branches from the first into
/// the organ.
std::vector<Tube> MakeVessels(Uniform& u, const BodyShape& body, const OrganShape& organ)
{
  std::vector<Tube> tubes;
  const double z0 = BodyK0 * Sz, z1 = (BodyK1 - 1) * Sz;
  for (int t = 0; t < 6; ++t)
  {
    Tube tube;
    tube.Radius = u(0.7, 1.05);
    double x0, y0;
    if (t == 0)
    {
      x0 = organ.Centre.X, y0 = organ.Centre.Y;
    }
    else
    {
      const double theta = u(0, 2 * M_PI), rho = u(0.2, 0.6) * body.Radius(theta, 0.5 * (z0 + z1));
      x0 = Cx + rho * std::cos(theta), y0 = Cy + rho * std::sin(theta);
    }
    const double ax = u(3, 10), ay = u(3, 10), px = u(80, 200), py = u(80, 200);
    const double fx = u(0, 2 * M_PI), fy = u(0, 2 * M_PI);
    for (double z = z0; z <= z1; z += 1.0)
      tube.Path.push_back({ x0 + ax * std::sin(2 * M_PI * z / px + fx),
        y0 + ay * std::sin(2 * M_PI * z / py + fy),
        z });
    tubes.push_back(std::move(tube));
  }
  const Tube trunk = tubes[0];
  for (int b = 0; b < 8; ++b)
  {
    const double z = organ.Centre.Z + u(-0.6, 0.6) * organ.Az;
    auto from = std::min_element(trunk.Path.begin(),
      trunk.Path.end(),
      [z](const Point& p, const Point& q) { return std::abs(p.Z - z) < std::abs(q.Z - z); });
    Tube tube;
    tube.Radius = u(0.7, 0.9);
    double theta = u(0, 2 * M_PI), slope = u(-0.3, 0.3);
    const double length = u(25, 45), bend = u(-0.02, 0.02); // rad per mm
    Point p = *from;
    for (double s = 0; s <= length; s += 1.0)
    {
      tube.Path.push_back(p);
      p = { p.X + std::cos(theta), p.Y + std::sin(theta), p.Z + slope };
      theta += bend;
    }
    tubes.push_back(std::move(tube));
  }
  return tubes;
}

/// Marks the voxels whose centre lies within the tube's radius of its path, inside the body.
void PaintTube(const Tube& tube, std::vector<std::uint8_t>& labels)
{
  const double r = tube.Radius;
  for (std::size_t s = 0; s + 1 < tube.Path.size(); ++s)
  {
    const Point &p = tube.Path[s], &q = tube.Path[s + 1];
    const double dx = q.X - p.X, dy = q.Y - p.Y, dz = q.Z - p.Z;
    const double length2 = dx * dx + dy * dy + dz * dz;
    const int i0 = std::max(0, static_cast<int>(std::floor((std::min(p.X, q.X) - r) / Sx)));
    const int i1 = std::min(Nx - 1, static_cast<int>(std::ceil((std::max(p.X, q.X) + r) / Sx)));
    const int j0 = std::max(0, static_cast<int>(std::floor((std::min(p.Y, q.Y) - r) / Sy)));
    const int j1 = std::min(Ny - 1, static_cast<int>(std::ceil((std::max(p.Y, q.Y) + r) / Sy)));
    const int k0 = std::max(0, static_cast<int>(std::floor((std::min(p.Z, q.Z) - r) / Sz)));
    const int k1 = std::min(Nz - 1, static_cast<int>(std::ceil((std::max(p.Z, q.Z) + r) / Sz)));
    for (int k = k0; k <= k1; ++k)
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i)
        {
          const double x = i * Sx - p.X, y = j * Sy - p.Y, z = k * Sz - p.Z;
          const double t =
            length2 > 0 ? std::clamp((x * dx + y * dy + z * dz) / length2, 0.0, 1.0) : 0.0;
          const double ex = x - t * dx, ey = y - t * dy, ez = z - t * dz;
          auto& label = labels[(static_cast<std::size_t>(k) * Ny + j) * Nx + i];
          if (label != 0 && ex * ex + ey * ey + ez * ez < r * r)
            label = Vessel;
        }
  }
}
} // namespace

LabelGrid MakeCTLikeVolume(std::uint32_t seed)
{
  Uniform u(seed);
  const BodyShape body(u);
  const OrganShape organ(u);
  const std::vector<Tube> vessels = MakeVessels(u, body, organ);
  // Radius() <= max(A0, B0) (1 + 0.06) (1 + 3 x 0.025).
  const double MaxRadius = std::max(body.A0, body.B0) * 1.06 * 1.075;
  const double back = -0.5 * M_PI; // the wall is open within 0.6 rad of the -y direction
  std::vector<std::uint8_t> labels(static_cast<std::size_t>(Nx) * Ny * Nz, 0);
  for (int k = BodyK0; k < BodyK1; ++k)
  {
    const double z = k * Sz;
    for (int j = 0; j < Ny; ++j)
      for (int i = 0; i < Nx; ++i)
      {
        const double x = i * Sx, y = j * Sy;
        if ((x - Cx) * (x - Cx) + (y - Cy) * (y - Cy) >= MaxRadius * MaxRadius)
          continue; // outside for sure: skips the trigonometry for half the image
        const double theta = std::atan2(y - Cy, x - Cx);
        const double depth = body.Radius(theta, z) - std::hypot(x - Cx, y - Cy);
        if (depth <= 0)
          continue;
        auto& label = labels[(static_cast<std::size_t>(k) * Ny + j) * Nx + i];
        label = Body;
        const double fromBack = std::abs(std::remainder(theta - back, 2 * M_PI));
        if (k >= WallK0 && k < WallK1 && depth >= WallDepth0 && depth < WallDepth1 &&
            fromBack > 0.6)
          label = Wall;
        else if (organ.Inside(x, y, z))
          label = Organ;
      }
  }
  for (const auto& tube : vessels)
    PaintTube(tube, labels);
  LabelGrid grid;
  grid.Geometry.Dims = { Nx, Ny, Nz };
  grid.Geometry.Spacing = { Sx, Sy, Sz };
  grid.SetFromLabels(labels.data(), 0);
  return grid;
}
} // namespace voxeltet
