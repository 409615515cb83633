#include "Flips/FlipOptimizer.h"

#include "Common/MeshValidity.h"
#include "Flips/BoundaryEnhancement.h"
#include "Flips/FastQuality.h"
#include "Flips/Smoothing.h"
#include "Flips/SurfaceFitting.h"
#include "Flips/SurfaceGuard.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>

#include <omp.h>

namespace voxeltet
{
namespace
{
constexpr double NotQueued = -3.0; // below every rank (FastQuality.h)
/// Without given vertex classes, a surface patch turning by more than this (degrees, from its
/// mean normal) is taken for a sharp feature; a 90 degree edge turns by at least 45.
constexpr double SharpFeatureAngle = 40.0;

/// One run's state: the mesh with adjacency, the quality cache and the queue steps.
class Session
{
public:
  Session(const FlipOptimizerParameters& p,
    const TetMesh& mesh,
    Progress& progress,
    FlipOptimizerResult& result)
    : P(p)
    , NumberOfThreads(
        std::clamp(p.NumberOfThreads > 0 ? p.NumberOfThreads : omp_get_max_threads(), 1, 1024))
    , Topo(mesh, NumberOfThreads)
    , Ctx{ Topo,
      p.Measure,
      std::clamp(p.MaximumRingSize, 3, 10),
      8,
      std::cos(std::clamp(p.CoplanarityTolerance, 0.0, 10.0) * M_PI / 180.0) }
    , Smoother(Topo, p.Measure, Q)
    , Prog(progress)
    , R(result)
  {
    // Every move, flip and peel from now on keeps the domain boundary free of
    // self-intersections, hence the mesh free of overlaps (SurfaceGuard.h).
    this->Topo.EnableSurfaceGuard();
    if (p.CoplanarityTolerance <= 0.0)
    {
      this->Ctx.CoplanarCosine = 1.0; // exact coplanarity
    }
    this->Ctx.PeelCosine = p.RemoveBoundarySlivers
                             ? std::cos(std::clamp(p.BoundarySliverAngle, 0.0, 45.0) * M_PI / 180.0)
                             : 2.0;
    this->Target = RankOf(p.Measure, p.TargetQuality);
    this->Smoother.SetTarget(this->Target);
    this->Select.Interior = p.InteriorFlips;
    this->Select.Surface = p.BoundaryFlips;
    const int threads = this->NumberOfThreads;
    const int slots = this->Topo.NumberOfSlots();
    this->Q.resize(slots);
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
    for (int t = 0; t < slots; ++t)
    {
      this->Q[t] = this->TetQuality(t);
    }
    this->Key.assign(this->Q.size(), NotQueued);
    this->Moves.assign(this->Topo.NumberOfPoints(), 0);
    // Bounded time whatever the mesh: every pop costs a bounded amount of work, and the pops of
    // the whole run are at most WorkPerTet per input tet (plus a constant for tiny meshes).
    this->R.WorkBudget = static_cast<std::size_t>(
      std::clamp(p.WorkPerTet, 1.0, 1e6) * static_cast<double>(slots) + 1000.0);
    this->WorkLeft = static_cast<long long>(this->R.WorkBudget);
    this->Ctx.Cached = &this->Q;
    if (p.Smoothing && p.SmoothBoundaryVertices)
    {
      // Kept from the input: sliding vertices project back onto the original surface, not
      // onto the chords the moves, flips and peels make.
      const int points = this->Topo.NumberOfPoints();
      this->Patches.resize(points);
#pragma omp parallel for schedule(dynamic, 256) num_threads(threads) if (threads > 1)
      for (int v = 0; v < points; ++v)
      {
        this->Patches[v] = SurfacePatch(this->Topo, v);
      }
    }
  }

