// The distance between a tet mesh's domain boundary and an exact sphere (SphereDistance.h).
#include "SphereDistance.h"

#include "Common/TetQuality.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <cmath>

namespace voxeltet
{
namespace
{
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Triangles = std::vector<K::Triangle_3>;
using Primitive = CGAL::AABB_triangle_primitive<K, Triangles::const_iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

K::Point_3 ToPoint(const Vec3& p)
{
  return { p[0], p[1], p[2] };
}

/// Largest | |p - c| - R | over the boundary triangles, exactly (see the header).
double MeshToSphere(const Triangles& triangles, const Vec3& c, double R)
{
  const K::Point_3 centre = ToPoint(c);
  double worst = 0;
  for (const auto& t : triangles)
  {
    double farthest = 0;
    for (int k = 0; k < 3; ++k)
    {
      farthest = std::max(farthest, std::sqrt(CGAL::squared_distance(t[k], centre)));
    }
    const double nearest = std::sqrt(CGAL::squared_distance(t, centre));
    worst = std::max({ worst, farthest - R, R - nearest });
  }
  return worst;
}

/// Largest distance from Fibonacci points of the sphere to the triangles.
double SphereToMesh(const Triangles& triangles, const Vec3& c, double R, std::size_t samples)
{
  Tree tree(triangles.begin(), triangles.end());
  tree.accelerate_distance_queries();
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  double worst = 0;
  for (std::size_t s = 0; s < samples; ++s)
  {
    const double z = 1.0 - (2.0 * s + 1.0) / static_cast<double>(samples);
    const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = golden * static_cast<double>(s);
    const K::Point_3 q(
      c[0] + R * rho * std::cos(phi), c[1] + R * rho * std::sin(phi), c[2] + R * z);
    worst = std::max(worst, std::sqrt(tree.squared_distance(q)));
  }
  return worst;
}
} // namespace

std::vector<std::array<int, 3>> DomainBoundaryFaces(const TetMesh& mesh)
{
  // Sorted keys with the oriented face alongside: a key seen once is a boundary face.
  struct Face
  {
    std::array<int, 3> Key, Oriented;
  };
  std::vector<Face> faces;
  faces.reserve(4 * mesh.Tets.size());
  for (const auto& t : mesh.Tets)
    for (const auto& f : TetFaces)
    {
      Face face{ { t[f[0]], t[f[1]], t[f[2]] }, { t[f[0]], t[f[1]], t[f[2]] } };
      std::sort(face.Key.begin(), face.Key.end());
      faces.push_back(face);
    }
  std::sort(faces.begin(),
    faces.end(),
    [](const Face& a, const Face& b)
    { return a.Key != b.Key ? a.Key < b.Key : a.Oriented < b.Oriented; });
  std::vector<std::array<int, 3>> boundary;
  for (std::size_t i = 0; i < faces.size();)
  {
    std::size_t j = i + 1;
    while (j < faces.size() && faces[j].Key == faces[i].Key)
    {
      ++j;
    }
    if (j == i + 1)
    {
      boundary.push_back(faces[i].Oriented);
    }
    i = j;
  }
  return boundary;
}

SphereHausdorff HausdorffToSphere(const TetMesh& mesh,
  const Vec3& centre,
  double radius,
  double sampleSpacing)
{
  SphereHausdorff result;
  Triangles triangles;
  for (const auto& f : DomainBoundaryFaces(mesh))
  {
    triangles.emplace_back(
      ToPoint(mesh.Points[f[0]]), ToPoint(mesh.Points[f[1]]), ToPoint(mesh.Points[f[2]]));
  }
  if (triangles.empty() || radius <= 0 || sampleSpacing <= 0)
  {
    return result;
  }
  // One sample per sampleSpacing^2 of sphere area.
  result.SphereSamples = static_cast<std::size_t>(
    std::ceil(4.0 * M_PI * radius * radius / (sampleSpacing * sampleSpacing)));
  result.MeshToSphere = MeshToSphere(triangles, centre, radius);
  result.SphereToMesh = SphereToMesh(triangles, centre, radius, result.SphereSamples);
  result.Hausdorff = std::max(result.MeshToSphere, result.SphereToMesh);
  return result;
}
} // namespace voxeltet
