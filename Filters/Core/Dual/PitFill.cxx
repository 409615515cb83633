// ManifoldRepair::FillPits (ManifoldRepair.h), the last step of the dual's boundary
// (Documentation/Algorithm.md section 4, step 4): a site none of whose cluster's background faces
// is within the surface fit's reach (two voxels) is kept off the domain boundary.
//
// Why: the dual of a Voronoi diagram restricted to the domain has on its boundary exactly the
// sites whose cells meet the boundary, and the optimizer's fit moves a boundary vertex onto the
// target only within its reach. A Delaunay cell between three boundary sites and a site
// two to three voxels deep can still lose its label: the vote of a cell of a few voxel centres,
// 3 of its 5 on the background in the band between its boundary triangle (pushed out with its
// sites, step 1) and the staircase (torus 100^3, N 3000), or the sliver peel of a flat cell
// covering no centre (torus 80^3, N 2000, without the push). The deep site is then a boundary
// vertex at the bottom of a pit, 2.7-3 voxels from the surface, beyond the optimizer's surface
// fit (it looks for the target within two voxels): the pit stayed in the output. A cluster that
// touches the background only at voxels 3 voxels from its site (torus 100^3: two corner voxels
// of a 20-voxel cluster, its site 0.73 voxel deep, exposed by a tied vote) is treated alike.
#include "Dual/ManifoldRepair.h"

#include <algorithm>

namespace voxeltet
{
namespace dual
{
bool ManifoldRepair::PitCells(int v, std::vector<Change>& fill, double& cost) const
{
  fill.clear();
  cost = 0;
  for (int k = Complex.StarOffsets[v]; k < Complex.StarOffsets[v + 1]; ++k)
  {
    const int c = Complex.StarCells[k];
    if (Complex.IsInfinite(c))
    {
      return false; // v is on the hull of the sites: the pit cannot be closed
    }
    if (Labels[c] < 0)
    {
      const std::int32_t label = AlternativeLabel(c, Outside, false);
      if (label < 0)
      {
        return false;
      }
      fill.push_back({ c, label });
      cost += RelabelCost(c, Outside, label);
    }
  }
  return !fill.empty();
}

// Each fill only labels cells, so the passes end; a fill is kept only when every material
// stays manifold at every vertex of the filled cells, and undone at once otherwise.
std::size_t ManifoldRepair::FillPits(const std::vector<char>& onBackground)
{
  std::size_t filled = 0;
  std::vector<Change> fill;
  for (bool changed = true; changed;)
  {
    changed = false;
    for (int v = 0; v < Complex.NumberOfVertices(); ++v)
    {
      double cost = 0;
      if (onBackground[v] || Usage[v] == 0 || !PitCells(v, fill, cost) || cost > SiteWorth(v))
      {
        continue;
      }
      auto relabel = [this, &fill](bool undo)
      {
        for (const Change& ch : fill)
        {
          Labels[ch.Cell] = undo ? Outside : ch.Label;
          for (int u : Complex.Cells[ch.Cell])
          {
            Usage[u] += undo ? -1 : 1;
          }
        }
      };
      relabel(false);
      const bool good = std::all_of(fill.begin(),
        fill.end(),
        [this](const Change& ch)
        {
          const auto& c = Complex.Cells[ch.Cell];
          return std::all_of(c.begin(), c.end(), [this](int u) { return IsVertexGood(u); });
        });
      if (!good)
      {
        relabel(true);
        continue;
      }
      filled += fill.size();
      changed = true;
    }
  }
  return filled;
}
} // namespace dual
} // namespace voxeltet
