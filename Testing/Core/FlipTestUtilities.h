// Checks shared by the Flips tests: per-material volumes (exact, in rational arithmetic on the
// double coordinates, and in floating point), surface areas and the surface faces (domain boundary
// and interfaces) of a mesh.
#pragma once

#include "Common/TetMesh.h"
#include "Common/TetQuality.h"
#include "Common/Vec3.h"
#include "Flips/TetTopology.h"

#include <CGAL/Exact_rational.h>

#include <algorithm>
#include <array>
#include <map>
#include <tuple>
#include <vector>

namespace fliptest
{
using Rational = CGAL::Exact_rational;

/// Six times the volume of each material, exactly.
inline std::map<int, Rational> ExactVolumes(const voxeltet::TetMesh& mesh)
{
  std::map<int, Rational> volume;
  for (std::size_t t = 0; t < mesh.Tets.size(); ++t)
  {
    const auto& v = mesh.Tets[t];
    Rational m[3][3];
    for (int r = 0; r < 3; ++r)
    {
      for (int k = 0; k < 3; ++k)
      {
        m[r][k] = Rational(mesh.Points[v[r + 1]][k]) - Rational(mesh.Points[v[0]][k]);
      }
    }
    const Rational det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                         m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                         m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    volume[mesh.Material.empty() ? 0 : mesh.Material[t]] += det;
  }
  return volume;
}

/// The volume of each material (floating point).
inline std::map<int, double> Volumes(const voxeltet::TetMesh& mesh)
{
  std::map<int, double> volume;
  for (std::size_t t = 0; t < mesh.Tets.size(); ++t)
  {
    const auto& T = mesh.Tets[t];
    const auto& P = mesh.Points;
    volume[mesh.Material.empty() ? 0 : mesh.Material[t]] +=
      voxeltet::SignedVolume(P[T[0]], P[T[1]], P[T[2]], P[T[3]]);
  }
  return volume;
}

/// The area of every surface: per pair of materials (lower first; the domain outside is -1).
inline std::map<std::pair<int, int>, double> InterfaceAreas(const voxeltet::TetMesh& mesh)
{
  const voxeltet::TetTopology topo(mesh);
  std::map<std::pair<int, int>, double> area;
  for (int t = 0; t < topo.NumberOfSlots(); ++t)
  {
    for (int f = 0; f < 4; ++f)
    {
      const int n = topo.Neighbor(t, f);
      const int m = topo.Material(t), o = n < 0 ? -1 : topo.Material(n);
      if (o < m) // each interface face once (from its higher side), each boundary face once
      {
        const auto& v = topo.Tet(t);
        const voxeltet::Vec3& p = topo.Point(v[voxeltet::TetFaces[f][0]]);
        area[{ o, m }] += 0.5 * voxeltet::Norm(voxeltet::Cross(
                                  voxeltet::Sub(topo.Point(v[voxeltet::TetFaces[f][1]]), p),
                                  voxeltet::Sub(topo.Point(v[voxeltet::TetFaces[f][2]]), p)));
      }
    }
  }
  return area;
}

/// Surface faces as (sorted vertices, inner material, outer material or -1), sorted.
using SurfaceFace = std::tuple<std::array<int, 3>, int, int>;
inline std::vector<SurfaceFace> SurfaceFaces(const voxeltet::TetMesh& mesh)
{
  voxeltet::TetTopology topo(mesh);
  std::vector<SurfaceFace> faces;
  for (int t = 0; t < topo.NumberOfSlots(); ++t)
  {
    for (int f = 0; f < 4; ++f)
    {
      if (topo.IsSurfaceFace(t, f))
      {
        std::array<int, 3> key;
        bool even;
        const auto& v = topo.Tet(t);
        voxeltet::OrientedFaceKey(v[voxeltet::TetFaces[f][0]],
          v[voxeltet::TetFaces[f][1]],
          v[voxeltet::TetFaces[f][2]],
          key,
          even);
        const int n = topo.Neighbor(t, f);
        faces.emplace_back(key, topo.Material(t), n < 0 ? -1 : topo.Material(n));
      }
    }
  }
  std::sort(faces.begin(), faces.end());
  return faces;
}
} // namespace fliptest