  void SetClasses(const std::vector<std::uint8_t>* given)
  {
    this->Classes = DeriveVertexClasses(this->Topo, given, this->NumberOfThreads);
    if (!given)
    {
      // Without the mesher's classes, the curves of the surface are unknown (the derived class
      // sees only labels): keep the vertices of sharp patches, such as a cube's edges, fixed.
      for (auto& patch : this->Patches)
      {
        patch = IsSmoothPatch(patch, SharpFeatureAngle) ? patch : std::vector<SurfaceTriangle>{};
      }
    }
    this->Constraints.resize(this->Classes.size());
    const int points = this->Topo.NumberOfPoints();
#pragma omp parallel for schedule(dynamic, 256)                                                    \
  num_threads(this->NumberOfThreads) if (this->NumberOfThreads > 1)
    for (int v = 0; v < points; ++v)
    {
      this->Constraints[v] = this->ConstraintOf(v);
    }
  }

  TetTopology& Topology()
  {
    return this->Topo;
  }
  int Threads() const
  {
    return this->NumberOfThreads;
  }
  void SetLabels(const LabelGrid* labels)
  {
    this->Labels = labels;
  }
  const FlipContext& Context() const
  {
    return this->Ctx;
  }
  std::vector<double>& Qualities()
  {
    return this->Q;
  }

  double WorstQuality() const
  {
    double worst = std::numeric_limits<double>::infinity();
    for (int t = 0; t < this->Topo.NumberOfSlots(); ++t)
    {
      worst = this->Topo.Alive(t) ? std::min(worst, this->Q[t]) : worst;
    }
    return worst;
  }

  /// Section 5.1: the surface vertices onto the target (guarded moves); the quality cache,
  /// the smoother and the constraints follow (a sliding vertex slides on the fitted surface).
  /// Run calls it after each flip queue and after the last round; a move lowers no tet below
  /// min(its star's worst, TargetQuality), so the fit costs no quality the flips must repair.
  void FitSurface(SurfaceFit& surface, const std::vector<std::uint8_t>* given)
  {
    const SurfaceFittingResult fit =
      surface.Fit(this->Topo, given, this->P.Measure, this->P.TargetQuality, this->NumberOfThreads);
    for (int v : fit.Moved)
    {
      ++this->Moves[v];
      for (int t : this->Topo.VertexTets(v))
        this->Q[t] = this->TetQuality(t);
    }
    for (int w : fit.Touched)
    {
      this->Smoother.Touch(w);
      if (!this->Patches.empty() && !this->Patches[w].empty())
        this->Patches[w] = SurfacePatch(this->Topo, w);
      this->Constraints[w] = this->ConstraintOf(w);
    }
    this->R.SurfaceFitMoves += fit.Moved.size();
  }

  /// Paper 4.2.2: pop the worst tet, apply the flip with the best local worst quality, else
  /// smooth its vertices. Returns the number of operations; false in aborted on a stop request.
  std::size_t QueuePass(double base, double span, bool& aborted, bool& budgetHit);
  /// Smooths, worst first, every vertex of a tet below the target once.
  std::size_t SmoothingSweep();

private:
  VertexConstraint ConstraintOf(int v) const
  {
    return ComputeConstraint(
      this->Topo, v, this->Classes[v], this->Patches.empty() ? nullptr : &this->Patches[v]);
  }
  double TetQuality(int t) const
  {
    const auto& v = this->Topo.Tet(t);
    return this->Ctx.Quality(v[0], v[1], v[2], v[3]);
  }
  void Push(int t)
  {
    if (this->Topo.Alive(t) && this->Q[t] < this->Target && this->Key[t] != this->Q[t])
    {
      this->Key[t] = this->Q[t];
      this->Heap.push({ this->Q[t], t });
    }
  }
  int BestCandidate(std::vector<double>& bestQ) const;
  void Apply(const FlipCandidate& cand, const std::vector<double>& q);
  bool TryFlips(int t);
  bool TrySmoothing(int t);
  bool TryPeel(int t);
  /// Whether tet t covers a voxel of its own material (cached per slot).
  bool Supported(int t);
  bool TryLensPeel(int t);

