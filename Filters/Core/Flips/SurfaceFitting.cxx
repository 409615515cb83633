// SurfaceFit::Fit (SurfaceFitting.h): sweeps over the surface vertices (Sweep), each projected
// onto its patch or curve in parallel, then moved serially by guarded steps (TryMove, and
// TryMoveRelaxed with Relax where the quality bound refuses one).
#include "Flips/SurfaceFitting.h"

#include "Common/MeshValidity.h"
#include "Common/Parallel.h"
#include "Flips/FastQuality.h"
#include "Flips/SurfaceFittingChords.h"
#include "Flips/TetTopology.h"
#include "Surface/SmoothLabelSurface.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace voxeltet
{
namespace
{
/// A surface vertex and where the target wants it.
struct Candidate
{
  int Vertex = -1;
  bool Found = false;
  bool OffCurve = false; // a curve vertex whose goal is off the target's curve (a chord offset)
  Vec3 Goal{ 0, 0, 0 };
  Vec3 OnCurve{ 0, 0, 0 }; // with OffCurve: the target curve's point itself
};

/// The guarded move of v to p: every tet of the star exactly positive and at least
/// min(current, floor), and the domain boundary still embedded. current: the star's worst rank
/// now (StarWorst; the same for every halving of one candidate).
bool TryMove(TetTopology& topo,
  QualityMeasure measure,
  double floorRank,
  int v,
  const Vec3& p,
  double current)
{
  const auto& tets = topo.VertexTets(v);
  // A star already below the floor may not get worse; the others may drop to the floor.
  const double least = std::min(current, floorRank);
  for (int t : tets)
  {
    if (!(RankWith(topo, measure, t, v, p) >= least))
    {
      return false;
    }
  }
  if (!StarStaysPositive(topo, v, p) || !topo.SurfaceStaysEmbedded(v, p))
  {
    return false;
  }
  topo.SetPoint(v, p);
  return true;
}

/// True when w lies inside one material (no domain-boundary face, one material around it): a
/// move of w that keeps its star positive keeps the mesh valid, without the surface guard.
bool IsFree(const TetTopology& topo, int w)
{
  const auto& tets = topo.VertexTets(w);
  if (tets.empty())
  {
    return false;
  }
  for (int t : tets)
  {
    const int own = topo.IndexOf(t, w);
    for (int f = 0; f < 4; ++f)
    {
      if (f != own && topo.Neighbor(t, f) < 0)
      {
        return false;
      }
    }
    if (topo.Material(t) != topo.Material(tets[0]))
    {
      return false;
    }
  }
  return true;
}

/// A vertex placed elsewhere than topo says (the relaxed move's trial place of the moving
/// vertex: no SetPoint, hence no surface-guard update, until the move is kept).
struct Moved
{
  int Vertex = -1;
  Vec3 Point{ 0, 0, 0 };
  const Vec3& At(const TetTopology& topo, int u) const
  {
    return u == this->Vertex ? this->Point : topo.Point(u);
  }
};

/// The rank of tet t with w at p and `other` at its place.
double RankWith(const TetTopology& topo,
  QualityMeasure measure,
  int t,
  int w,
  const Vec3& p,
  const Moved& other)
{
  const auto& tet = topo.Tet(t);
  const Vec3* q[4];
  for (int i = 0; i < 4; ++i)
  {
    q[i] = tet[i] == w ? &p : &other.At(topo, tet[i]);
  }
  return QualityRank(measure, *q[0], *q[1], *q[2], *q[3]);
}

/// The worst rank of w's star with w at p (and `other` at its place); worst: that tet. Stops
/// at the first tet at or below `stop` (then the rank returned is only known to be <= stop).
double StarWorst(const TetTopology& topo,
  QualityMeasure measure,
  int w,
  const Vec3& p,
  int& worst,
  const Moved& other = {},
  double stop = -std::numeric_limits<double>::infinity())
{
  double least = std::numeric_limits<double>::infinity();
  for (int t : topo.VertexTets(w))
  {
    const double r = RankWith(topo, measure, t, w, p, other);
    worst = r < least ? t : worst;
    least = std::min(least, r);
    if (!(least > stop))
    {
      break; // at or below `stop`: the caller needs no more
    }
  }
  return least;
}

/// Pattern search for free vertex w (`other` at its place): steps (a quarter of its shortest
/// edge, halved when no direction helps) along the normal of its worst tet's opposite face and
/// the six axes, each taken only if the star's worst rank rises. Moves w (SetPoint) and returns
/// true when it found better.
bool Relax(TetTopology& topo, QualityMeasure measure, int w, const Moved& other)
{
  Vec3 x = topo.Point(w);
  int worst = -1;
  double best = StarWorst(topo, measure, w, x, worst, other);
  double h = std::numeric_limits<double>::infinity();
  for (int t : topo.VertexTets(w))
    for (int u : topo.Tet(t))
      h = u == w ? h : std::min(h, Distance(x, other.At(topo, u)));
  const double smallest = h / 256;
  h /= 4;
  for (int step = 0; step < 32 && h > smallest; ++step)
  {
    const auto& tet = topo.Tet(worst);
    const int own = topo.IndexOf(worst, w);
    const Vec3& a = other.At(topo, tet[(own + 1) % 4]);
    Vec3 n =
      Cross(Sub(other.At(topo, tet[(own + 2) % 4]), a), Sub(other.At(topo, tet[(own + 3) % 4]), a));
    const double side = Dot(n, Sub(x, a)) < 0 ? -1.0 : 1.0;
    const double length = Norm(n);
    n = length > 0 ? Vec3{ side * n[0] / length, side * n[1] / length, side * n[2] / length }
                   : Vec3{ 0, 0, 0 };
    const Vec3 directions[7] = {
      n, { 1, 0, 0 }, { -1, 0, 0 }, { 0, 1, 0 }, { 0, -1, 0 }, { 0, 0, 1 }, { 0, 0, -1 }
    };
    bool improved = false;
    for (const Vec3& d : directions)
    {
      const Vec3 y = Axpy(h, d, x);
      int at = worst;
      // Only a trial above `best` matters: its tets are ranked until one is not (the worst
      // tet first, the likeliest to fail), then all of them for the new best.
      if (!(RankWith(topo, measure, worst, w, y, other) > best))
      {
        continue;
      }
      const double r = StarWorst(topo, measure, w, y, at, other, best);
      if (r > best)
      {
        best = r;
        x = y;
        worst = at;
        improved = true;
        break;
      }
    }
    h *= improved ? 1.0 : 0.5;
  }
  if (x == topo.Point(w))
  {
    return false;
  }
  topo.SetPoint(w, x);
  return true;
}

/// Every tet of `bound` exactly positive and at least its bound (with `other` at its place).
bool BoundsHold(const TetTopology& topo,
  QualityMeasure measure,
  const std::vector<std::pair<int, double>>& bound,
  const Moved& other)
{
  for (const auto& [t, b] : bound)
  {
    const auto& tet = topo.Tet(t);
    const Vec3 &a = other.At(topo, tet[0]), &c = other.At(topo, tet[1]),
               &d = other.At(topo, tet[2]), &e = other.At(topo, tet[3]);
    if (!(QualityRank(measure, a, c, d, e) >= b) || ExactOrientation(a, c, d, e) <= 0)
    {
      return false;
    }
  }
  return true;
}

/// Relax (in order) each of `free` (sorted), with `other` at its place, and whether every tet
/// of `bound` then holds its bound (BoundsHold). A tet is checked as soon as its last free
/// vertex relaxed: a refusal skips the relaxations after it, with the same answer.
bool RelaxedBoundsHold(TetTopology& topo,
  QualityMeasure measure,
  const std::vector<int>& free,
  const std::vector<std::pair<int, double>>& bound,
  const Moved& other)
{
  std::vector<std::vector<std::pair<int, double>>> stage(free.size() + 1);
  for (const auto& entry : bound)
  {
    int last = -1; // the position in free of the tet's last free vertex
    for (int u : topo.Tet(entry.first))
    {
      const auto it = std::lower_bound(free.begin(), free.end(), u);
      last = it != free.end() && *it == u ? std::max(last, int(it - free.begin())) : last;
    }
    stage[last + 1].push_back(entry);
  }
  bool ok = BoundsHold(topo, measure, stage[0], other);
  for (std::size_t i = 0; ok && i < free.size(); ++i)
  {
    Relax(topo, measure, free[i], other);
    ok = BoundsHold(topo, measure, stage[i + 1], other);
  }
  return ok;
}

/// The guarded move of v to p when the plain one (TryMove) falls below the quality bound: with
/// v at p, the free vertices of its tets that fall below relax (Relax), and the whole is kept
/// only if every star (v's and theirs) keeps its own bound, min(its worst, floor), with every
/// tet exactly positive, and v's move keeps the surface embedded (the free vertices, interior,
/// do not change what the guard sees, so it is asked last). relaxed: the free vertices that
/// moved (when accepted).
bool TryMoveRelaxed(TetTopology& topo,
  QualityMeasure measure,
  double floorRank,
  int v,
  const Vec3& p,
  double current,
  std::vector<int>& relaxed)
{
  relaxed.clear();
  int worst = -1;
  const double least = std::min(current, floorRank);
  std::vector<int> free;
  bool stuck = false; // a tet below the bound with no free vertex: no relaxation can lift it
  for (int t : topo.VertexTets(v))
  {
    const double r = RankWith(topo, measure, t, v, p);
    if (r == InvalidRank)
    {
      return false; // the guard needs v's faces non-degenerate at p
    }
    const std::size_t before = free.size();
    for (int w : topo.Tet(t))
      if (r < least && w != v && IsFree(topo, w))
        free.push_back(w);
    stuck = stuck || (r < least && free.size() == before);
  }
  std::sort(free.begin(), free.end());
  free.erase(std::unique(free.begin(), free.end()), free.end());
  if (free.empty() || stuck)
  {
    return false; // (stuck: BoundsHold would refuse it after the relaxations)
  }
  // Per tet of the stars: the bound of each star holding it.
  std::vector<std::pair<int, double>> bound;
  for (int t : topo.VertexTets(v))
    bound.emplace_back(t, least);
  for (int w : free)
  {
    const double own = std::min(StarWorst(topo, measure, w, topo.Point(w), worst), floorRank);
    for (int t : topo.VertexTets(w))
      bound.emplace_back(t, own);
  }
  std::vector<Vec3> saved;
  for (int w : free)
    saved.push_back(topo.Point(w));
  const Moved trial{ v, p };
  const bool ok =
    RelaxedBoundsHold(topo, measure, free, bound, trial) && topo.SurfaceStaysEmbedded(v, p);
  for (std::size_t i = 0; i < free.size(); ++i)
  {
    if (topo.Point(free[i]) != saved[i])
    {
      if (ok)
        relaxed.push_back(free[i]);
      else
        topo.SetPoint(free[i], saved[i]);
    }
  }
  if (ok)
  {
    topo.SetPoint(v, p);
  }
  return ok;
}

/// The surface vertices to fit in this sweep (ascending ids), with the materials around them:
/// not on the target already (onTarget); a corner only where exactly four materials meet, the
/// target's point where their four functions are equal (three equations, three unknowns).
/// Corners of five or more materials, and corners of the curves' topology (fewer than four
/// materials: a curve's end or kink), stay where they are.
std::vector<Candidate> SurfaceVertices(const TetTopology& topo,
  const std::vector<std::uint8_t>* classes,
  const std::vector<Vec3>* onTarget,
  const std::vector<char>& active,
  int threads,
  std::vector<std::vector<std::int32_t>>& materials)
{
  // Each vertex's materials in parallel, per chunk of ids; the chunks' lists joined in chunk
  // order keep the ids ascending.
  constexpr std::int64_t Chunk = 2048;
  const std::int64_t points = topo.NumberOfPoints();
  std::vector<std::vector<std::pair<int, std::vector<std::int32_t>>>> found(
    static_cast<std::size_t>((points + Chunk - 1) / Chunk));
  ParallelFor(0,
    points,
    Chunk,
    threads,
    nullptr,
    [&](std::int64_t lo, std::int64_t hi, int)
    {
      auto& own = found[static_cast<std::size_t>(lo / Chunk)];
      for (int v = static_cast<int>(lo); v < static_cast<int>(hi); ++v)
      {
        if (!active[v] || topo.VertexTets(v).empty() ||
            (onTarget && (*onTarget)[v] == topo.Point(v)))
        {
          continue;
        }
        std::vector<std::int32_t> around = MaterialsAround(topo, v);
        const bool corner = (classes && (*classes)[v] >= 3) || around.size() > 3;
        if (around.size() < 2 || (corner && around.size() != 4))
        {
          continue; // interior, or a corner with no target point
        }
        own.emplace_back(v, std::move(around));
      }
    });
  std::vector<Candidate> list;
  for (auto& own : found)
  {
    for (auto& [v, around] : own)
    {
      Candidate c;
      c.Vertex = v;
      list.push_back(c);
      materials.push_back(std::move(around));
    }
  }
  return list;
}

/// The goals of the sweep's candidates, in parallel (through the memo, if any).
void ProjectCandidates(const TetTopology& topo,
  const SurfaceTarget& target,
  const SurfaceFittingParameters& p,
  ProjectionMemo* memo,
  std::vector<Candidate>& list,
  const std::vector<std::vector<std::int32_t>>& materials)
{
  const int threads = ResolveThreads(p.NumberOfThreads);
  if (memo)
  {
    memo->Prepare(threads); // a sweep's memo
  }
  // The goals, then (their answers merged into the memo) the chord compensations, whose
  // triangle corners are mostly other candidates' points, answered from the memo.
  const std::vector<std::uint32_t> order = SpatialOrder(
    list.size(), p.Radius / 2, [&](std::size_t i) { return topo.Point(list[i].Vertex); });
  ParallelFor(0,
    static_cast<std::int64_t>(list.size()),
    64,
    threads,
    nullptr,
    [&](std::int64_t lo, std::int64_t hi, int thread)
    {
      for (std::int64_t k = lo; k < hi; ++k)
      {
        const std::uint32_t i = order[k];
        Candidate& c = list[i];
        const auto& m = materials[i];
        const Vec3& x = topo.Point(c.Vertex);
        c.Found = memo ? memo->Project(target, thread, m, x, p.Radius, c.Goal)
                       : ProjectOntoTarget(target, m, x, p.Radius, c.Goal);
      }
    });
  if (memo)
  {
    memo->Merge();
  }
  if (!p.CompensateChords)
  {
    return;
  }
  // The patch and curve vertices found on their target: a curve vertex's surface triangles cut
  // their chords as a patch vertex's do (Algorithm.md section 5.1). A corner stays on its
  // target point.
  std::vector<int> surface;
  std::vector<std::size_t> index;
  for (std::size_t i = 0; i < list.size(); ++i)
  {
    if (list[i].Found && materials[i].size() <= 3)
    {
      surface.push_back(list[i].Vertex);
      index.push_back(i);
    }
  }
  std::vector<Vec3> offsets;
  ChordCompensations(topo,
    target,
    p.Radius,
    p.MaximumOffset > 0 ? p.MaximumOffset : p.Radius / 16,
    threads,
    memo,
    surface,
    offsets);
  for (std::size_t k = 0; k < index.size(); ++k)
  {
    Candidate& c = list[index[k]];
    c.OnCurve = c.Goal;
    c.Goal = { c.Goal[0] + offsets[k][0], c.Goal[1] + offsets[k][1], c.Goal[2] + offsets[k][2] };
    c.OffCurve = materials[index[k]].size() == 3 && !(offsets[k] == Vec3{ 0, 0, 0 });
  }
}

/// The guarded move of v from `from` toward goal, halving the step: the halving accepted, or -1.
/// relaxed: the free vertices moved with it (empty when the move needed none); r (optional):
/// the fit's counts, which take them.
int GuardedApproach(TetTopology& topo,
  const SurfaceFittingParameters& p,
  double floorRank,
  int v,
  const Vec3& from,
  const Vec3& goal,
  double current,
  std::vector<int>& relaxed,
  SurfaceFittingResult* r)
{
  relaxed.clear();
  for (int attempt = 0; attempt <= std::max(0, p.Halvings); ++attempt)
  {
    const double alpha = std::ldexp(1.0, -attempt);
    const Vec3 to{ from[0] + alpha * (goal[0] - from[0]),
      from[1] + alpha * (goal[1] - from[1]),
      from[2] + alpha * (goal[2] - from[2]) };
    if (TryMove(topo, p.Measure, floorRank, v, to, current))
    {
      return attempt;
    }
    if (p.Relax && TryMoveRelaxed(topo, p.Measure, floorRank, v, to, current, relaxed))
    {
      if (r)
      {
        r->Moved.insert(r->Moved.end(), relaxed.begin(), relaxed.end());
        r->Relaxed += 1;
      }
      return attempt;
    }
    relaxed.clear();
  }
  return -1;
}

/// The goals of one fit: per vertex, its candidate of the first sweep that projected it.
struct FitGoals
{
  std::vector<int> Slot; // per vertex: its entry in Known, or -1
  std::vector<Candidate> Known;
};

/// The sweep's candidates with their goals: those a sweep before this one of the same fit
/// projected keep that goal (section 5.1: the later sweeps move the vertices the first left
/// short, toward the same goals); the others are projected (ProjectCandidates) and filed.
void SweepGoals(const TetTopology& topo,
  const SurfaceTarget& target,
  const SurfaceFittingParameters& p,
  ProjectionMemo* memo,
  FitGoals& goals,
  std::vector<Candidate>& list,
  std::vector<std::vector<std::int32_t>>& materials)
{
  std::vector<Candidate> fresh;
  std::vector<std::vector<std::int32_t>> freshMaterials;
  std::vector<std::size_t> where;
  for (std::size_t i = 0; i < list.size(); ++i)
  {
    const int slot = goals.Slot[list[i].Vertex];
    if (slot >= 0)
    {
      list[i] = goals.Known[slot];
      continue;
    }
    fresh.push_back(list[i]);
    freshMaterials.push_back(std::move(materials[i]));
    where.push_back(i);
  }
  if (fresh.empty())
  {
    return;
  }
  ProjectCandidates(topo, target, p, memo, fresh, freshMaterials);
  for (std::size_t k = 0; k < fresh.size(); ++k)
  {
    goals.Slot[fresh[k].Vertex] = static_cast<int>(goals.Known.size());
    goals.Known.push_back(fresh[k]);
    list[where[k]] = fresh[k];
  }
}

/// One sweep: projections in parallel (SweepGoals), then the guarded moves in vertex order.
/// Returns the number of vertices that moved.
std::size_t Sweep(TetTopology& topo,
  const SurfaceTarget& target,
  const std::vector<std::uint8_t>* classes,
  const SurfaceFittingParameters& p,
  std::vector<Vec3>* onTarget,
  ProjectionMemo* memo,
  const std::vector<char>& active,
  double floorRank,
  FitGoals& goals,
  SurfaceFittingResult& r,
  bool first)
{
  std::vector<std::vector<std::int32_t>> materials;
  std::vector<Candidate> list =
    SurfaceVertices(topo, classes, onTarget, active, ResolveThreads(p.NumberOfThreads), materials);
  SweepGoals(topo, target, p, memo, goals, list, materials);
  std::size_t moved = 0;
  std::vector<int> relaxed;
  for (const Candidate& c : list)
  {
    const Vec3 from = topo.Point(c.Vertex);
    if (!c.Found)
    {
      r.NotFound += first;
      if (onTarget)
      {
        (*onTarget)[c.Vertex] = from; // no target from here: skipped until moved
      }
      continue;
    }
    if (c.Goal == from)
    {
      if (onTarget && !c.OffCurve)
      {
        (*onTarget)[c.Vertex] = from;
      }
      continue;
    }
    int worst = -1;
    const double current = StarWorst(topo, p.Measure, c.Vertex, from, worst);
    int accepted =
      GuardedApproach(topo, p, floorRank, c.Vertex, from, c.Goal, current, relaxed, &r);
    // A curve vertex refused its compensated goal: the curve's point itself (the offset's star
    // may be the one that cannot rise; section 5.1).
    bool onCurve = !c.OffCurve;
    if (accepted < 0 && c.OffCurve)
    {
      accepted =
        GuardedApproach(topo, p, floorRank, c.Vertex, from, c.OnCurve, current, relaxed, &r);
      onCurve = true;
    }
    // Reached: skipped until something moves it again. Not a curve vertex off the curve: the
    // smoother would put it back on the target's curve (SurfaceFit::KeepOnTarget), and the
    // next fit places it again, as a slid patch vertex.
    if (accepted == 0 && onTarget && onCurve)
    {
      (*onTarget)[c.Vertex] = c.OffCurve ? c.OnCurve : c.Goal;
    }
    r.Reached += accepted == 0;
    r.Partial += accepted > 0;
    r.Refused += accepted < 0;
    if (accepted >= 0)
    {
      ++moved;
      r.Moved.push_back(c.Vertex);
    }
  }
  return moved;
}
} // namespace

int MoveSurfaceVertex(TetTopology& topo,
  const SurfaceFittingParameters& parameters,
  int v,
  const Vec3& goal,
  std::vector<int>& relaxed)
{
  const Vec3 from = topo.Point(v);
  int worst = -1;
  const double current = StarWorst(topo, parameters.Measure, v, from, worst);
  return GuardedApproach(topo,
    parameters,
    RankOf(parameters.Measure, parameters.Floor),
    v,
    from,
    goal,
    current,
    relaxed,
    nullptr);
}

SurfaceFittingResult FitSurfaceVertices(TetTopology& topo,
  const SurfaceTarget& target,
  const std::vector<std::uint8_t>* classes,
  const SurfaceFittingParameters& parameters,
  std::vector<Vec3>* onTarget,
  ProjectionMemo* memo)
{
  SurfaceFittingResult r;
  if (onTarget)
  {
    onTarget->resize(topo.NumberOfPoints(), Vec3{ std::nan(""), 0, 0 });
  }
  const double floorRank = RankOf(parameters.Measure, parameters.Floor);
  // The first sweep tries every surface vertex; the later ones those whose star changed.
  std::vector<char> active(topo.NumberOfPoints(), 1);
  FitGoals goals;
  goals.Slot.assign(topo.NumberOfPoints(), -1);
  for (int sweep = 0; sweep < std::max(1, parameters.Sweeps); ++sweep)
  {
    const std::size_t before = r.Moved.size();
    if (Sweep(topo,
          target,
          classes,
          parameters,
          onTarget,
          memo,
          active,
          floorRank,
          goals,
          r,
          sweep == 0) == 0)
    {
      break;
    }
    std::fill(active.begin(), active.end(), 0);
    for (std::size_t i = before; i < r.Moved.size(); ++i)
      for (int t : topo.VertexTets(r.Moved[i]))
        for (int w : topo.Tet(t))
          active[w] = 1;
  }
  std::sort(r.Moved.begin(), r.Moved.end());
  r.Moved.erase(std::unique(r.Moved.begin(), r.Moved.end()), r.Moved.end());
  for (int v : r.Moved)
    for (int t : topo.VertexTets(v))
      r.Touched.insert(r.Touched.end(), topo.Tet(t).begin(), topo.Tet(t).end());
  std::sort(r.Touched.begin(), r.Touched.end());
  r.Touched.erase(std::unique(r.Touched.begin(), r.Touched.end()), r.Touched.end());
  return r;
}

SurfaceFit::SurfaceFit(const SurfaceTarget* given, const LabelGrid* labels, double scale, int pool)
{
  if (!given && labels)
  {
    this->Own =
      std::make_unique<SmoothLabelSurface>(*labels, std::clamp(scale, 0.25, 3.0), true, pool);
    this->Labels = labels;
  }
  this->Target = given ? given : this->Own.get();
  const auto* implicit = dynamic_cast<const ImplicitSurface*>(this->Target);
  const Vec3 s =
    implicit ? implicit->Geometry().Spacing : (labels ? labels->Geometry.Spacing : Vec3{ 0, 0, 0 });
  this->Radius = 2.0 * std::max({ s[0], s[1], s[2] });
  // Half a voxel: at 1/8 the compensation was cut short on folded surfaces (aal N 20000: 7.88 %
  // of the voxels misclassified against 7.52 % at 1/2, the quality the same; section 5.1).
  this->Offset = std::min({ s[0], s[1], s[2] }) / 2;
}

SurfaceFit::~SurfaceFit() = default;

int SurfaceFit::KeepOnTarget(const TetTopology& topo, int v, Vec3& p)
{
  if (this->Sliding)
  {
    if (v >= static_cast<int>(this->Slides.size()) || !this->Slides[v])
    {
      return -1; // not on the target: it stays
    }
    Vec3 q;
    if (!ProjectOntoTarget(*this->Target, MaterialsAround(topo, v), p, this->Radius, q))
    {
      return -1;
    }
    p = Axpy(1.0, this->SlideOffset[v], q);
    return 1;
  }
  if (!this->Active() || v >= static_cast<int>(this->OnTarget.size()) ||
      !(this->OnTarget[v] == topo.Point(v)))
  {
    return 0;
  }
  const std::vector<std::int32_t> materials = MaterialsAround(topo, v);
  if (materials.size() != 3)
  {
    return 0;
  }
  Vec3 q;
  if (!ProjectOntoTarget(*this->Target, materials, p, this->Radius, q))
  {
    return -1;
  }
  p = q;
  return 1;
}

void SurfaceFit::BeginSlides(const TetTopology& topo)
{
  this->Sliding = this->Active();
  if (!this->Sliding)
  {
    return;
  }
  const int n = topo.NumberOfPoints();
  this->Slides.assign(n, 0);
  this->SlideOffset.assign(n, Vec3{ 0, 0, 0 });
  for (int v = 0; v < n; ++v)
  {
    if (topo.VertexTets(v).empty())
    {
      continue;
    }
    const std::vector<std::int32_t> materials = MaterialsAround(topo, v);
    Vec3 q;
    if ((materials.size() == 2 || materials.size() == 3) &&
        ProjectOntoTarget(*this->Target, materials, topo.Point(v), this->Radius, q))
    {
      this->Slides[v] = 1;
      this->SlideOffset[v] = Sub(topo.Point(v), q);
    }
  }
}

void SurfaceFit::EndSlides()
{
  this->Sliding = false;
  this->Slides.clear();
  this->SlideOffset.clear();
}

void SurfaceFit::MarkOnTarget(int v, const Vec3& p)
{
  if (this->Sliding)
  {
    return; // off the target by its offset: the next fit places it again
  }
  if (v < static_cast<int>(this->OnTarget.size()))
  {
    this->OnTarget[v] = p;
  }
}

SurfaceFittingResult SurfaceFit::Fit(TetTopology& topo,
  const std::vector<std::uint8_t>* classes,
  QualityMeasure measure,
  double floor,
  int threads)
{
  if (!this->Active())
  {
    return {};
  }
  SurfaceFittingParameters p;
  p.Measure = measure;
  p.Floor = floor;
  p.Radius = this->Radius;
  p.MaximumOffset = this->Offset;
  p.NumberOfThreads = threads;
  return FitSurfaceVertices(topo, *this->Target, classes, p, &this->OnTarget, &this->Memo);
}
} // namespace voxeltet
