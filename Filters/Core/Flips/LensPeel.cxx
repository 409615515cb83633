// FindLensPeel (LensPeel.h), in three steps:
//   CollectLens   the lens: breadth-first from the tet, flat tets of its material on the surface
//   LensFaces     per lens tet and face: the neighbour's place in the lens, the outward normal,
//                 and the best alignment so far with a removed boundary face
//   FindLensPeel  the prefixes k = 2, 3, ... of the lens, the first that may go
#include "Flips/LensPeel.h"

#include "Common/TetQuality.h"
#include "Common/Vec3.h"

#include <algorithm>
#include <array>

namespace voxeltet
{
namespace
{
/// Largest number of tets a lens peel removes at once (keeps it local).
constexpr std::size_t MaximumLensSize = 64;

std::vector<int> CollectLens(const TetTopology& topo,
  const std::vector<std::uint8_t>& classes,
  int t,
  double flatAngle)
{
  const std::int32_t material = topo.Material(t);
  auto member = [&](int s)
  {
    if (s < 0 || !topo.Alive(s) || topo.Material(s) != material)
    {
      return false;
    }
    const auto& v = topo.Tet(s);
    if (std::any_of(v.begin(), v.end(), [&](int x) { return classes[x] == 0; }))
    {
      return false;
    }
    return ComputeQuality(QualityMeasure::MinDihedral,
             topo.Point(v[0]),
             topo.Point(v[1]),
             topo.Point(v[2]),
             topo.Point(v[3])) < flatAngle;
  };
  if (!member(t))
  {
    return {};
  }
  std::vector<int> lens{ t };
  for (std::size_t head = 0; head < lens.size() && lens.size() < MaximumLensSize; ++head)
  {
    for (int f = 0; f < 4 && lens.size() < MaximumLensSize; ++f)
    {
      const int n = topo.Neighbor(lens[head], f);
      if (member(n) && std::find(lens.begin(), lens.end(), n) == lens.end())
      {
        lens.push_back(n);
      }
    }
  }
  return lens;
}

/// Per lens tet and face, once: the neighbour's place in the lens (-1: not in it), the outward
/// normal, and the largest -cos between it and a removed boundary face so far; the prefixes
/// k = 2, 3, ... then only add (O(lens^2) faces in all, not per prefix).
class LensFaces
{
public:
  LensFaces(const TetTopology& topo, const std::vector<int>& lens)
    : Topo(topo)
    , Lens(lens)
    , Place(lens.size())
    , Normal(lens.size())
    , Best(lens.size())
    , Limit(lens.size())
  {
    const std::int32_t material = topo.Material(lens[0]);
    for (std::size_t i = 0; i < lens.size(); ++i)
    {
      for (int f = 0; f < 4; ++f)
      {
        const int n = topo.Neighbor(lens[i], f);
        const auto at = std::find(lens.begin(), lens.end(), n);
        this->Place[i][f] = n >= 0 && at != lens.end() ? static_cast<int>(at - lens.begin()) : -1;
        this->Normal[i][f] = OutwardUnitNormal(topo, lens[i], f);
        this->Best[i][f] = -1.0;
        if (n >= 0 && this->Place[i][f] < 0 && topo.Material(n) != material)
        {
          this->Limit = std::min(this->Limit, i); // an interface never becomes domain boundary
        }
      }
    }
  }

  /// The longest prefix that may pass: none reaching a tet that faces another material.
  std::size_t Prefixes() const { return this->Limit; }

  /// Lens tet `added` joins the prefix [0, added]: its boundary faces are removed too.
  void Add(std::size_t added)
  {
    const std::size_t before = this->Gone.size();
    for (int f = 0; f < 4; ++f)
    {
      if (this->Topo.Neighbor(this->Lens[added], f) < 0)
      {
        this->Gone.push_back(this->Normal[added][f]);
      }
    }
    for (std::size_t i = 0; i < added; ++i)
    {
      for (int f = 0; f < 4; ++f)
      {
        for (std::size_t g = before; g < this->Gone.size(); ++g)
        {
          this->Raise(i, f, this->Gone[g]);
        }
      }
    }
    for (int f = 0; f < 4; ++f)
    {
      for (const Vec3& g : this->Gone)
      {
        this->Raise(added, f, g);
      }
    }
  }

  bool RemovesBoundary() const { return !this->Gone.empty(); }

  /// Whether every face the prefix of k tets exposes (towards a tet outside it, of the same
  /// material by the limit) faces near the direction of a removed boundary face (its new
  /// outward normal is the opposite of its own).
  bool ExposedFacesAlign(std::size_t k, double peelCosine) const
  {
    for (std::size_t i = 0; i < k; ++i)
    {
      for (int f = 0; f < 4; ++f)
      {
        const bool exposed = this->Topo.Neighbor(this->Lens[i], f) >= 0 &&
                             (this->Place[i][f] < 0 || this->Place[i][f] >= static_cast<int>(k));
        if (exposed && this->Best[i][f] < peelCosine)
        {
          return false;
        }
      }
    }
    return true;
  }

private:
  void Raise(std::size_t i, int f, const Vec3& g)
  {
    this->Best[i][f] = std::max(this->Best[i][f], -Dot(g, this->Normal[i][f]));
  }

  const TetTopology& Topo;
  const std::vector<int>& Lens;
  std::vector<std::array<int, 4>> Place;
  std::vector<std::array<Vec3, 4>> Normal;
  std::vector<std::array<double, 4>> Best;
  std::size_t Limit;
  std::vector<Vec3> Gone; // outward normals of the removed domain-boundary faces
};
} // namespace

LensRemoval FindLensPeel(const TetTopology& topo,
  const std::vector<std::uint8_t>& classes,
  int t,
  double flatAngle,
  double peelCosine)
{
  const std::vector<int> lens = CollectLens(topo, classes, t, flatAngle);
  if (lens.empty())
  {
    return {};
  }
  LensFaces faces(topo, lens);
  LensRemoval prefix;
  for (std::size_t k = 1; k <= faces.Prefixes(); ++k)
  {
    const int added = lens[k - 1];
    faces.Add(k - 1);
    prefix.Tets.insert(std::lower_bound(prefix.Tets.begin(), prefix.Tets.end(), added), added);
    prefix.Vertices.insert(prefix.Vertices.end(), topo.Tet(added).begin(), topo.Tet(added).end());
    if (k < 2 || !faces.RemovesBoundary() || !faces.ExposedFacesAlign(k, peelCosine))
    {
      continue;
    }
    std::sort(prefix.Vertices.begin(), prefix.Vertices.end());
    prefix.Vertices.erase(
      std::unique(prefix.Vertices.begin(), prefix.Vertices.end()), prefix.Vertices.end());
    if (std::all_of(prefix.Vertices.begin(),
          prefix.Vertices.end(),
          [&](int v) { return topo.MaterialsManifoldAt(v, prefix.Tets); }))
    {
      return prefix;
    }
  }
  return {};
}
} // namespace voxeltet
