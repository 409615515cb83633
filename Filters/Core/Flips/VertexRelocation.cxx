// RelocationBudget (VertexRelocation.h): the dual's volumes and interface areas, and the
// per-material and per-pair changes of a vertex move from the tets and surface faces around it.
#include "Flips/VertexRelocation.h"

#include "Common/LabelGrid.h"
#include "Common/TetQuality.h"

#include <algorithm>
#include <cmath>

namespace voxeltet
{
namespace
{
using Move = RelocationBudget::Move;

/// The four corners of tet t with the moved vertices at their new places.
std::array<const Vec3*, 4> Corners(const TetTopology& topo, int t, const std::vector<Move>& moves)
{
  std::array<const Vec3*, 4> q{};
  for (int i = 0; i < 4; ++i)
  {
    q[i] = &topo.Point(topo.Tet(t)[i]);
    for (const auto& [v, p] : moves)
    {
      q[i] = topo.Tet(t)[i] == v ? &p : q[i];
    }
  }
  return q;
}

double FaceArea(const std::array<const Vec3*, 4>& q, int f)
{
  const Vec3& a = *q[TetFaces[f][0]];
  return 0.5 * Norm(Cross(Sub(*q[TetFaces[f][1]], a), Sub(*q[TetFaces[f][2]], a)));
}

/// Calls visit(pair, f) for every face f of t on a material boundary, once per face over
/// the mesh: from the lower material's side, or from t on the domain boundary.
template<typename Visit>
void ForBoundaryFaces(const TetTopology& topo, int t, Visit visit)
{
  const std::int32_t own = topo.Material(t);
  for (int f = 0; f < 4; ++f)
  {
    const int n = topo.Neighbor(t, f);
    const std::int32_t other = n < 0 ? Outside : topo.Material(n);
    if (other == Outside || own < other)
    {
      visit(std::make_pair(std::min(own, other), std::max(own, other)), f);
    }
  }
}

template<typename Key>
void Add(std::vector<std::pair<Key, double>>& changes, const Key& key, double d)
{
  for (auto& c : changes)
  {
    if (c.first == key)
    {
      c.second += d;
      return;
    }
  }
  changes.push_back({ key, d });
}

template<typename Key, std::size_t N>
bool Fits(const std::map<Key, std::array<double, N>>& budget,
  const std::vector<std::pair<Key, double>>& changes,
  double fraction)
{
  for (const auto& [key, d] : changes)
  {
    const auto it = budget.find(key);
    if (it == budget.end() || it->second[1] + std::abs(d) > fraction * it->second[0])
    {
      return false;
    }
  }
  return true;
}
} // namespace

RelocationBudget::RelocationBudget(const TetTopology& topo)
{
  for (int t = 0; t < topo.NumberOfSlots(); ++t)
  {
    if (!topo.Alive(t))
    {
      continue;
    }
    const auto q = Corners(topo, t, {}); // t's own corners
    this->Volumes[topo.Material(t)][0] += topo.Volume(t);
    ForBoundaryFaces(
      topo, t, [&](const Pair& pair, int f) { this->Areas[pair][0] += FaceArea(q, f); });
  }
}

void RelocationBudget::SetImage(const LabelGrid& labels, double reach)
{
  const auto& h = labels.Geometry.Spacing;
  this->Reach = reach * std::min({ h[0], h[1], h[2] });
  this->Image.clear();
  for (const std::int32_t m : labels.Material)
  {
    if (m != Outside)
    {
      this->Image[m][0] += labels.Geometry.VoxelVolume();
    }
  }
}

void RelocationBudget::Refresh(const TetTopology& topo)
{
  for (auto& [m, image] : this->Image)
  {
    image[1] = 0;
  }
  for (int t = 0; t < topo.NumberOfSlots(); ++t)
  {
    const auto it = topo.Alive(t) ? this->Image.find(topo.Material(t)) : this->Image.end();
    if (it != this->Image.end())
    {
      it->second[1] += topo.Volume(t);
    }
  }
}

bool RelocationBudget::Allows(const TetTopology& topo, const std::vector<Move>& moves)
{
  this->From.clear();
  if (this->Anchors.size() < static_cast<std::size_t>(topo.NumberOfPoints()))
  {
    this->Anchors.resize(topo.NumberOfPoints(), { NAN, NAN, NAN });
  }
  std::vector<int> tets; // around any moved vertex, each once, in the order first met
  for (const auto& [v, p] : moves)
  {
    this->From.push_back({ v, topo.Point(v) });
    const Vec3& anchor = std::isnan(this->Anchors[v][0]) ? topo.Point(v) : this->Anchors[v];
    if (!(SquaredDistance(anchor, p) <= this->Reach * this->Reach))
    {
      return false; // the surface would leave the image's by more than MaximumOffset voxel
    }
    for (int t : topo.VertexTets(v))
    {
      if (std::find(tets.begin(), tets.end(), t) == tets.end())
      {
        tets.push_back(t);
      }
    }
  }
  this->VolumeChange.clear();
  this->AreaChange.clear();
  const std::vector<Move> none;
  for (int t : tets)
  {
    const auto now = Corners(topo, t, none);
    const auto then = Corners(topo, t, moves);
    Add(this->VolumeChange,
      topo.Material(t),
      SignedVolume(*then[0], *then[1], *then[2], *then[3]) -
        SignedVolume(*now[0], *now[1], *now[2], *now[3]));
    int through = 0; // bit i: corner i moves
    for (int i = 0; i < 4; ++i)
    {
      through |= then[i] != now[i] ? 1 << i : 0;
    }
    ForBoundaryFaces(topo,
      t,
      [&](const Pair& pair, int f)
      {
        if (through & ~(1 << f)) // a face through a moved vertex
        {
          Add(this->AreaChange, pair, FaceArea(then, f) - FaceArea(now, f));
        }
      });
  }
  bool fits = Fits(this->Volumes, this->VolumeChange, VolumeFraction) &&
              (this->VolumesOnly || Fits(this->Areas, this->AreaChange, AreaFraction));
  for (const auto& [m, d] : this->VolumeChange)
  {
    const auto it = this->Volumes.find(m); // found: Fits checked it
    fits = fits &&
           (this->VolumesOnly || std::abs(it->second[2] + d) <= NetVolumeFraction * it->second[0]);
  }
  double error = 0; // the change of the star's materials' summed volume error
  for (const auto& [m, d] : this->VolumeChange)
  {
    const auto it = this->Image.find(m);
    if (it != this->Image.end())
    {
      const double off = it->second[1] - it->second[0];
      error += std::abs(off + d) - std::abs(off);
    }
  }
  return fits && error <= 0;
}

void RelocationBudget::Charge()
{
  for (const auto& [v, from] : this->From)
  {
    if (std::isnan(this->Anchors[v][0]))
    {
      this->Anchors[v] = from;
    }
  }
  for (const auto& [m, d] : this->VolumeChange)
  {
    this->Volumes[m][1] += std::abs(d);
    this->Volumes[m][2] += d;
    const auto it = this->Image.find(m);
    if (it != this->Image.end())
    {
      it->second[1] += d;
    }
  }
  for (const auto& [pair, d] : this->AreaChange)
  {
    this->Areas[pair][1] += std::abs(d);
  }
}

void RelocationBudget::Forget(int v)
{
  if (static_cast<std::size_t>(v) < this->Anchors.size())
  {
    this->Anchors[v] = { NAN, NAN, NAN };
  }
}
} // namespace voxeltet
