// Shared by the sub-voxel surface tests (TestSubVoxelSurface, TestSurfaceFitting): exact signed
// distances of the synthetic shapes, the voxel-face staircase of a label grid, and a reader for
// the CGAL demo's INRIMAGE-4 files.
#pragma once

#include "Common/LabelGrid.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

namespace voxeltet
{
namespace surfacetest
{
/// Signed distance (world, positive outside) to an exact surface.
using SignedDistance = std::function<double(const Vec3&)>;

inline SignedDistance Sphere(double r)
{
  return [r](const Vec3& p) { return std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) - r; };
}

/// The torus of SyntheticVolumes: major radius 60 about z, minor radius 28.
inline SignedDistance Torus()
{
  return [](const Vec3& p)
  {
    const double q = 60.0 - std::hypot(p[0], p[1]);
    return std::hypot(q, p[2]) - 28.0;
  };
}

/// The material of voxel (i, j, k), Outside beyond the grid.
inline std::int32_t MaterialAt(const LabelGrid& g, int i, int j, int k)
{
  const auto& d = g.Geometry.Dims;
  if (i < 0 || j < 0 || k < 0 || i >= d[0] || j >= d[1] || k >= d[2])
  {
    return Outside;
  }
  return g.Material[g.Geometry.Index(i, j, k)];
}

/// Points of the voxel faces between materials a and b (world): each face's centre and one
/// of its corners, so the staircase's corners are sampled too; at most about `limit` of them
/// (every n-th face).
inline std::vector<Vec3> StaircasePoints(const LabelGrid& g,
  std::int32_t a,
  std::int32_t b,
  std::size_t limit = 1u << 30)
{
  std::vector<Vec3> points;
  const auto& d = g.Geometry.Dims;
  const Vec3& s = g.Geometry.Spacing;
  for (int k = -1; k < d[2]; ++k)
    for (int j = -1; j < d[1]; ++j)
      for (int i = -1; i < d[0]; ++i)
      {
        const std::int32_t here = MaterialAt(g, i, j, k);
        for (int axis = 0; axis < 3; ++axis)
        {
          const int n[3] = { i + (axis == 0), j + (axis == 1), k + (axis == 2) };
          const std::int32_t there = MaterialAt(g, n[0], n[1], n[2]);
          if (!((here == a && there == b) || (here == b && there == a)))
          {
            continue;
          }
          Vec3 centre{ i * s[0], j * s[1], k * s[2] };
          centre[axis] += 0.5 * s[axis];
          points.push_back(g.Geometry.ToWorld(centre));
          Vec3 corner = centre;
          corner[(axis + 1) % 3] -= 0.5 * s[(axis + 1) % 3];
          corner[(axis + 2) % 3] -= 0.5 * s[(axis + 2) % 3];
          points.push_back(g.Geometry.ToWorld(corner));
        }
      }
  const std::size_t stride = points.size() / 2 / limit + 1; // in faces: pairs of points
  std::vector<Vec3> kept;
  for (std::size_t f = 0; 2 * f + 1 < points.size(); f += stride)
  {
    kept.push_back(points[2 * f]);
    kept.push_back(points[2 * f + 1]);
  }
  return kept;
}

/// Mean and largest magnitude of a set of signed values, and their root mean square.
struct Spread
{
  double Mean = 0, MaxAbs = 0, Rms = 0;
  std::size_t Count = 0;
};

inline Spread SpreadOf(const std::vector<double>& values)
{
  Spread s;
  for (double v : values)
  {
    s.Mean += v;
    s.Rms += v * v;
    s.MaxAbs = std::max(s.MaxAbs, std::abs(v));
  }
  s.Count = values.size();
  if (!values.empty())
  {
    s.Mean /= values.size();
    s.Rms = std::sqrt(s.Rms / values.size());
  }
  return s;
}

/// Reads a float INRIMAGE-4 volume (the CGAL demo's skull_2.9.inr): geometry and values;
/// false when the file is missing or not a little-endian float volume.
inline bool ReadFloatInr(const std::string& path, GridGeometry& g, std::vector<float>& values)
{
  std::ifstream in(path, std::ios::binary);
  if (!in)
  {
    return false;
  }
  std::string header(256, '\0');
  in.read(&header[0], 256);
  std::istringstream lines(header);
  std::string line, type, cpu;
  while (std::getline(lines, line))
  {
    const auto eq = line.find('=');
    const std::string key = line.substr(0, eq), value = eq == line.npos ? "" : line.substr(eq + 1);
    const char* keys[] = { "XDIM", "YDIM", "ZDIM" };
    const char* sizes[] = { "VX", "VY", "VZ" };
    for (int a = 0; a < 3; ++a)
    {
      g.Dims[a] = key == keys[a] ? std::stoi(value) : g.Dims[a];
      g.Spacing[a] = key == sizes[a] ? std::stod(value) : g.Spacing[a];
    }
    type = key == "TYPE" ? value : type;
    cpu = key == "CPU" ? value : cpu;
  }
  if (type != "float" || (cpu != "decm" && cpu != "pc" && cpu != "alpha"))
  {
    return false;
  }
  values.resize(g.NumberOfVoxels());
  in.read(reinterpret_cast<char*>(values.data()),
    static_cast<std::streamsize>(values.size() * sizeof(float)));
  return static_cast<bool>(in);
}
} // namespace surfacetest
} // namespace voxeltet
