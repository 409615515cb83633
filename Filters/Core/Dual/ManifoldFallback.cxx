// The fallbacks of the manifold repair (ManifoldRepair.h, Documentation/Algorithm.md section 4):
// Settle, once a vertex spent its MaximumRepairVisits local repairs, and Clear, the last resort
// that only drops cells to the background; both choose among RemovalOptions (and, for Settle,
// fills of the whole star) the cheapest one that FixesVertex.
#include "Dual/ManifoldRepair.h"

#include <algorithm>

namespace voxeltet
{
namespace dual
{
// Options that only drop cells of the star to the background: keep one component of m and drop
// the others, drop every cell of m, drop every labelled cell (v is then left out: always fixes v).
std::vector<ManifoldRepair::Option> ManifoldRepair::RemovalOptions(const Star& star,
  std::int32_t m) const
{
  const std::size_t n = star.Cells.size();
  std::vector<char> inM(n);
  for (std::size_t s = 0; s < n; ++s)
  {
    inM[s] = star.Labels[s] == m;
  }
  std::vector<int> comp;
  const int k = Components(star, inM, comp);
  std::vector<Option> options(k + 2);
  for (std::size_t s = 0; s < n; ++s)
  {
    const int c = star.Cells[s];
    const std::int32_t label = star.Labels[s];
    if (label < 0)
    {
      continue;
    }
    const double cost = Coverage.CountOf(c, label) - Coverage.CountOf(c, Outside) + ChangePenalty;
    auto drop = [&](Option& o)
    {
      o.Changes.push_back({ c, Outside });
      o.Cost += cost;
    };
    if (label == m)
    {
      for (int K = 0; K < k; ++K)
      {
        if (comp[s] != K)
        {
          drop(options[K]);
        }
      }
      drop(options[k]);
    }
    drop(options[k + 1]);
  }
  return options;
}

// Whether applying the option would leave a vertex with no labelled cell.
bool ManifoldRepair::Strands(const Option& option) const
{
  std::vector<std::pair<int, int>> delta; // vertex, change of its usage
  for (const Change& ch : option.Changes)
  {
    const int d = (ch.Label >= 0 ? 1 : 0) - (Labels[ch.Cell] >= 0 ? 1 : 0);
    for (int u : Complex.Cells[ch.Cell])
    {
      if (u < 0 || d == 0)
      {
        continue;
      }
      auto it = std::find_if(
        delta.begin(), delta.end(), [u](const std::pair<int, int>& e) { return e.first == u; });
      if (it == delta.end())
      {
        delta.push_back({ u, d });
      }
      else
      {
        it->second += d;
      }
    }
  }
  return std::any_of(delta.begin(),
    delta.end(),
    [this](const std::pair<int, int>& e) { return Usage[e.first] + e.second <= 0; });
}

// Whether applying the option leaves every material manifold at the star's vertex.
bool ManifoldRepair::FixesVertex(const Star& star, const Option& option) const
{
  Star after = star;
  for (const Change& ch : option.Changes)
  {
    const auto at = std::lower_bound(after.Cells.begin(), after.Cells.end(), ch.Cell);
    after.Labels[at - after.Cells.begin()] = ch.Label;
  }
  return FirstPinchedMaterial(after) == Outside;
}

// A star the local repairs could not settle: the cheapest in voxels of giving the whole finite
// star one of its materials or dropping cells to the background, among the options that fix v,
// leave every vertex a labelled cell and change no frozen cell. A large background cell costs its
// voxels, so it is filled only when every removal costs more material voxels. Returns false when no
// option is left.
bool ManifoldRepair::Settle(const Star& star, std::int32_t m, RepairCounts& counts)
{
  std::vector<Option> options = RemovalOptions(star, m);
  std::vector<std::int32_t> materials;
  for (std::int32_t label : star.Labels)
  {
    if (label >= 0 && std::find(materials.begin(), materials.end(), label) == materials.end())
    {
      materials.push_back(label);
    }
  }
  for (std::int32_t fill : materials)
  {
    Option o;
    for (std::size_t s = 0; s < star.Cells.size(); ++s)
    {
      const int c = star.Cells[s];
      if (!Complex.IsInfinite(c) && star.Labels[s] != fill)
      {
        o.Changes.push_back({ c, fill });
        o.Cost += Coverage.CountOf(c, star.Labels[s]) - Coverage.CountOf(c, fill) + ChangePenalty;
      }
    }
    options.push_back(o);
  }
  const Option* best = nullptr;
  for (const Option& o : options)
  {
    const bool frozen = std::any_of(
      o.Changes.begin(), o.Changes.end(), [this](const Change& ch) { return Frozen[ch.Cell]; });
    if (!o.Changes.empty() && !frozen && (!best || o.Cost < best->Cost) && !Strands(o) &&
        FixesVertex(star, o))
    {
      best = &o;
    }
  }
  if (!best)
  {
    return false;
  }
  Apply(best->Changes, counts);
  for (const Change& ch : best->Changes)
  {
    Frozen[ch.Cell] = 1;
  }
  ++counts.SettledStars;
  ++counts.FallbackRepairs;
  return true;
}

// The last resort: only labelled cells dropped to the background, the cheapest option that fixes
// v. The number of labelled cells only decreases, so it terminates; a vertex left with no
// labelled cell is left out of the mesh.
void ManifoldRepair::Clear(const Star& star, std::int32_t m, RepairCounts& counts)
{
  const std::vector<Option> options = RemovalOptions(star, m);
  const Option* best = &options.back(); // every labelled cell dropped: always fixes v
  for (const Option& o : options)
  {
    if (!o.Changes.empty() && o.Cost < best->Cost && FixesVertex(star, o))
    {
      best = &o;
    }
  }
  Apply(best->Changes, counts);
  ++counts.ClearedStars;
  ++counts.FallbackRepairs;
}
} // namespace dual
} // namespace voxeltet