  const FlipOptimizerParameters& P;
  int NumberOfThreads = 1;
  const LabelGrid* Labels = nullptr; // the image, for the boundary peel's voxel test
  double Target = 0;                 // rank of the target quality (FastQuality.h)
  TetTopology Topo;
  std::vector<double> Q;   // per slot quality
  std::vector<double> Key; // per slot key in the heap, NotQueued otherwise
  FlipContext Ctx;
  FlipSelection Select;
  VertexSmoother Smoother;
  std::vector<std::uint8_t> Classes;
  std::vector<VertexConstraint> Constraints;
  std::vector<std::vector<SurfaceTriangle>> Patches; // per vertex, the input's (sliding)
  std::priority_queue<std::pair<double, int>,
    std::vector<std::pair<double, int>>,
    std::greater<std::pair<double, int>>>
    Heap;
  std::vector<FlipCandidate> Candidates;
  long long WorkLeft = 0;             // queue pops left for the whole run (WorkPerTet)
  std::vector<unsigned> Moves;        // per vertex: accepted moves (Supported's cache key)
  std::vector<unsigned> SupportStamp; // per slot: the key of Support, 0 = none
  std::vector<std::uint8_t> Support;  // per slot: Supported(t)
  Progress& Prog;
  FlipOptimizerResult& R;
};

int Session::BestCandidate(std::vector<double>& bestQ) const
{
  int best = -1;
  double bestQuality = -1;
  std::vector<double> newQ;
  for (std::size_t c = 0; c < this->Candidates.size(); ++c)
  {
    const FlipCandidate& cand = this->Candidates[c];
    double oldWorst = std::numeric_limits<double>::infinity();
    for (int o : cand.Old)
    {
      oldWorst = std::min(oldWorst, this->Q[o]);
    }
    // Accepted only if the local worst quality rises (never lowers the mesh's worst); stop
    // evaluating at the first new tet that cannot beat that or the best candidate so far.
    const double bar = std::max(oldWorst, bestQuality);
    newQ.clear();
    double newWorst = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < cand.New.size() && newWorst > bar; ++i)
    {
      const auto& n = cand.New[i];
      newQ.push_back(this->Ctx.Quality(n.V[0], n.V[1], n.V[2], n.V[3]));
      newWorst = std::min(newWorst, newQ.back());
    }
    if (newWorst > bar && this->Topo.IsValidReplacement(cand.Old, cand.New, cand.Change))
    {
      best = static_cast<int>(c);
      bestQuality = newWorst;
      bestQ = newQ;
    }
  }
  return best;
}

void Session::Apply(const FlipCandidate& cand, const std::vector<double>& q)
{
  std::vector<int> touched; // the tets around the cavity, whose options changed
  for (int o : cand.Old)
  {
    for (int f = 0; f < 4; ++f)
    {
      touched.push_back(this->Topo.Neighbor(o, f));
    }
  }
  for (int o : cand.Old)
  {
    for (int v : this->Topo.Tet(o))
    {
      this->Smoother.Touch(v); // its star changes
    }
  }
  const std::vector<int> slots = this->Topo.Replace(cand.Old, cand.New);
  this->Q.resize(this->Topo.NumberOfSlots());
  this->Key.resize(this->Topo.NumberOfSlots(), NotQueued);
  for (std::size_t i = 0; i < slots.size(); ++i)
  {
    this->Q[slots[i]] = q[i];
  }
  touched.insert(touched.end(), slots.begin(), slots.end());
  for (int s : touched)
  {
    if (s >= 0)
    {
      this->Push(s);
    }
  }
  if (cand.Change != SurfaceChange::None || cand.Kind == FlipKind::Boundary44)
  {
    // The surface around these vertices changed: their mobility may have too.
    for (int o : cand.Old)
    {
      for (int v : this->Topo.Tet(o))
      {
        this->Constraints[v] = this->ConstraintOf(v);
      }
    }
  }
  ++this->R.Flips[static_cast<int>(cand.Kind)];
}

bool Session::TryFlips(int t)
{
  this->Candidates.clear();
  ProposeFlips(this->Ctx, this->Select, t, this->Candidates);
  std::vector<double> q;
  const int best = this->BestCandidate(q);
  if (best < 0)
  {
    return false;
  }
  this->Apply(this->Candidates[best], q);
  return true;
}

bool Session::TryPeel(int t)
{
  // Only a tet whose four vertices already lie on the surface: no vertex becomes exposed.
  const auto& tet = this->Topo.Tet(t);
  if (!this->Select.Surface ||
      std::any_of(tet.begin(), tet.end(), [this](int v) { return this->Classes[v] == 0; }))
  {
    return false;
  }
  this->Candidates.clear();
  BoundaryPeel::Propose(this->Ctx, t, this->Candidates);
  std::vector<double> q;
  int best = this->BestCandidate(q);
  if (best < 0 && this->Candidates.empty() && this->Labels && this->Ctx.PeelCosine <= 1.0 &&
      !this->Supported(t))
  {
    // With the image, a tet covering no voxel of its own material is not supported by the
    // data (a spike of the dual, paper 4.2.3): it may go whatever the surface turn.
    FlipContext context = this->Ctx;
    context.PeelCosine = -1.0;
    BoundaryPeel::Propose(context, t, this->Candidates);
    best = this->BestCandidate(q);
  }
  if (best < 0)
  {
    return false;
  }
  this->Apply(this->Candidates[best], q);
  return true;
}

bool Session::Supported(int t)
{
  // Cached per slot with the sum of the move counts of its vertices (a tet changes its voxels
  // only when a vertex moves; a replaced tet is a new slot).
  const auto& tet = this->Topo.Tet(t);
  const unsigned stamp =
    1u + this->Moves[tet[0]] + this->Moves[tet[1]] + this->Moves[tet[2]] + this->Moves[tet[3]];
  if (this->SupportStamp.size() < this->Q.size())
  {
    this->SupportStamp.resize(this->Q.size(), 0);
    this->Support.resize(this->Q.size(), 0);
  }
  if (this->SupportStamp[t] != stamp)
  {
    this->SupportStamp[t] = stamp;
    this->Support[t] = CoversVoxelOf(*this->Labels, this->Topo, tet, this->Topo.Material(t));
  }
  return this->Support[t] != 0;
}

namespace
{
/// Largest number of tets a lens peel removes at once (keeps it local).
constexpr std::size_t MaximumLensSize = 64;

Vec3 OutwardUnitNormal(const TetTopology& topo, int t, int f)
{
  const auto& v = topo.Tet(t);
  const Vec3& a = topo.Point(v[TetFaces[f][0]]);
  const Vec3& b = topo.Point(v[TetFaces[f][1]]);
  const Vec3& c = topo.Point(v[TetFaces[f][2]]);
  const Vec3 u{ b[0] - a[0], b[1] - a[1], b[2] - a[2] }, w{ c[0] - a[0], c[1] - a[1], c[2] - a[2] };
  Vec3 n{ u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0] };
  const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  return l > 0 ? Vec3{ n[0] / l, n[1] / l, n[2] / l } : Vec3{ 0, 0, 0 };
}
} // namespace

