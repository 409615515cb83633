// LabelGrid.h's geometry: grid <-> world coordinates (ToWorld, ToGrid), the crop box of the
// domain (CropGeometry, Documentation/Algorithm.md section 0) and the domain's voxel count.
#include "Common/LabelGrid.h"

#include <algorithm>

namespace voxeltet
{
Vec3 GridGeometry::ToWorld(const Vec3& g) const
{
  const auto& d = Direction;
  return { Origin[0] + d[0] * g[0] + d[1] * g[1] + d[2] * g[2],
    Origin[1] + d[3] * g[0] + d[4] * g[1] + d[5] * g[2],
    Origin[2] + d[6] * g[0] + d[7] * g[1] + d[8] * g[2] };
}

Vec3 GridGeometry::ToGrid(const Vec3& w) const
{
  // Direction is orthonormal: its inverse is its transpose.
  const auto& d = Direction;
  const Vec3 r{ w[0] - Origin[0], w[1] - Origin[1], w[2] - Origin[2] };
  return { d[0] * r[0] + d[3] * r[1] + d[6] * r[2],
    d[1] * r[0] + d[4] * r[1] + d[7] * r[2],
    d[2] * r[0] + d[5] * r[1] + d[8] * r[2] };
}

GridGeometry CropGeometry(const GridGeometry& full, const VoxelBox& box)
{
  GridGeometry g = full;
  g.Dims = box.Dims();
  g.Origin = full.ToWorld(full.Centre(box.Lower[0], box.Lower[1], box.Lower[2]));
  return g;
}

std::size_t LabelGrid::NumberOfDomainVoxels() const
{
  return static_cast<std::size_t>(
    std::count_if(Material.begin(), Material.end(), [](std::int32_t m) { return m != Outside; }));
}

std::vector<double> MaterialVoxelVolumes(const LabelGrid& grid)
{
  std::vector<double> volume(grid.NumberOfMaterials(), 0.0);
  std::vector<std::size_t> count(grid.NumberOfMaterials(), 0);
  for (std::int32_t m : grid.Material)
    if (m >= 0 && m < grid.NumberOfMaterials())
      ++count[m];
  for (std::size_t m = 0; m < count.size(); ++m)
    volume[m] = static_cast<double>(count[m]) * grid.Geometry.VoxelVolume();
  return volume;
}

} // namespace voxeltet
