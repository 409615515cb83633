// RelocationBudget (VertexRelocation.h): the dual's volumes and the per-material changes of a
// vertex move from the tets around it.
#include "Flips/VertexRelocation.h"

#include "Common/LabelGrid.h"
#include "Common/TetQuality.h"
#include "Flips/BoundaryEnhancement.h"
#include "Flips/FastQuality.h"

#include <algorithm>
#include <cmath>
#include <cstring>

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

/// The voxel centres the tets cover (moved as given): of their own material, of the
/// background.
std::array<int, 2> StarCover(const LabelGrid& labels,
  const TetTopology& topo,
  const std::vector<int>& tets,
  const std::vector<Move>& moves,
  TetCoverMemo& memo)
{
  std::array<int, 2> n{ 0, 0 };
  for (int t : tets)
  {
    const std::array<int, 2> c = memo.Count(labels, Corners(topo, t, moves), topo.Material(t));
    n[0] += c[0];
    n[1] += c[1];
  }
  return n;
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

/// The least-norm point of the convex hull of g (Gilbert's iteration; the hull is small).
Vec3 LeastNormInHull(const std::vector<Vec3>& g)
{
  Vec3 x = g[0];
  for (int iteration = 0; iteration < 64; ++iteration)
  {
    std::size_t best = 0;
    for (std::size_t i = 1; i < g.size(); ++i)
    {
      best = Dot(x, g[i]) < Dot(x, g[best]) ? i : best;
    }
    const Vec3 d = Sub(x, g[best]);
    const double dd = Dot(d, d);
    const double t = dd > 0 ? std::clamp(Dot(x, d) / dd, 0.0, 1.0) : 0.0;
    if (t <= 1e-9)
    {
      break; // x is the least-norm point: no vertex of the hull beyond its plane
    }
    x = Axpy(-t, d, x);
  }
  return x;
}
} // namespace

std::vector<Vec3> RelocationSteps(const TetTopology& topo,
  QualityMeasure measure,
  const std::vector<double>& quality,
  double target,
  int v)
{
  const auto& tets = topo.VertexTets(v);
  const Vec3 x = topo.Point(v);
  double worst = std::numeric_limits<double>::infinity(), edge = 0;
  for (int t : tets)
  {
    worst = std::min(worst, quality[t]);
    for (int w : topo.Tet(t))
    {
      edge += w == v ? 0.0 : Distance(x, topo.Point(w));
    }
  }
  edge /= 3.0 * static_cast<double>(tets.size()); // each tet has three edges at v
  const double length = edge / 6.0;
  // The gradients (central differences) of the tets near the minimum.
  const double h = 1e-5 * edge;
  const double near = worst + 0.25 * std::max(0.0, target - worst);
  std::vector<Vec3> g;
  for (int t : tets)
  {
    if (quality[t] > near)
    {
      continue;
    }
    Vec3 d{ 0, 0, 0 };
    for (int k = 0; k < 3; ++k)
    {
      Vec3 plus = x, minus = x;
      plus[k] += h;
      minus[k] -= h;
      d[k] = (RankWith(topo, measure, t, v, plus) - RankWith(topo, measure, t, v, minus)) / (2 * h);
    }
    g.push_back(d);
  }
  std::vector<Vec3> steps;
  const Vec3 ascent = g.empty() ? Vec3{ 0, 0, 0 } : LeastNormInHull(g);
  if (Norm(ascent) > 0)
  {
    steps.push_back(Axpy(length / Norm(ascent), ascent, Vec3{ 0, 0, 0 }));
  }
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dz = -1; dz <= 1; ++dz)
      {
        const Vec3 d{ double(dx), double(dy), double(dz) };
        if (dx != 0 || dy != 0 || dz != 0)
        {
          steps.push_back(Axpy(length / Norm(d), d, Vec3{ 0, 0, 0 }));
        }
      }
  return steps;
}