bool Session::TryLensPeel(int t)
{
  // A thin lens of flat tets whose vertices all lie on the surface (the dual meshes it where a
  // curved surface has few vertices, e.g. the torus' flat tops): no flip or move reaches inside
  // it, and a single tet cannot go without pinching the surface at its apex. The lens goes as a
  // whole (its smallest breadth-first prefix from t that keeps every material a 2-manifold and
  // turns the surface by less than BoundarySliverAngle).
  if (!this->Select.Surface || this->Ctx.PeelCosine > 1.0)
  {
    return false;
  }
  const std::int32_t material = this->Topo.Material(t);
  const double flat = std::clamp(this->P.BoundarySliverAngle, 0.0, 45.0);
  auto member = [&](int s)
  {
    if (s < 0 || !this->Topo.Alive(s) || this->Topo.Material(s) != material)
    {
      return false;
    }
    const auto& v = this->Topo.Tet(s);
    if (std::any_of(v.begin(), v.end(), [this](int x) { return this->Classes[x] == 0; }))
    {
      return false;
    }
    const TetTopology& g = this->Topo;
    return ComputeQuality(QualityMeasure::MinDihedral,
             g.Point(v[0]),
             g.Point(v[1]),
             g.Point(v[2]),
             g.Point(v[3])) < flat;
  };
  if (!member(t))
  {
    return false;
  }
  std::vector<int> lens{ t };
  for (std::size_t head = 0; head < lens.size() && lens.size() < MaximumLensSize; ++head)
  {
    for (int f = 0; f < 4 && lens.size() < MaximumLensSize; ++f)
    {
      const int n = this->Topo.Neighbor(lens[head], f);
      if (member(n) && std::find(lens.begin(), lens.end(), n) == lens.end())
      {
        lens.push_back(n);
      }
    }
  }
  // Per lens tet and face, once: the neighbour's place in the lens (-1: not in it), the
  // outward normal, and the largest -cos between it and a removed boundary face so far; the
  // prefixes k = 2, 3, ... then only add (O(lens^2) faces in all, not per prefix).
  const std::size_t size = lens.size();
  std::vector<std::array<int, 4>> place(size);
  std::vector<std::array<Vec3, 4>> normal(size);
  std::vector<std::array<double, 4>> best(size);
  std::size_t limit = size; // prefixes beyond a tet facing another material never pass
  for (std::size_t i = 0; i < size; ++i)
  {
    for (int f = 0; f < 4; ++f)
    {
      const int n = this->Topo.Neighbor(lens[i], f);
      const auto at = std::find(lens.begin(), lens.end(), n);
      place[i][f] = n >= 0 && at != lens.end() ? static_cast<int>(at - lens.begin()) : -1;
      normal[i][f] = OutwardUnitNormal(this->Topo, lens[i], f);
      best[i][f] = -1.0;
      if (n >= 0 && place[i][f] < 0 && this->Topo.Material(n) != material)
      {
        limit = std::min(limit, i); // an interface never becomes domain boundary
      }
    }
  }
  std::vector<Vec3> gone; // outward normals of the removed domain-boundary faces
  std::vector<int> removed, vertices;
  auto raise = [&](std::size_t i, int f, const Vec3& g)
  {
    const Vec3& e = normal[i][f];
    best[i][f] = std::max(best[i][f], -(g[0] * e[0] + g[1] * e[1] + g[2] * e[2]));
  };
  for (std::size_t k = 1; k <= limit; ++k)
  {
    // Tet k-1 joins the prefix: its boundary faces are removed too.
    const std::size_t added = k - 1;
    const std::size_t before = gone.size();
    for (int f = 0; f < 4; ++f)
    {
      if (this->Topo.Neighbor(lens[added], f) < 0)
      {
        gone.push_back(normal[added][f]);
      }
    }
    for (std::size_t i = 0; i < added; ++i)
    {
      for (int f = 0; f < 4; ++f)
      {
        for (std::size_t g = before; g < gone.size(); ++g)
        {
          raise(i, f, gone[g]);
        }
      }
    }
    for (int f = 0; f < 4; ++f)
    {
      for (const Vec3& g : gone)
      {
        raise(added, f, g);
      }
    }
    removed.insert(std::lower_bound(removed.begin(), removed.end(), lens[added]), lens[added]);
    vertices.insert(
      vertices.end(), this->Topo.Tet(lens[added]).begin(), this->Topo.Tet(lens[added]).end());
    if (k < 2 || gone.empty())
    {
      continue;
    }
    // Faces exposed: towards a tet outside the prefix (of the same material, by the limit);
    // each must face near the direction of a removed boundary face (new outward normal: the
    // opposite).
    bool ok = true;
    for (std::size_t i = 0; i < k && ok; ++i)
    {
      for (int f = 0; f < 4 && ok; ++f)
      {
        const bool exposed = this->Topo.Neighbor(lens[i], f) >= 0 &&
                             (place[i][f] < 0 || place[i][f] >= static_cast<int>(k));
        ok = !exposed || best[i][f] >= this->Ctx.PeelCosine;
      }
    }
    if (!ok)
    {
      continue;
    }
    std::sort(vertices.begin(), vertices.end());
    vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
    if (!std::all_of(vertices.begin(),
          vertices.end(),
          [&](int v) { return this->Topo.MaterialsManifoldAt(v, removed); }))
    {
      continue;
    }
    std::vector<int> touched;
    for (int s : removed)
    {
      for (int f = 0; f < 4; ++f)
      {
        touched.push_back(this->Topo.Neighbor(s, f));
      }
    }
    for (int v : vertices)
    {
      this->Smoother.Touch(v);
    }
    this->Topo.Replace(removed, {});
    for (int s : touched)
    {
      if (s >= 0 && this->Topo.Alive(s))
      {
        this->Push(s);
      }
    }
    for (int v : vertices)
    {
      this->Constraints[v] = this->ConstraintOf(v);
    }
    ++this->R.Flips[static_cast<int>(FlipKind::LensPeel)];
    return true;
  }
  return false;
}

