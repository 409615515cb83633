#include "SurfaceAccuracy.h"

#include "MeshMeasures.h"

#include "Common/Vec3.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <cmath>
#include <memory>

namespace voxeltet
{
namespace
{
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Triangles = std::vector<K::Triangle_3>;
using Primitive = CGAL::AABB_triangle_primitive<K, Triangles::const_iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

/// Unit-sphere Fibonacci points, n of them.
std::vector<Vec3> Fibonacci(std::size_t n)
{
  std::vector<Vec3> points;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (std::size_t s = 0; s < n; ++s)
  {
    const double z = 1.0 - (2.0 * s + 1.0) / static_cast<double>(n);
    const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
    points.push_back({ rho * std::cos(golden * s), rho * std::sin(golden * s), z });
  }
  return points;
}

/// Distance from p to the ellipsoid sum (x_i / a_i)^2 = 1: the closest point is
/// x_i = a_i^2 p_i / (a_i^2 + t) with t the root of sum (a_i p_i / (a_i^2 + t))^2 = 1,
/// found by bisection (t > -min a_i^2); signed by inside/outside.
double EllipsoidDistance(const Vec3& a, const Vec3& p)
{
  auto g = [&](double t)
  {
    double s = 0;
    for (int i = 0; i < 3; ++i)
      s += std::pow(a[i] * p[i] / (a[i] * a[i] + t), 2);
    return s - 1.0;
  };
  const double lowest = -std::min({ a[0] * a[0], a[1] * a[1], a[2] * a[2] });
  double lo = lowest + 1e-12, hi = 1.0;
  while (g(hi) > 0)
    hi *= 2;
  if (g(lo) < 0) // p at the centre plane of the shortest axis: a degenerate root, rare
    lo = lowest;
  for (int k = 0; k < 200; ++k)
  {
    const double mid = 0.5 * (lo + hi);
    (g(mid) > 0 ? lo : hi) = mid;
  }
  const double t = 0.5 * (lo + hi);
  Vec3 x;
  for (int i = 0; i < 3; ++i)
    x[i] = a[i] * a[i] * p[i] / (a[i] * a[i] + t);
  const double d = std::hypot(p[0] - x[0], p[1] - x[1], p[2] - x[2]);
  double inside = 0;
  for (int i = 0; i < 3; ++i)
    inside += p[i] * p[i] / (a[i] * a[i]);
  return inside <= 1 ? -d : d;
}
} // namespace

ExactShape ExactSphere(double r, double spacing)
{
  ExactShape s;
  s.Name = "sphere";
  s.SignedDistance = [r](const Vec3& p) { return std::hypot(p[0], p[1], p[2]) - r; };
  for (const Vec3& u : Fibonacci(static_cast<std::size_t>(4 * M_PI * r * r / (spacing * spacing))))
    s.Samples.push_back({ r * u[0], r * u[1], r * u[2] });
  s.Volume = 4.0 / 3.0 * M_PI * r * r * r;
  return s;
}

ExactShape ExactTorus(double R, double r, double spacing)
{
  ExactShape s;
  s.Name = "torus";
  s.SignedDistance = [R, r](const Vec3& p)
  { return std::hypot(R - std::hypot(p[0], p[1]), p[2]) - r; };
  const int nu = static_cast<int>(std::ceil(2 * M_PI * (R + r) / spacing));
  const int nv = static_cast<int>(std::ceil(2 * M_PI * r / spacing));
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j)
    {
      const double u = 2 * M_PI * i / nu, v = 2 * M_PI * j / nv;
      s.Samples.push_back({ (R + r * std::cos(v)) * std::cos(u),
        (R + r * std::cos(v)) * std::sin(u),
        r * std::sin(v) });
    }
  s.Volume = 2.0 * M_PI * M_PI * R * r * r;
  return s;
}

ExactShape ExactEllipsoid(const Vec3& a, double spacing)
{
  ExactShape s;
  s.Name = "ellipsoid";
  s.SignedDistance = [a](const Vec3& p) { return EllipsoidDistance(a, p); };
  const double largest = std::max({ a[0], a[1], a[2] });
  for (const Vec3& u :
    Fibonacci(static_cast<std::size_t>(4 * M_PI * largest * largest / (spacing * spacing))))
    s.Samples.push_back({ a[0] * u[0], a[1] * u[1], a[2] * u[2] });
  s.Volume = 4.0 / 3.0 * M_PI * a[0] * a[1] * a[2];
  return s;
}