std::array<int, 2> TetCoverMemo::Count(const LabelGrid& labels,
  const std::array<const Vec3*, 4>& corners,
  std::int32_t material)
{
  std::uint64_t h = static_cast<std::uint32_t>(material) * 0x9E3779B97F4A7C15ull;
  for (const Vec3* c : corners)
  {
    for (double x : *c)
    {
      std::uint64_t bits;
      std::memcpy(&bits, &x, sizeof bits);
      h = (h ^ bits ^ (bits >> 31)) * 0x100000001B3ull;
    }
  }
  if (this->Entries.empty())
  {
    this->Entries.resize(Size);
  }
  Entry& e = this->Entries[(h ^ (h >> 29)) & (Size - 1)];
  const bool same = e.Filled && e.Material == material &&
                    std::equal(corners.begin(),
                      corners.end(),
                      e.Corners.begin(),
                      [](const Vec3* a, const Vec3& b) { return *a == b; });
  if (!same)
  {
    e.Counts = OwnAndOutside(labels, corners, material);
    e.Material = material;
    e.Filled = true;
    for (int i = 0; i < 4; ++i)
      e.Corners[i] = *corners[i];
  }
  return e.Counts;
}

RelocationBudget::RelocationBudget(const TetTopology& topo)
{
  for (int t = 0; t < topo.NumberOfSlots(); ++t)
  {
    if (!topo.Alive(t))
    {
      continue;
    }
    this->Volumes[topo.Material(t)][0] += topo.Volume(t);
  }
}

void RelocationBudget::SetImage(const LabelGrid& labels, double reach)
{
  const auto& h = labels.Geometry.Spacing;
  this->Labels = &labels;
  this->Reach = reach * std::min({ h[0], h[1], h[2] });
  this->Image.clear();
  const std::vector<double> voxels = MaterialVoxelVolumes(labels);
  for (std::size_t m = 0; m < voxels.size(); ++m)
  {
    if (voxels[m] > 0)
    {
      this->Image[static_cast<std::int32_t>(m)][0] = voxels[m];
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
  this->FromReach.clear();
  this->Loss = 0;
  if (this->Anchors.size() < static_cast<std::size_t>(topo.NumberOfPoints()))
  {
    this->Anchors.resize(topo.NumberOfPoints(), { NAN, NAN, NAN });
    this->Reaches.resize(topo.NumberOfPoints(), 0.0);
  }
  std::vector<int> tets; // around any moved vertex, each once, in the order first met
  for (const auto& [v, p] : moves)
  {
    this->From.push_back({ v, topo.Point(v) });
    const bool anchored = !std::isnan(this->Anchors[v][0]);
    const Vec3& anchor = anchored ? this->Anchors[v] : topo.Point(v);
    double reach = anchored ? this->Reaches[v] : this->Reach;
    if (!anchored && std::isfinite(reach))
    {
      double edges = 0; // the star's mean edge (each tet's three at v)
      for (int t : topo.VertexTets(v))
      {
        for (int w : topo.Tet(t))
        {
          edges += w == v ? 0.0 : Distance(anchor, topo.Point(w));
        }
      }
      reach = std::max(
        reach, EdgeReach * edges / (3.0 * std::max<std::size_t>(1, topo.VertexTets(v).size())));
    }
    this->FromReach.push_back(reach);
    if (!(SquaredDistance(anchor, p) <= reach * reach))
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
  const std::vector<Move> none;
  for (int t : tets)
  {
    const auto now = Corners(topo, t, none);
    const auto then = Corners(topo, t, moves);
    Add(this->VolumeChange,
      topo.Material(t),
      SignedVolume(*then[0], *then[1], *then[2], *then[3]) -
        SignedVolume(*now[0], *now[1], *now[2], *now[3]));
  }
  if (this->Voxels && this->Labels)
  {
    // KeepVoxels: the star's own voxels may not fall, its background ones rise only by as
    // many as its own ones did; by the allowance's voxels at most (AllowVoxelLoss).
    const std::array<int, 2> before = StarCover(*this->Labels, topo, tets, none, this->Covers);
    const std::array<int, 2> after = StarCover(*this->Labels, topo, tets, moves, this->Covers);
    const int gained = after[0] - before[0];
    this->Loss = std::max({ 0, -gained, after[1] - before[1] - gained });
    return this->Loss <= this->Slack;
  }
  const bool fits = Fits(this->Volumes, this->VolumeChange, VolumeFraction);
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
  for (std::size_t i = 0; i < this->From.size(); ++i)
  {
    const auto& [v, from] = this->From[i];
    if (std::isnan(this->Anchors[v][0]))
    {
      this->Anchors[v] = from;
      this->Reaches[v] = this->FromReach[i];
    }
  }
  for (const auto& [m, d] : this->VolumeChange)
  {
    this->Volumes[m][1] += std::abs(d);
    const auto it = this->Image.find(m);
    if (it != this->Image.end())
    {
      it->second[1] += d;
    }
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
