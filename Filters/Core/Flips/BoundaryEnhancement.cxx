// BoundaryEnhancement (BoundaryEnhancement.h): the voxels of a tet are found by TetInside and
// ForVoxelsInTet (row by row, exact near faces); the constructor counts every tet's misassigned
// voxels in parallel, Run pops the worst tet and applies the best change (ImproveTet: Score the
// candidates, Apply, Store).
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
  this->Threads = ResolveThreads(threads);
  StopFlag stop(progress);
  this->Stopped = !ParallelFor(0,
    n,
    512,
    this->Threads,
    &stop,
    [&](std::int64_t lo, std::int64_t hi, int)
    {
      for (int t = int(lo); t < int(hi); ++t)
      {
        if (this->Topo.Alive(t))
        {
          this->Wrong[t] = Misassigned(
            voxeltet::CoverOf(this->Labels, this->Topo, this->Topo.Tet(t)), this->Topo.Material(t));
        }
      }
    });
}

namespace
{
/// The inside test of one tet (grid coordinates). The reference test is the sign of the four
/// sub-volumes (SignedVolume, c in place of p[f]). Each is affine in c: evaluate the plane of
/// face f instead, and fall back to the reference only when the plane value is within rounding
/// of zero (voxel centres on a face are common: the dual's vertices sit on the voxel lattice), so
/// the decisions are the reference's.
struct TetInside
{
  Vec3 P[4];
  double Sign = 1;                 // a rigid Direction may be a reflection: the tet's own sign
  Vec3 N[4];                       // inward normal (towards P[f]) of face f
  double Offset[4], RoundingOf[4]; // plane offset; |u| |w| 1e-9, bounds |N| and its rounding

