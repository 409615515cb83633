// Step 1 of the dual tetrahedralisation, before the Delaunay triangulation: the sites of the
// clusters on the domain boundary moved out to the outermost of their voxels' background faces
// (Documentation/Algorithm.md section 4).
#pragma once

#include "Common/LabelGrid.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace voxeltet
{
namespace dual
{
/// For each cluster with voxel faces on the background (a neighbour outside the domain; faces on
/// the image border do not count: the border is exactly flat): n, the unit mean outward normal of
/// those faces (area-weighted; when it is under a quarter of their area, faces on both sides of a
/// thin part: the axis with the most area on both sides, + for an even cluster id, - for an odd
/// one); the site moves along n to the plane, normal to n, through the face centre farthest along
/// n, by at most one voxel's chord along n. A site already beyond every face (a corner site) stays.
/// A cluster on a protrusion's end (normals over a half ball: the sum under 0.5 of the area; no
/// sheet: under 0.4 of the area on the two sides of one axis; at least one face per two voxels)
/// whose faces reach beyond one voxel's chord along its mean normal n puts its site at the mean
/// of its faces within half a voxel of the farthest along n, of their largest group linked by
/// steps of at most sqrt 2 voxels (one crown, not two a gap apart; Documentation/Algorithm.md
/// section 4, step 1). Tip clusters that this refuses and that touch each other, when together
/// they pass the same tests and reach beyond a chord along their net normal (and hold at least
/// 10 voxels each on average), slide along that normal to where their lines leave the domain,
/// when that is within a voxel of their own faces (an end split between clusters).
/// points: the sites in world coordinates, one per cluster, moved in place; clusterId: per voxel of
/// grid, -1 outside the domain. Returns how many sites moved.
std::size_t PushBoundarySites(const LabelGrid& grid,
  const std::vector<std::int32_t>& clusterId,
  std::vector<Vec3>& points);

/// Per site (points, world): 1 when one of its cluster's voxels has a face on the background (a
/// neighbour outside the domain or the grid) whose centre is within reach of it, the sites the
/// dual may put on the domain boundary (ManifoldRepair::FillPits): the optimizer's surface fit
/// looks for the target within two voxels of a boundary vertex.
std::vector<char> ClustersOnBackground(const LabelGrid& grid,
  const std::vector<std::int32_t>& clusterId,
  const std::vector<Vec3>& points,
  double reach);
} // namespace dual
} // namespace voxeltet
