// SurfaceTarget.h's helper: the materials around a vertex (MaterialsAround), which name the
// patch or curve it is constrained to.
#include "Flips/SurfaceTarget.h"

#include "Flips/TetTopology.h"

#include <algorithm>

namespace voxeltet
{
std::vector<std::int32_t> MaterialsAround(const TetTopology& topo, int v)
{
  std::vector<std::int32_t> materials;
  for (int t : topo.VertexTets(v))
  {
    materials.push_back(topo.Material(t));
    const int own = topo.IndexOf(t, v);
    for (int f = 0; f < 4; ++f)
    {
      if (f != own && topo.Neighbor(t, f) < 0)
      {
        materials.push_back(Outside); // a domain-boundary face through v
      }
    }
  }
  std::sort(materials.begin(), materials.end());
  materials.erase(std::unique(materials.begin(), materials.end()), materials.end());
  return materials;
}
} // namespace voxeltet
