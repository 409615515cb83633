// The Delaunay triangulation of the sites as plain arrays, shared by the steps of the dual
// tetrahedralisation (Documentation/Algorithm.md section 4). Infinite cells are kept so that the
// star of every vertex is a closed ball: its link is a sphere, which the manifold test relies on.
#pragma once

#include "Common/LabelGrid.h"

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

namespace voxeltet
{
namespace dual
{
/// Vertex id of the infinite vertex in CellComplex::Cells.
constexpr int InfiniteVertex = -1;

struct CellComplex
{
  /// Site positions (world coordinates), one per vertex.
  std::vector<Vec3> Points;
  /// Per cell: 4 vertex ids; finite cells are positively oriented (CGAL orientation POSITIVE),
  /// infinite cells hold InfiniteVertex once. Sorted canonically (independent of insertion).
  std::vector<std::array<int, 4>> Cells;
  /// Per cell: the cell across the face opposite vertex slot i.
  std::vector<std::array<int, 4>> Neighbors;
  /// Vertex -> incident cells (finite and infinite), ascending: cells StarCells[StarOffsets[v]
  /// .. StarOffsets[v+1]).
  std::vector<int> StarOffsets;
  std::vector<int> StarCells;

  int NumberOfVertices() const { return static_cast<int>(Points.size()); }
  int NumberOfCells() const { return static_cast<int>(Cells.size()); }
  bool IsInfinite(int c) const
  {
    const auto& v = Cells[c];
    return v[0] < 0 || v[1] < 0 || v[2] < 0 || v[3] < 0;
  }
};

/// Number of voxel centres of one label inside a cell.
struct LabelCount
{
  std::int32_t Label; // material index or Outside
  std::int32_t Count;
};

/// Per cell: the labels of the voxel centres it covers (empty for infinite cells), the label of
/// the voxel holding its centroid, used when it covers none.
struct CellCoverage
{
  std::vector<std::vector<LabelCount>> Histograms;
  std::vector<std::int32_t> CentroidLabel;

  std::int32_t CountOf(int cell, std::int32_t label) const
  {
    for (const LabelCount& lc : Histograms[cell])
    {
      if (lc.Label == label)
      {
        return lc.Count;
      }
    }
    return 0;
  }
};
} // namespace dual
} // namespace voxeltet