ExactShape ExactTail(double spacing)
{
  const Vec3 centre{ -40, 0, 0 };
  const double R = 50, r = 5, end = 95;
  auto ball = [=](const Vec3& p) { return Distance(p, centre) - R; };
  auto rod = [=](const Vec3& p)
  { return std::hypot(p[0] - std::clamp(p[0], 0.0, end), p[1], p[2]) - r; };
  ExactShape s;
  s.Name = "tail";
  s.SignedDistance = [=](const Vec3& p) { return std::min(ball(p), rod(p)); };
  for (const Vec3& u : Fibonacci(static_cast<std::size_t>(4 * M_PI * R * R / (spacing * spacing))))
  {
    const Vec3 p = Axpy(R, u, centre);
    if (rod(p) >= 0)
      s.Samples.push_back(p);
  }
  const int around = static_cast<int>(std::ceil(2 * M_PI * r / spacing));
  for (int k = 0; k < around; ++k)
  {
    const double phi = 2 * M_PI * k / around;
    for (double x = 0; x <= end; x += spacing)
    {
      const Vec3 p{ x, r * std::cos(phi), r * std::sin(phi) };
      if (ball(p) >= 0)
        s.Samples.push_back(p);
    }
  }
  for (const Vec3& u : Fibonacci(static_cast<std::size_t>(4 * M_PI * r * r / (spacing * spacing))))
    if (u[0] > 0)
      s.Samples.push_back(Axpy(r, u, Vec3{ end, 0, 0 }));
  // The rod's part inside the ball: at x its disc of radius r meets the ball's of radius
  // sqrt(R^2 - (x + 40)^2), concentric (midpoint rule over x in [0, 10]).
  double overlap = 0;
  const int steps = 100000;
  for (int i = 0; i < steps; ++i)
  {
    const double x = 10.0 * (i + 0.5) / steps, rho2 = R * R - (x + 40) * (x + 40);
    overlap += M_PI * std::clamp(rho2, 0.0, r * r) * 10.0 / steps;
  }
  s.Volume =
    4.0 / 3.0 * M_PI * R * R * R + M_PI * r * r * end + 2.0 / 3.0 * M_PI * r * r * r - overlap;
  return s;
}

ExactShape ExactTriangulated(const std::string& name,
  const std::vector<Vec3>& points,
  const std::vector<std::array<int, 3>>& triangles,
  const std::function<bool(const Vec3&)>& inside,
  double spacing)
{
  ExactShape s;
  s.Name = name;
  auto mesh = std::make_shared<Triangles>();
  double volume = 0;
  s.Samples = points;
  for (const auto& t : triangles)
  {
    const Vec3 &a = points[t[0]], &b = points[t[1]], &c = points[t[2]];
    mesh->emplace_back(
      K::Point_3(a[0], a[1], a[2]), K::Point_3(b[0], b[1], b[2]), K::Point_3(c[0], c[1], c[2]));
    volume += (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
                a[2] * (b[0] * c[1] - b[1] * c[0])) /
              6.0;
    for (int e = 0; e < 3; ++e) // each edge twice (both triangles): cheap, harmless for a max
    {
      const Vec3 &p = points[t[e]], &q = points[t[(e + 1) % 3]];
      const int n =
        static_cast<int>(std::ceil(std::hypot(q[0] - p[0], q[1] - p[1], q[2] - p[2]) / spacing));
      for (int k = 1; k < n; ++k)
      {
        const double u = static_cast<double>(k) / n;
        s.Samples.push_back(
          { p[0] + u * (q[0] - p[0]), p[1] + u * (q[1] - p[1]), p[2] + u * (q[2] - p[2]) });
      }
    }
    s.Samples.push_back(
      { (a[0] + b[0] + c[0]) / 3, (a[1] + b[1] + c[1]) / 3, (a[2] + b[2] + c[2]) / 3 });
  }
  s.Volume = std::abs(volume);
  auto tree = std::make_shared<Tree>(mesh->begin(), mesh->end());
  tree->accelerate_distance_queries();
  s.SignedDistance = [mesh, tree, inside](const Vec3& p)
  {
    const double d = std::sqrt(tree->squared_distance(K::Point_3(p[0], p[1], p[2])));
    return inside(p) ? -d : d;
  };
  return s;
}