bool Session::TrySmoothing(int t)
{
  if (!this->P.Smoothing)
  {
    return false;
  }
  bool moved = false;
  const std::array<int, 4> tet = this->Topo.Tet(t);
  for (int v : tet)
  {
    if (this->Smoother.Improve(v, this->Constraints[v]))
    {
      moved = true;
      ++this->Moves[v];
      ++this->R.VertexMoves;
      for (int s : this->Topo.VertexTets(v))
      {
        this->Push(s);
      }
    }
  }
  return moved;
}

std::size_t Session::QueuePass(double base, double span, bool& aborted, bool& budgetHit)
{
  this->Key.resize(this->Topo.NumberOfSlots(), NotQueued); // the enhancement may add slots
  for (int t = 0; t < this->Topo.NumberOfSlots(); ++t)
  {
    this->Push(t);
  }
  const double initial = static_cast<double>(std::max<std::size_t>(1, this->Heap.size()));
  std::size_t operations = 0;
  long long pops = 0;
  if (this->Prog.ShouldStop())
  {
    aborted = true;
    return operations;
  }
  while (!this->Heap.empty())
  {
    if (pops >= this->P.MaximumNumberOfIterations || this->WorkLeft <= 0)
    {
      budgetHit = true;
      break;
    }
    --this->WorkLeft;
    if (++pops % 256 == 0)
    {
      if (this->Prog.ShouldStop())
      {
        aborted = true;
        return operations;
      }
      if (pops % 1024 == 0)
      {
        this->Prog.Report(base + span * std::min(1.0, pops / (4 * initial)), "flips");
      }
    }
    const auto [q, t] = this->Heap.top();
    this->Heap.pop();
    if (!this->Topo.Alive(t) || this->Key[t] != q || this->Q[t] != q)
    {
      continue; // stale entry: the tet died or its quality changed (re-pushed then)
    }
    this->Key[t] = NotQueued;
    operations +=
      this->TryFlips(t) || this->TrySmoothing(t) || this->TryPeel(t) || this->TryLensPeel(t);
  }
  this->R.QueuePops += static_cast<std::size_t>(pops);
  while (!this->Heap.empty())
  {
    this->Key[this->Heap.top().second] = NotQueued;
    this->Heap.pop();
  }
  return operations;
}