  TetInside(const Vec3 (&p)[4])
  {
    std::copy(p, p + 4, this->P);
    this->Sign = SignedVolume(p[0], p[1], p[2], p[3]) >= 0 ? 1.0 : -1.0;
    for (int f = 0; f < 4; ++f)
    {
      const Vec3& a = p[TetFaces[f][0]];
      const Vec3 u = Sub(p[TetFaces[f][1]], a);
      const Vec3 w = Sub(p[TetFaces[f][2]], a);
      // Sub-volume = N.(x - a) / 6 up to sign.
      const Vec3 normal = Cross(u, w);
      this->N[f] = { -normal[0] * this->Sign, -normal[1] * this->Sign, -normal[2] * this->Sign };
      this->Offset[f] = -Dot(this->N[f], a);
      this->RoundingOf[f] = 1e-9 * std::sqrt(Dot(u, u) * Dot(w, w));
    }
  }
  bool OutsideFace(int f, const Vec3& c) const
  {
    const Vec3& n = this->N[f];
    const double value = n[0] * c[0] + n[1] * c[1] + n[2] * c[2] + this->Offset[f];
    const Vec3& a = this->P[TetFaces[f][0]];
    const double bound = this->RoundingOf[f] * (std::abs(c[0]) + std::abs(a[0]) + std::abs(c[1]) +
                                                 std::abs(a[1]) + std::abs(c[2]) + std::abs(a[2]));
    if (std::abs(value) > bound)
    {
      return value < 0;
    }
    Vec3 q[4] = { this->P[0], this->P[1], this->P[2], this->P[3] };
    q[f] = c;
    return this->Sign * SignedVolume(q[0], q[1], q[2], q[3]) < 0;
  }
  /// Along a row of voxels (centre `row` at i = 0) each plane value is affine in i. Per face f,
  /// the i where that value is below -2 x its largest rounding bound on the row fail the
  /// reference test of f (the plane value beats its bound), so the scan visits the tet, not its
  /// box (a flat tet of a coarse mesh has a box of many thousand voxels): Span narrows [from,
  /// to]. The i where it is at least +2 x that bound pass the test of f surely: [Sure[f][0],
  /// Sure[f][1]]. Only a voxel outside some face's sure range needs that face's test
  /// (OutsideFace), and most rows have none: a voxel centre within the rounding of a plane.
  struct Span
  {
    double From, To;         // the voxels that may be inside
    double SureFrom, SureTo; // those inside every face's sure range
    double Sure[4][2];       // per face
  };
  /// The rows' per-face constants (PrepareRows): the slope along a row and its inverse, the
  /// rounding bound's part that does not depend on the row and its factor for the row's |y| + |z|.
  double Slope[4], Inverse[4], SlackBase[4], SlackScale[4];
  void PrepareRows(double spacing, double farthest)
  {
    for (int f = 0; f < 4; ++f)
    {
      const Vec3& a = this->P[TetFaces[f][0]];
      this->SlackScale[f] = 2.0 * this->RoundingOf[f];
      this->SlackBase[f] =
        this->SlackScale[f] * (farthest + std::abs(a[0]) + std::abs(a[1]) + std::abs(a[2]));
      this->Slope[f] = this->N[f][0] * spacing;
      this->Inverse[f] = this->Slope[f] != 0 ? 1.0 / this->Slope[f] : 0.0;
    }
  }
  /// Narrows s (From, To: the box's row on entry) to the row's voxels that may be inside; false
  /// when the row misses the tet's planes moved out by their bounds altogether (a convex set:
  /// the rows of one slab that meet it are consecutive).
  bool NarrowRow(double y, double z, Span& s) const
  {
    double from = s.From, to = s.To;
    s.SureFrom = s.From;
    s.SureTo = s.To;
    const double yz = std::abs(y) + std::abs(z);
    for (int f = 0; f < 4; ++f)
    {
      const double slack = this->SlackBase[f] + this->SlackScale[f] * yz;
      const double plane = this->N[f][1] * y + this->N[f][2] * z + this->Offset[f];
      const double offset = plane + slack;
      const double sure = plane - slack;
      double* face = s.Sure[f];
      face[0] = s.From;
      face[1] = s.To;
      // Possibly inside where slope * i + offset >= 0, surely where slope * i + sure >= 0.
      if (this->Slope[f] > 0)
      {
        from = std::max(from, -offset * this->Inverse[f]);
        face[0] = std::max(face[0], std::ceil(-sure * this->Inverse[f]));
      }
      else if (this->Slope[f] < 0)
      {
        to = std::min(to, -offset * this->Inverse[f]);
        face[1] = std::min(face[1], std::floor(-sure * this->Inverse[f]));
      }
      else
      {
        to = offset < 0 ? -std::numeric_limits<double>::infinity() : to; // outside the plane
        face[1] = sure < 0 ? face[0] - 1 : face[1];
      }
      s.SureFrom = std::max(s.SureFrom, face[0]);
      s.SureTo = std::min(s.SureTo, face[1]);
    }
    s.From = std::ceil(from);
    s.To = std::floor(to);
    return from <= to;
  }
  /// Whether voxel i of the row (centre c) is inside: the tests of the faces it is not surely
  /// inside of (those of the others pass, their plane values beat their bounds).
  bool InsideRow(const Span& s, int i, const Vec3& c) const
  {
    for (int f = 0; f < 4; ++f)
    {
      if ((i < s.Sure[f][0] || i > s.Sure[f][1]) && this->OutsideFace(f, c))
      {
        return false;
      }
    }
    return true;
  }
};

/// Calls visit(material) for every voxel centre inside the tet until it returns false.
template<typename Visit>
void ForVoxelsInTet(const LabelGrid& labels, const TetCorners& corners, Visit visit)
{
  const GridGeometry& g = labels.Geometry;
  Vec3 p[4];
  Vec3 lo{ 1e300, 1e300, 1e300 }, hi{ -1e300, -1e300, -1e300 };
  for (int i = 0; i < 4; ++i)
  {
    p[i] = g.ToGrid(*corners[i]);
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
  TetInside inside(p);
  inside.PrepareRows(
    g.Spacing[0], std::max(std::abs(first[0] * g.Spacing[0]), std::abs(last[0] * g.Spacing[0])));
  for (int k = first[2]; k <= last[2]; ++k)
  {
    bool met = false; // a row of this slab met the tet
    for (int j = first[1]; j <= last[1]; ++j)
    {
      TetInside::Span row;
      row.From = first[0];
      row.To = last[0];
      const Vec3 start = g.Centre(0, j, k);
      if (!inside.NarrowRow(start[1], start[2], row))
      {
        if (met)
        {
          break; // the slab's rows beyond miss it too
        }
        continue;
      }
      met = true;
      if (!(row.From <= row.To))
      {
        continue;
      }
      const std::int32_t* material = labels.Material.data() + g.Index(0, j, k);
      const int from = static_cast<int>(row.From), to = static_cast<int>(row.To);
      // The sure range clamped to [from - 1, to + 1] (a face's bound may be far off the row).
      const double sure = std::min(row.SureFrom, row.To + 1);
      const int sureFrom = static_cast<int>(sure);
      const int sureTo = static_cast<int>(std::max(std::min(row.SureTo, row.To), sure - 1));
      // The voxels before the sure range, the sure ones, those after it: in the row's order.
      for (int i = from; i <= std::min(to, sureFrom - 1); ++i)
      {
        if (inside.InsideRow(row, i, g.Centre(i, j, k)) && !visit(material[i]))
        {
          return;
        }
      }
      for (int i = sureFrom; i <= std::min(to, sureTo); ++i)
      {
        if (!visit(material[i]))
        {
          return;
        }
      }
      for (int i = std::max(from, sureTo + 1); i <= to; ++i)
      {
        if (inside.InsideRow(row, i, g.Centre(i, j, k)) && !visit(material[i]))
        {
          return;
        }
      }
    }
  }
}
} // namespace

TetCorners CornersOf(const TetTopology& topo, const std::array<int, 4>& tet)
{
  return { &topo.Point(tet[0]), &topo.Point(tet[1]), &topo.Point(tet[2]), &topo.Point(tet[3]) };
}

VoxelCover CoverOf(const LabelGrid& labels, const TetTopology& topo, const std::array<int, 4>& tet)
{
  return CoverOf(labels, CornersOf(topo, tet));
}

VoxelCover CoverOf(const LabelGrid& labels, const TetCorners& corners)
{
  VoxelCover cover;
  ForVoxelsInTet(labels,
    corners,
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

std::array<int, 2> OwnAndOutside(const LabelGrid& labels, const TetCorners& corners, std::int32_t m)
{
  std::array<int, 2> n{ 0, 0 };
  ForVoxelsInTet(labels,
    corners,
    [&n, m](std::int32_t label)
    {
      n[0] += label == m;
      n[1] += label == Outside;
      return true;
    });
  return n;
}

bool CoversVoxelOf(const LabelGrid& labels,
  const TetTopology& topo,
  const std::array<int, 4>& tet,
  std::int32_t material)
{
  bool found = false;
  ForVoxelsInTet(labels,
    CornersOf(topo, tet),
    [&found, material](std::int32_t m)
    {
      found = m == material;
      return !found;
    });
  return found;
}

int BoundaryEnhancement::Misassigned(CoverView cover, std::int32_t material)
{
  int wrong = 0;
  for (const auto& [m, n] : cover)
  {
    wrong += m == material ? 0 : n;
  }
  return wrong;
}

std::int32_t BoundaryEnhancement::Dominant(CoverView cover,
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

std::vector<FlipCandidate> BoundaryEnhancement::Candidates(int t) const
{
  std::vector<FlipCandidate> candidates(1);
  candidates[0].Old = { t };
  candidates[0].New = { { this->Topo.Tet(t), this->Topo.Material(t) } }; // relabelling
  FlipSelection interior;
  interior.Surface = false;
  ProposeFlips(this->Context, interior, t, candidates);
  return candidates;
}

// The relabelling of tet t and the interior flips around it, each scored by the misassigned
// voxels it removes; applied best first, the first valid one that keeps the materials manifold.
bool BoundaryEnhancement::ImproveTet(int t, double floor, std::vector<int>& touched)
{
  if (this->Wrong[t] == 0)
  {
    return false;
  }
  std::vector<FlipCandidate> candidates = this->Candidates(t);
  std::vector<std::vector<int>> newWrong(candidates.size());
  for (const ScoredChange& s : this->Score(candidates, floor, newWrong))
  {
    const FlipCandidate& cand = candidates[s.Index];
    if (!this->Topo.IsValidReplacement(cand.Old, cand.New, SurfaceChange::None))
    {
      continue;
    }
    return this->Apply(cand, newWrong[s.Index], touched);
  }
  return false;
}

// The candidates above the quality floor that lower the misassigned voxels, best gain first
// (ties: the better worst quality). newWrong[c]: the misassigned voxels of c's new tets, whose
// materials become their dominant labels.
template<typename CoverFn>
std::vector<BoundaryEnhancement::ScoredChange> BoundaryEnhancement::ScoreWith(
  std::vector<FlipCandidate>& candidates,
  double floor,
  std::vector<std::vector<int>>& newWrong,
  CoverFn&& coverOf) const
{
  std::vector<ScoredChange> scored;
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
    // Stops once the candidate cannot gain (its new tets' materials matter only if it does).
    for (std::size_t i = 0; i < cand.New.size() && after < before; ++i)
    {
      NewTet& n = cand.New[i];
      const CoverView cover = coverOf(n.V);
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
    [](const ScoredChange& a, const ScoredChange& b)
    { return a.Gain != b.Gain ? a.Gain > b.Gain : a.Worst > b.Worst; });
  return scored;
}

std::vector<BoundaryEnhancement::ScoredChange> BoundaryEnhancement::Score(
  std::vector<FlipCandidate>& candidates,
  double floor,
  std::vector<std::vector<int>>& newWrong) const
{
  return this->ScoreWith(candidates,
    floor,
    newWrong,
    [this](const std::array<int, 4>& tet) { return this->CoverOf(tet); });
}

bool BoundaryEnhancement::Prefetch(const std::vector<int>& tets, double floor, Progress* progress)
{
  // Per tet the covers it found that Covers lacks (Covers is only read in the loop), filed
  // after the loop in tet order (a cover two tets found is the same either way). In blocks of
  // tets, so that the covers waiting to be filed stay a few MiB (all at once: aal N 5000's
  // peak 159 -> 164 MiB at 2 threads).
  constexpr std::size_t Block = 2048;
  StopFlag stop(progress);
  std::vector<std::vector<std::pair<std::array<int, 4>, Cover>>> found;
  for (std::size_t first = 0; first < tets.size(); first += Block)
  {
    const std::size_t count = std::min(Block, tets.size() - first);
    found.assign(count, {});
    ParallelFor(0,
      static_cast<std::int64_t>(count),
      16,
      this->Threads,
      &stop,
      [&](std::int64_t lo, std::int64_t hi, int)
      {
        for (std::int64_t k = lo; k < hi; ++k)
        {
          auto& own = found[k];
          const auto cover = [&](const std::array<int, 4>& tet) -> CoverView
          {
            const auto known = this->Covers.find(tet);
            if (known != this->Covers.end())
            {
              return this->View(known->second);
            }
            for (const auto& [key, c] : own)
            {
              if (key == tet)
              {
                return c;
              }
            }
            own.emplace_back(tet, voxeltet::CoverOf(this->Labels, this->Topo, tet));
            return own.back().second;
          };
          std::vector<FlipCandidate> candidates = this->Candidates(tets[first + k]);
          std::vector<std::vector<int>> newWrong(candidates.size());
          this->ScoreWith(candidates, floor, newWrong, cover);
        }
      });
    for (auto& own : found)
    {
      for (const auto& [key, c] : own)
      {
        const auto [at, fresh] = this->Covers.try_emplace(key, 0);
        if (fresh)
        {
          at->second = this->File(c);
        }
      }
    }
    if (stop.Requested())
    {
      return false;
    }
  }
  return true;
}

// Replaces the candidate's old tets by its new ones; restores them when a material would be
// pinched at one of their vertices (then false: in new slots, so the other candidates of this
// tet are stale and the tet is left as it was).
bool BoundaryEnhancement::Apply(const FlipCandidate& cand,
  const std::vector<int>& newWrong,
  std::vector<int>& touched)
{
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
  const bool manifold = std::all_of(
    vertices.begin(), vertices.end(), [this](int v) { return this->Topo.MaterialsManifoldAt(v); });
  if (!manifold)
  {
    slots = this->Topo.Replace(slots, undo);
  }
  this->Store(slots, manifold ? newWrong : undoWrong);
  if (manifold)
  {
    touched = slots;
  }
  return manifold;
}

// The quality and the misassigned voxels of new slots.
void BoundaryEnhancement::Store(const std::vector<int>& slots, const std::vector<int>& wrong)
{
  this->Quality.resize(this->Topo.NumberOfSlots());
  this->Wrong.resize(this->Topo.NumberOfSlots(), 0);
  for (std::size_t i = 0; i < slots.size(); ++i)
  {
    const auto& v = this->Topo.Tet(slots[i]);
    this->Quality[slots[i]] = this->Context.Quality(v[0], v[1], v[2], v[3]);
    this->Wrong[slots[i]] = wrong[i];
  }
}

std::size_t BoundaryEnhancement::Run(double qualityFloor, Progress* progress)
{
  if (this->Stopped)
  {
    return 0; // stopped during the first count
  }
  std::priority_queue<std::pair<int, int>> queue; // (misassigned voxels, -slot): worst first
  std::vector<int> queued;
  for (int t = 0; t < this->Topo.NumberOfSlots(); ++t)
  {
    if (this->Topo.Alive(t) && this->Wrong[t] > 0)
    {
      queue.push({ this->Wrong[t], -t });
      queued.push_back(t);
    }
  }
  if (this->Threads > 1)
  {
    // Few pops change the mesh (aal N 5000: 597 changes in 20424 pops), so the covers of the
    // queued tets' candidates on the mesh as it is are nearly all those the pops look up
    // (98 %): found in parallel first, the rest by the pops.
    if (!this->Prefetch(queued, qualityFloor, progress))
    {
      this->Stopped = true;
      return 0;
    }
  }
  std::vector<int>().swap(queued);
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