SurfaceAccuracy MeasureSurfaceAccuracy(const TetMesh& mesh, const ExactShape& shape, double spacing)
{
  SurfaceAccuracy r;
  Triangles triangles;
  double area = 0, sum2 = 0, sum = 0;
  for (const auto& f : DomainBoundaryFaces(mesh))
  {
    const Vec3 &a = mesh.Points[f[0]], &b = mesh.Points[f[1]], &c = mesh.Points[f[2]];
    triangles.emplace_back(
      K::Point_3(a[0], a[1], a[2]), K::Point_3(b[0], b[1], b[2]), K::Point_3(c[0], c[1], c[2]));
    const double l = std::max({ std::hypot(b[0] - a[0], b[1] - a[1], b[2] - a[2]),
      std::hypot(c[0] - b[0], c[1] - b[1], c[2] - b[2]),
      std::hypot(a[0] - c[0], a[1] - c[1], a[2] - c[2]) });
    const int n = std::max(1, static_cast<int>(std::ceil(l / spacing)));
    const double triangleArea = std::sqrt(triangles.back().squared_area());
    // Barycentric grid of n subdivisions: the vertices for the maximum, the sub-triangle
    // centroids (equal areas) for the mean and the RMS.
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j)
      {
        const double u = static_cast<double>(i) / n, v = static_cast<double>(j) / n;
        const Vec3 p{ a[0] + u * (b[0] - a[0]) + v * (c[0] - a[0]),
          a[1] + u * (b[1] - a[1]) + v * (c[1] - a[1]),
          a[2] + u * (b[2] - a[2]) + v * (c[2] - a[2]) };
        const double off = std::abs(shape.SignedDistance(p));
        if (off > r.MeshToSurface)
        {
          r.MeshToSurface = off;
          r.Worst = p;
        }
        // Sub-triangle centroids: "up" ones for i + j <= n - 1, "down" ones for i + j <= n - 2.
        for (int down = 0; down < 2; ++down)
        {
          if (i + j > n - 1 - down)
            continue;
          const double cu = (3 * i + 1 + down) / (3.0 * n), cv = (3 * j + 1 + down) / (3.0 * n);
          const Vec3 q{ a[0] + cu * (b[0] - a[0]) + cv * (c[0] - a[0]),
            a[1] + cu * (b[1] - a[1]) + cv * (c[1] - a[1]),
            a[2] + cu * (b[2] - a[2]) + cv * (c[2] - a[2]) };
          const double d = shape.SignedDistance(q), w = triangleArea / (n * n);
          sum += w * d;
          sum2 += w * d * d;
          area += w;
        }
      }
  }
  if (triangles.empty())
    return r;
  r.MeanSigned = sum / area;
  r.Rms = std::sqrt(sum2 / area);
  Tree tree(triangles.begin(), triangles.end());
  tree.accelerate_distance_queries();
  Vec3 farthest{ 0, 0, 0 };
  for (const Vec3& s : shape.Samples)
  {
    const double off = std::sqrt(tree.squared_distance(K::Point_3(s[0], s[1], s[2])));
    if (off > r.SurfaceToMesh)
    {
      r.SurfaceToMesh = off;
      farthest = s;
    }
  }
  r.Hausdorff = std::max(r.MeshToSurface, r.SurfaceToMesh);
  if (r.SurfaceToMesh > r.MeshToSurface)
  {
    r.Worst = farthest;
    r.WorstOnMesh = false;
  }
  int materials = 1;
  for (const auto m : mesh.Material)
    materials = std::max(materials, static_cast<int>(m) + 1);
  double volume = 0;
  for (double v : MaterialVolumes(mesh, materials))
    volume += v;
  r.VolumeErrorPercent = 100.0 * (volume - shape.Volume) / shape.Volume;
  return r;
}
} // namespace voxeltet