std::size_t Session::SmoothingSweep()
{
  std::vector<std::pair<double, int>> order; // (worst quality around, vertex)
  std::vector<double> worst(this->Topo.NumberOfPoints(), std::numeric_limits<double>::infinity());
  for (int t = 0; t < this->Topo.NumberOfSlots(); ++t)
  {
    if (this->Topo.Alive(t) && this->Q[t] < this->Target)
    {
      for (int v : this->Topo.Tet(t))
      {
        worst[v] = std::min(worst[v], this->Q[t]);
      }
    }
  }
  for (int v = 0; v < this->Topo.NumberOfPoints(); ++v)
  {
    if (std::isfinite(worst[v]) && this->Constraints[v].Mobility != VertexConstraint::Fixed)
    {
      order.push_back({ worst[v], v });
    }
  }
  std::sort(order.begin(), order.end());
  std::size_t moves = 0;
  for (const auto& [q, v] : order)
  {
    if (this->Smoother.Improve(v, this->Constraints[v]))
    {
      ++moves;
      ++this->Moves[v];
    }
  }
  this->R.VertexMoves += moves;
  return moves;
}

bool ValidateInput(const TetMesh& mesh,
  const std::vector<std::uint8_t>* classes,
  FlipOptimizerResult& result)
{
  ValidityOptions options;
  options.CheckOverlap = false;
  options.CheckMaterialBoundaries = false;
  options.RequireAllVerticesUsed = false;
  const ValidityReport report = CheckTetMesh(mesh, options);
  std::string problem;
  if (!mesh.Material.empty() && mesh.Material.size() != mesh.Tets.size())
  {
    problem = "the material array does not match the number of tets";
  }
  else if (classes && classes->size() != mesh.Points.size())
  {
    problem = "the vertex class array does not match the number of points";
  }
  else if (report.BadIndices + report.OverSharedFaces + report.MisorientedFaces > 0)
  {
    problem = "the input is not a conforming tet mesh: " + report.Summary();
  }
  if (!problem.empty())
  {
    result.Reason = StopReason::Error;
    result.Message = problem;
    return false;
  }
  return true;
}
} // namespace

