// A tetrahedral mesh as the cores see it: world coordinates, positively oriented tets
// (CGAL::orientation(p0,p1,p2,p3) == POSITIVE, which is VTK's VTK_TETRA convention).
#pragma once

#include "Common/LabelGrid.h"

#include <array>
#include <cstdint>
#include <vector>

namespace voxeltet
{
/// Class of a site / vertex: the number of distinct labels around it, minus one
/// (Documentation/Algorithm.md section 3: interior, interface, junction curve, junction point).
enum class VertexClass : std::uint8_t
{
  Interior = 0,
  Interface = 1,
  Curve = 2,
  Point = 3
};

struct TetMesh
{
  std::vector<Vec3> Points;
  std::vector<std::array<int, 4>> Tets;
  /// Per tet: material index (into the LabelGrid's LabelValues).
  std::vector<std::int32_t> Material;

  std::size_t NumberOfTets() const { return Tets.size(); }
};

/// Faces of a positively oriented tet, each oriented outward: face f is opposite vertex f.
constexpr int TetFaces[4][3] = { { 1, 2, 3 }, { 0, 3, 2 }, { 0, 1, 3 }, { 0, 2, 1 } };
/// The six edges of a tet (vertex pairs).
constexpr int TetEdges[6][2] = { { 0, 1 }, { 0, 2 }, { 0, 3 }, { 1, 2 }, { 1, 3 }, { 2, 3 } };
} // namespace voxeltet
