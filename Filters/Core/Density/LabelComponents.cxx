// The single-label components of the domain (see LabelComponents.h).
#include "Density/LabelComponents.h"

namespace voxeltet
{
std::vector<std::uint8_t> SingleLabelComponents(const LabelGrid& grid)
{
  const GridGeometry& g = grid.Geometry;
  std::vector<std::uint8_t> single(grid.Material.size(), 0);
  if (grid.NumberOfMaterials() <= 1)
  {
    for (std::size_t p = 0; p < single.size(); ++p)
    {
      single[p] = grid.Material[p] != Outside;
    }
    return single;
  }
  constexpr std::uint8_t Seen = 2; // visited, before the component's flag is known
  const std::size_t stride[3] = {
    1, static_cast<std::size_t>(g.Dims[0]), static_cast<std::size_t>(g.Dims[0]) * g.Dims[1]
  };
  std::vector<std::size_t> component;
  for (std::size_t seed = 0; seed < single.size(); ++seed)
  {
    if (grid.Material[seed] == Outside || single[seed] != 0)
    {
      continue;
    }
    // Breadth-first over the component; `component` is its queue and its list of voxels.
    component.assign(1, seed);
    single[seed] = Seen;
    bool mixed = false;
    for (std::size_t head = 0; head < component.size(); ++head)
    {
      const std::size_t p = component[head];
      int ijk[3];
      g.IJK(p, ijk[0], ijk[1], ijk[2]);
      for (int a = 0; a < 3; ++a)
      {
        for (const int d : { -1, 1 })
        {
          if (ijk[a] + d < 0 || ijk[a] + d >= g.Dims[a])
          {
            continue;
          }
          const std::size_t q = d < 0 ? p - stride[a] : p + stride[a];
          if (grid.Material[q] == Outside)
          {
            continue;
          }
          mixed = mixed || grid.Material[q] != grid.Material[p];
          if (single[q] == 0)
          {
            single[q] = Seen;
            component.push_back(q);
          }
        }
      }
    }
    for (const std::size_t p : component)
    {
      single[p] = mixed ? 3 : 1; // 3: done, mixed (cleared below)
    }
  }
  for (std::uint8_t& s : single)
  {
    s = s == 1;
  }
  return single;
}
} // namespace voxeltet
