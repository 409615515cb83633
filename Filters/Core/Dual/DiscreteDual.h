// The discrete dual of the clustering (paper section 4.2, Fig. 6): the quadruples of clusters
// that meet at a grid vertex. Used to measure how far the Delaunay-based mesh agrees with it.
#pragma once

#include "Common/LabelGrid.h"
#include "Common/Parallel.h"
#include "Common/TetMesh.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace voxeltet
{
namespace dual
{
struct DiscreteDual
{
  /// Distinct quadruples of cluster ids (ascending in each, sorted) meeting at a grid vertex.
  std::vector<std::array<int, 4>> Quadruples;
  /// Grid vertices where more than four clusters meet (the ambiguous spots of Fig. 6).
  std::size_t AmbiguousGridVertices = 0;
};

/// Scans the (n+1)^3 grid vertices; a vertex's clusters are those of its up to 8 voxels
/// (background ignored). In parallel over slices (threads: as ResolveThreads), deterministic.
/// stop (optional): polled before each slice; once set the result is incomplete.
DiscreteDual FindDiscreteDual(const GridGeometry& geometry,
  const std::vector<std::int32_t>& clusterId,
  int numberOfThreads,
  StopFlag* stop = nullptr);

/// Number of tets whose vertex set is a quadruple of the dual (equivalently, of quadruples that
/// are a tet: both are sets). Vertex i of the mesh is cluster i.
std::size_t CountTetsInDual(const TetMesh& mesh, const DiscreteDual& dual);
} // namespace dual
} // namespace voxeltet
