// Step 1 of the dual tetrahedralisation: the Delaunay triangulation of the sites with CGAL's
// exact predicates (Epick), turned into a canonical CellComplex (Documentation/Algorithm.md section
// 4).
#pragma once

#include "Dual/CellComplex.h"

#include <cstddef>
#include <string>
#include <vector>

namespace voxeltet
{
namespace dual
{
/// Rounds the site coordinates to multiples of a power of two near 2^-20 voxel: sites that are
/// symmetric up to rounding noise become exactly symmetric, so that their near-coplanar
/// quadruples are exactly coplanar and never become zero-volume (1e-13) tets. Moves < 1e-6 voxel.
void QuantizeSites(std::vector<Vec3>& points, double voxelSize);

/// Moves every site equal to an earlier one a tiny step towards its fallback position (its
/// cluster's centroid), so that each site stays a distinct vertex. Returns how many moved.
std::size_t SeparateDuplicateSites(std::vector<Vec3>& points, const std::vector<Vec3>& towards);

/// Delaunay triangulation of distinct points. False with a message when the points do not span
/// 3D (fewer than 4, or all coplanar). The complex does not depend on the point order beyond the
/// vertex ids (CGAL's symbolic perturbation makes the triangulation unique).
bool TriangulateSites(const std::vector<Vec3>& points, CellComplex& complex, std::string& error);
} // namespace dual
} // namespace voxeltet
