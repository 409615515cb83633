#include "Flips/BoundaryEnhancement.h"

#include "Common/Parallel.h"
#include "Common/TetQuality.h"
#include "Common/Vec3.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

namespace voxeltet
{
BoundaryEnhancement::BoundaryEnhancement(TetTopology& topo,
  std::vector<double>& quality,
  const FlipContext& context,
  const LabelGrid& labels,
  int threads,
  Progress* progress)
  : Topo(topo)
  , Quality(quality)
  , Context(context)
  , Labels(labels)
{
  this->Context.AcrossMaterials = true;
  // Every tet's misassigned voxels, once (independent per tet: the same for any thread count);
  // then kept per slot as the changes replace tets.
  const int n = this->Topo.NumberOfSlots();
  this->Wrong.assign(n, 0);
  StopFlag stop(progress);
  this->Stopped = !ParallelFor(0,
    n,
    512,
    ResolveThreads(threads),
    &stop,
    [&](std::int64_t lo, std::int64_t hi, int)
    {
      for (int t = int(lo); t < int(hi); ++t)
      {
        if (this->Topo.Alive(t))
        {
          this->Wrong[t] = Misassigned(this->CoverOf(this->Topo.Tet(t)), this->Topo.Material(t));
        }
      }
    });
}

namespace
{
/// Calls visit(material) for every voxel centre inside the tet until it returns false.
template<typename Visit>
void ForVoxelsInTet(const LabelGrid& labels,
  const TetTopology& topo,
  const std::array<int, 4>& tet,
  Visit visit)
{
  const GridGeometry& g = labels.Geometry;
  Vec3 p[4];
  Vec3 lo{ 1e300, 1e300, 1e300 }, hi{ -1e300, -1e300, -1e300 };
  for (int i = 0; i < 4; ++i)
  {
    p[i] = g.ToGrid(topo.Point(tet[i]));
    for (int k = 0; k < 3; ++k)
    {
      lo[k] = std::min(lo[k], p[i][k] / g.Spacing[k]);
      hi[k] = std::max(hi[k], p[i][k] / g.Spacing[k]);
    }
  }
  int first[3], last[3];
  for (int k = 0; k < 3; ++k)
  {
    first[k] = std::max(0, static_cast<int>(std::ceil(lo[k])));
    last[k] = std::min(g.Dims[k] - 1, static_cast<int>(std::floor(hi[k])));
  }
  if (first[0] > last[0] || first[1] > last[1] || first[2] > last[2])
  {
    return;
  }
  // A rigid Direction may be a reflection: compare sub-volumes with the tet's own sign.
  const double sign = SignedVolume(p[0], p[1], p[2], p[3]) >= 0 ? 1.0 : -1.0;
  // The reference test is the sign of the four sub-volumes (SignedVolume, c in place of p[f]).
  // Each is affine in c: evaluate the plane of face f instead, and fall back to the reference
  // only when the plane value is within rounding of zero (voxel centres on a face are common:
  // the dual's vertices sit on the voxel lattice), so the decisions are the reference's.
  Vec3 n[4];
  double o[4], scale[4];
  for (int f = 0; f < 4; ++f)
  {
    const Vec3& a = p[TetFaces[f][0]];
    const Vec3& b = p[TetFaces[f][1]];
    const Vec3& c = p[TetFaces[f][2]];
    const Vec3 u = Sub(b, a);
    const Vec3 w = Sub(c, a);
    // Inward normal (towards p[f]) of a positive tet: sub-volume = n.(x - a) / 6 up to sign.
    const Vec3 normal = Cross(u, w);
    n[f] = { -normal[0] * sign, -normal[1] * sign, -normal[2] * sign };
    o[f] = -Dot(n[f], a);
    // |u| |w| bounds |n| and its rounding even for a needle face.
    scale[f] = 1e-9 * std::sqrt(Dot(u, u) * Dot(w, w));
  }
  auto outsideFace = [&](int f, const Vec3& c)
  {
    const double value = n[f][0] * c[0] + n[f][1] * c[1] + n[f][2] * c[2] + o[f];
    const Vec3& a = p[TetFaces[f][0]];
    const double bound = scale[f] * (std::abs(c[0]) + std::abs(a[0]) + std::abs(c[1]) +
                                      std::abs(a[1]) + std::abs(c[2]) + std::abs(a[2]));
    if (std::abs(value) > bound)
    {
      return value < 0;
    }
    Vec3 q[4] = { p[0], p[1], p[2], p[3] };
    q[f] = c;
    return sign * SignedVolume(q[0], q[1], q[2], q[3]) < 0;
  };
  // Along a row of voxels (j, k fixed) each plane value is affine in i: only the i where every
  // plane value is at least -2 x its largest rounding bound on the row (one voxel of margin
  // each side) can pass the reference test, so the scan visits the tet, not its box (a flat
  // tet of a coarse mesh has a box of many thousand voxels). The decisions are the reference's.
  const double farthest =
    std::max(std::abs(first[0] * g.Spacing[0]), std::abs(last[0] * g.Spacing[0]));
  for (int k = first[2]; k <= last[2]; ++k)
  {
    for (int j = first[1]; j <= last[1]; ++j)
    {
      const Vec3 row = g.Centre(0, j, k);
      double from = first[0], to = last[0];
      for (int f = 0; f < 4 && from <= to; ++f)
      {
        const Vec3& a = p[TetFaces[f][0]];
        const double slack = 2.0 * scale[f] *
                             (farthest + std::abs(a[0]) + std::abs(row[1]) + std::abs(a[1]) +
                               std::abs(row[2]) + std::abs(a[2]));
        const double slope = n[f][0] * g.Spacing[0];
        const double offset = n[f][1] * row[1] + n[f][2] * row[2] + o[f] + slack;
        // Possibly inside where slope * i + offset >= 0.
        if (slope > 0)
        {
          from = std::max(from, std::floor(-offset / slope) - 1.0);
        }
        else if (slope < 0)
        {
          to = std::min(to, std::ceil(-offset / slope) + 1.0);
        }
        else if (offset < 0)
        {
          to = from - 1; // the row lies outside this face's plane
        }
      }
      if (!(from <= to))
      {
        continue;
      }
      for (int i = static_cast<int>(from); i <= static_cast<int>(to); ++i)
      {
        const Vec3 c = g.Centre(i, j, k);
        if (outsideFace(0, c) || outsideFace(1, c) || outsideFace(2, c) || outsideFace(3, c))
        {
          continue;
        }
        if (!visit(labels.Material[g.Index(i, j, k)]))
        {
          return;
        }
      }
    }
  }
}
} // namespace

VoxelCover CoverOf(const LabelGrid& labels, const TetTopology& topo, const std::array<int, 4>& tet)
{
  VoxelCover cover;
  ForVoxelsInTet(labels,
    topo,
    tet,
    [&cover](std::int32_t m)
    {
      auto it =
        std::find_if(cover.begin(), cover.end(), [m](const auto& e) { return e.first == m; });
      if (it == cover.end())
      {
        cover.push_back({ m, 1 });
      }
      else
      {
        ++it->second;
      }
      return true;
    });
  return cover;
}

bool CoversVoxelOf(const LabelGrid& labels,
  const TetTopology& topo,
  const std::array<int, 4>& tet,
  std::int32_t material)
{
  bool found = false;
  ForVoxelsInTet(labels,
    topo,
    tet,
    [&found, material](std::int32_t m)
    {
      found = m == material;
      return !found;
    });
  return found;
}

int BoundaryEnhancement::Misassigned(const Cover& cover, std::int32_t material)
{
  int wrong = 0;
  for (const auto& [m, n] : cover)
  {
    wrong += m == material ? 0 : n;
  }
  return wrong;
}

std::int32_t BoundaryEnhancement::Dominant(const Cover& cover,
  const std::vector<std::int32_t>& allowed) const
{
  std::int32_t best = Outside;
  int count = 0;
  for (const auto& [m, n] : cover)
  {
    const bool ok = std::find(allowed.begin(), allowed.end(), m) != allowed.end();
    if (ok && (n > count || (n == count && m < best)))
    {
      best = m;
      count = n;
    }
  }
  return best;
}

std::size_t BoundaryEnhancement::MisassignedVoxels() const
{
  std::size_t wrong = 0;
  for (int t = 0; t < this->Topo.NumberOfSlots(); ++t)
  {
    wrong += this->Topo.Alive(t) ? this->Wrong[t] : 0;
  }
  return wrong;
}

bool BoundaryEnhancement::ImproveTet(int t, double floor, std::vector<int>& touched)
{
  if (this->Wrong[t] == 0)
  {
    return false;
  }
  std::vector<FlipCandidate> candidates(1);
  candidates[0].Old = { t };
  candidates[0].New = { { this->Topo.Tet(t), this->Topo.Material(t) } }; // relabelling
  FlipSelection interior;
  interior.Surface = false;
  ProposeFlips(this->Context, interior, t, candidates);

  struct Scored
  {
    int Gain;
    double Worst;
    std::size_t Index;
  };
  std::vector<Scored> scored;
  std::vector<std::vector<int>> newWrong(candidates.size());
  for (std::size_t c = 0; c < candidates.size(); ++c)
  {
    FlipCandidate& cand = candidates[c];
    std::vector<std::int32_t> allowed;
    int before = 0;
    for (int o : cand.Old)
    {
      allowed.push_back(this->Topo.Material(o));
      before += this->Wrong[o];
    }
    // The quality floor first: it is cheap, and the voxel counts of a candidate below it are
    // not needed (they cost a scan of each new tet's box, large on a coarse mesh).
    double worst = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < cand.New.size() && worst >= floor; ++i)
    {
      const auto& n = cand.New[i];
      worst = std::min(worst, this->Context.Quality(n.V[0], n.V[1], n.V[2], n.V[3]));
    }
    if (worst < floor)
    {
      continue;
    }
    int after = 0;
    for (auto& n : cand.New)
    {
      const Cover cover = this->CoverOf(n.V);
      const std::int32_t m = this->Dominant(cover, allowed);
      n.Material = m == Outside ? n.Material : m; // no voxel of a cavity label: keep
      newWrong[c].push_back(Misassigned(cover, n.Material));
      after += newWrong[c].back();
    }
    if (after < before)
    {
      scored.push_back({ before - after, worst, c });
    }
  }
  std::sort(scored.begin(),
    scored.end(),
    [](const Scored& a, const Scored& b)
    { return a.Gain != b.Gain ? a.Gain > b.Gain : a.Worst > b.Worst; });
  for (const Scored& s : scored)
  {
    const FlipCandidate& cand = candidates[s.Index];
    if (!this->Topo.IsValidReplacement(cand.Old, cand.New, SurfaceChange::None))
    {
      continue;
    }
    std::vector<NewTet> undo;
    std::vector<int> undoWrong, vertices;
    for (int o : cand.Old)
    {
      undo.push_back({ this->Topo.Tet(o), this->Topo.Material(o) });
      undoWrong.push_back(this->Wrong[o]);
      vertices.insert(vertices.end(), this->Topo.Tet(o).begin(), this->Topo.Tet(o).end());
    }
    std::sort(vertices.begin(), vertices.end());
    vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
    std::vector<int> slots = this->Topo.Replace(cand.Old, cand.New);
    if (!std::all_of(vertices.begin(),
          vertices.end(),
          [this](int v) { return this->Topo.MaterialsManifoldAt(v); }))
    {
      // It would pinch a material: restore (in new slots, so the other candidates of this
      // tet are stale and the tet is left as it was).
      slots = this->Topo.Replace(slots, undo);
      this->Quality.resize(this->Topo.NumberOfSlots());
      this->Wrong.resize(this->Topo.NumberOfSlots(), 0);
      for (std::size_t i = 0; i < slots.size(); ++i)
      {
        this->Wrong[slots[i]] = undoWrong[i];
      }
      for (int slot : slots)
      {
        const auto& v = this->Topo.Tet(slot);
        this->Quality[slot] = this->Context.Quality(v[0], v[1], v[2], v[3]);
      }
      return false;
    }
    this->Quality.resize(this->Topo.NumberOfSlots());
    this->Wrong.resize(this->Topo.NumberOfSlots(), 0);
    for (std::size_t i = 0; i < slots.size(); ++i)
    {
      const auto& v = this->Topo.Tet(slots[i]);
      this->Quality[slots[i]] = this->Context.Quality(v[0], v[1], v[2], v[3]);
      this->Wrong[slots[i]] = newWrong[s.Index][i];
    }
    touched = slots;
    return true;
  }
  return false;
}

std::size_t BoundaryEnhancement::Run(double qualityFloor, Progress* progress)
{
  if (this->Stopped)
  {
    return 0; // stopped during the first count
  }
  std::priority_queue<std::pair<int, int>> queue; // (misassigned voxels, -slot): worst first
  for (int t = 0; t < this->Topo.NumberOfSlots(); ++t)
  {
    if (this->Topo.Alive(t) && this->Wrong[t] > 0)
    {
      queue.push({ this->Wrong[t], -t });
    }
  }
  std::size_t changes = 0;
  const std::size_t budget = 4 * queue.size() + 1000;
  std::vector<int> touched;
  for (std::size_t pops = 0; !queue.empty() && pops < budget; ++pops)
  {
    if (progress && pops % 256 == 0 && progress->ShouldStop())
    {
      this->Stopped = true;
      break;
    }
    const int t = -queue.top().second;
    queue.pop();
    if (!this->Topo.Alive(t) || !this->ImproveTet(t, qualityFloor, touched))
    {
      continue;
    }
    ++changes;
    for (int s : touched)
    {
      if (this->Wrong[s] > 0)
      {
        queue.push({ this->Wrong[s], -s });
      }
    }
  }
  return changes;
}
} // namespace voxeltet
