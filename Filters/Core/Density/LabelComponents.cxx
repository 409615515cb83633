// The single-label components of the domain (see LabelComponents.h).
#include "Density/LabelComponents.h"

#include <deque>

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
  // Visited voxels are Seen: a component stays Seen if mixed, its voxels become 1 by a second
  // flood if not. The floods queue their front only (a few planes), not every voxel of the
  // component (8 bytes per voxel of the largest one, the density stage's peak).
  constexpr std::uint8_t Seen = 2;
  const std::size_t stride[3] = {
    1, static_cast<std::size_t>(g.Dims[0]), static_cast<std::size_t>(g.Dims[0]) * g.Dims[1]
  };
  std::deque<std::size_t> front;
  // Floods the component of seed over the voxels of value `from` (the seed already at `to`),
  // setting them to `to`; true when it holds two labels.
  const auto flood = [&](std::size_t seed, std::uint8_t from, std::uint8_t to)
  {
    bool mixed = false;
    front.assign(1, seed);
    while (!front.empty())
    {
      const std::size_t p = front.front();
      front.pop_front();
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
          if (single[q] == from)
          {
            single[q] = to;
            front.push_back(q);
          }
        }
      }
    }
    return mixed;
  };
  for (std::size_t seed = 0; seed < single.size(); ++seed)
  {
    if (grid.Material[seed] == Outside || single[seed] != 0)
    {
      continue;
    }
    single[seed] = Seen;
    if (!flood(seed, 0, Seen))
    {
      single[seed] = 1;
      flood(seed, Seen, 1);
    }
  }
  for (std::uint8_t& s : single)
  {
    s = s == 1;
  }
  return single;
}
} // namespace voxeltet