FlipOptimizer::FlipOptimizer(const FlipOptimizerParameters& parameters)
  : Parameters(parameters)
{
}

FlipOptimizerResult FlipOptimizer::Run(const TetMesh& mesh,
  const std::vector<std::uint8_t>* vertexClasses,
  const LabelGrid* labels,
  Progress& progress,
  const SurfaceTarget* surface) const
{
  FlipOptimizerResult result;
  if (!ValidateInput(mesh, vertexClasses, result))
  {
    return result;
  }
  result.Before = SummarizeQuality(mesh);
  Session session(this->Parameters, mesh, progress, result);
  session.SetClasses(vertexClasses);
  const FlipOptimizerParameters& p = this->Parameters;
  if (labels && p.BoundaryEnhancement)
  {
    progress.Report(0.0, "boundary enhancement");
    BoundaryEnhancement enhance(
      session.Topology(), session.Qualities(), session.Context(), *labels, session.Threads());
    result.MisassignedVoxelsBefore = enhance.MisassignedVoxels();
    result.EnhancementFlips = enhance.Run(session.WorstQuality(), &progress);
    if (enhance.Aborted())
    {
      result.Reason = StopReason::Aborted;
      result.Message = "aborted during the boundary enhancement";
      return result;
    }
    result.MisassignedVoxelsAfter = enhance.MisassignedVoxels();
    session.SetClasses(vertexClasses); // the interfaces may have moved
    session.SetLabels(labels);
  }
  SurfaceFit fit(
    p.FitSurface ? surface : nullptr, p.FitSurface ? labels : nullptr, p.SurfaceSmoothingScale);
  bool aborted = false, budgetHit = false;
  const int rounds = p.Smoothing ? std::clamp(p.NumberOfSmoothingPasses, 0, 50) : 0;
  result.Reason = StopReason::Converged;
  for (int round = 0; round <= rounds; ++round)
  {
    result.Rounds = round + 1;
    const double span = 1.0 / (rounds + 1);
    std::size_t operations = session.QueuePass(round * span, span, aborted, budgetHit);
    if (aborted)
    {
      result.Reason = StopReason::Aborted;
      result.Message = "aborted during the flip queue";
      return result;
    }
    session.FitSurface(fit, vertexClasses);
    if (session.WorstQuality() >= RankOf(p.Measure, p.TargetQuality))
    {
      result.Reason = StopReason::TargetReached;
      break;
    }
    if (round == rounds || result.QueuePops >= result.WorkBudget)
    {
      break;
    }
    operations += session.SmoothingSweep();
    if (operations == 0)
    {
      break;
    }
  }
  session.FitSurface(fit, vertexClasses); // after the last smoothing sweep
  if (budgetHit && result.Reason == StopReason::Converged)
  {
    result.Reason = StopReason::PassLimit;
  }
  if (result.QueuePops >= result.WorkBudget)
  {
    result.Reason = StopReason::PassLimit;
    result.Message = "the optimizer's work budget (" + std::to_string(result.WorkBudget) +
                     " queue pops, WorkPerTet per input tet) ran out: the mesh is valid but "
                     "not optimised to convergence";
  }
  result.SurfaceRefusals = session.Topology().Guard()->Refusals();
  result.Mesh = session.Topology().ToMesh();
  result.VertexClasses = DeriveVertexClasses(session.Topology(), vertexClasses, session.Threads());
  result.After = SummarizeQuality(result.Mesh);
  progress.Report(1.0, "flips");
  return result;
}
} // namespace voxeltet
