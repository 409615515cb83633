// FindInterfaceRelabel (InterfaceRelabel.h): the flatness and boundary test, the neighbouring
// material of the largest shared area, then the budget, the connectivity and the manifold
// tests.
#include "Flips/InterfaceRelabel.h"

#include "Common/TetQuality.h"
#include "Common/Vec3.h"
#include "Flips/BoundaryEnhancement.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>

namespace voxeltet
{
namespace
{
/// Largest number of tets the connectivity search visits (keeps the test local; beyond it the
/// relabel is refused).
constexpr std::size_t MaximumSearch = 512;

double FaceArea(const TetTopology& topo, int t, int f)
{
  const auto& v = topo.Tet(t);
  const Vec3& a = topo.Point(v[TetFaces[f][0]]);
  return 0.5 *
         Norm(Cross(Sub(topo.Point(v[TetFaces[f][1]]), a), Sub(topo.Point(v[TetFaces[f][2]]), a)));
}

/// Whether t's face neighbours of its own material reach each other through that material
/// without t, within MaximumSearch tets; false when t has none (t alone is a component).
bool StaysConnected(const TetTopology& topo, int t)
{
  const std::int32_t m = topo.Material(t);
  std::vector<int> targets;
  for (int f = 0; f < 4; ++f)
  {
    const int n = topo.Neighbor(t, f);
    if (n >= 0 && topo.Material(n) == m)
    {
      targets.push_back(n);
    }
  }
  if (targets.size() <= 1)
  {
    return targets.size() == 1;
  }
  std::vector<int> seen{ t, targets[0] };
  std::size_t found = 1;
  for (std::size_t head = 1; head < seen.size() && found < targets.size(); ++head)
  {
    for (int f = 0; f < 4; ++f)
    {
      const int n = topo.Neighbor(seen[head], f);
      if (n < 0 || topo.Material(n) != m || std::find(seen.begin(), seen.end(), n) != seen.end())
      {
        continue;
      }
      if (seen.size() >= MaximumSearch)
      {
        return false;
      }
      seen.push_back(n);
      found += std::count(targets.begin(), targets.end(), n);
    }
  }
  return found == targets.size();
}
} // namespace

std::optional<std::int32_t> FindInterfaceRelabel(const TetTopology& topo,
  const MaterialVolumeBudget& budget,
  int t,
  double flatAngle,
  const LabelGrid* image)
{
  const auto& v = topo.Tet(t);
  const Vec3 &p0 = topo.Point(v[0]), &p1 = topo.Point(v[1]), &p2 = topo.Point(v[2]),
             &p3 = topo.Point(v[3]);
  if (ComputeQuality(QualityMeasure::MinDihedral, p0, p1, p2, p3) >= flatAngle)
  {
    return std::nullopt;
  }
  const std::int32_t a = topo.Material(t);
  std::map<std::int32_t, double> shared; // ordered: ties go to the smaller label
  for (int f = 0; f < 4; ++f)
  {
    const int n = topo.Neighbor(t, f);
    if (n < 0)
    {
      return std::nullopt; // the domain boundary would change: the peels' case
    }
    if (topo.Material(n) != a && (!image || CoversVoxelOf(*image, topo, v, topo.Material(n))))
    {
      shared[topo.Material(n)] += FaceArea(topo, t, f);
    }
  }
  if (shared.empty())
  {
    return std::nullopt;
  }
  const auto best = std::max_element(
    shared.begin(), shared.end(), [](const auto& x, const auto& y) { return x.second < y.second; });
  const std::int32_t b = best->first;
  const double dv = std::abs(SignedVolume(p0, p1, p2, p3));
  if ((!image &&
        (!budget.Allows(a, dv, budget.Volume(a)) || !budget.Allows(b, dv, budget.Volume(b)))) ||
      !StaysConnected(topo, t))
  {
    return std::nullopt;
  }
  for (int x : v)
  {
    if (!topo.MaterialsManifoldAfterRelabel(x, t, b))
    {
      return std::nullopt;
    }
  }
  return b;
}
} // namespace voxeltet
