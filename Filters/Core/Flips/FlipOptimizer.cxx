// FlipOptimizer::Run (FlipOptimizer.h) on a Session, one run's state: SetClasses, Enhance (the
// boundary enhancement), Optimise (rounds of QueuePass, FitSurface and SmoothingSweep), Finish.
// A queue pop tries, in order, TryFlips, TrySmoothing, TryPeel, TryLensPeel (LensPeel.h),
// TryRelabel (InterfaceRelabel.h) and TryRelocate (VertexRelocation.h).
#include "Flips/FlipOptimizer.h"

#include "Common/Parallel.h"
#include "Flips/BoundaryEnhancement.h"
#include "Flips/FastQuality.h"
#include "Flips/FlipOptimizerInput.h"
#include "Flips/InterfaceRelabel.h"
#include "Flips/LensPeel.h"
#include "Flips/Smoothing.h"
#include "Flips/SurfaceFitting.h"
#include "Flips/SurfaceGuard.h"
#include "Flips/VertexRelocation.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>

namespace voxeltet
{
namespace
{
constexpr double NotQueued = -3.0; // below every rank (FastQuality.h)
/// Without given vertex classes, a surface patch turning by more than this (degrees, from its
/// mean normal) is taken for a sharp feature; a 90 degree edge turns by at least 45.
constexpr double SharpFeatureAngle = 40.0;
/// Tets below this fraction of TargetQuality may have their vertices relocated.
constexpr double RelocationFraction = 0.5;

/// One run's state: the mesh with adjacency, the quality cache and the queue steps.
class Session
{
public:
  Session(const FlipOptimizerParameters& p,
    const TetMesh& mesh,
    Progress& progress,
    FlipOptimizerResult& result)
    : P(p)
    , NumberOfThreads(ResolveThreads(p.NumberOfThreads))
    , Stop(&progress)
    , Topo(mesh, NumberOfThreads, &Stop)
    , Ctx{ Topo,
      p.Measure,
      std::clamp(p.MaximumRingSize, 3, 10),
      8,
      std::cos(std::clamp(p.CoplanarityTolerance, 0.0, 10.0) * M_PI / 180.0) }
    , Budget(Topo)
    , Areas(Topo)
    , Smoother(Topo, p.Measure, Q)
    , Relocation(Topo)
    , Prog(progress)
    , R(result)
  {
    if (this->Stop.Requested())
    {
      return; // stopped while building the adjacency: Run returns at once
    }
    // Every move, flip and peel from now on keeps the domain boundary free of
    // self-intersections, hence the mesh free of overlaps (SurfaceGuard.h).
    this->Topo.EnableSurfaceGuard();
    if (p.CoplanarityTolerance <= 0.0)
    {
      this->Ctx.CoplanarCosine = 1.0; // exact coplanarity
    }
    // Interface flips within the tolerance move volume: at most the budget of the dual's
    // (section 5).
    this->Ctx.Budget = &this->Budget;
    this->Ctx.Areas = &this->Areas;     // and the interface peels the pairs' areas
    this->Ctx.Classes = &this->Classes; // set by SetClasses before any queue
    this->Ctx.PeelCosine = p.RemoveBoundarySlivers
                             ? std::cos(std::clamp(p.BoundarySliverAngle, 0.0, 45.0) * M_PI / 180.0)
                             : 2.0;
    this->Target = RankOf(p.Measure, p.TargetQuality);
    this->RelocateBelow = RankOf(p.Measure, RelocationFraction * p.TargetQuality);
    this->Smoother.SetTarget(this->Target);
    this->Select.Interior = p.InteriorFlips;
    this->Select.Surface = p.BoundaryFlips;
    const int slots = this->Topo.NumberOfSlots();
    this->Q.resize(slots);
    this->ForEach(slots, 1024, [this](int t) { this->Q[t] = this->TetQuality(t); });
    this->Key.assign(this->Q.size(), NotQueued);
    this->Moves.assign(this->Topo.NumberOfPoints(), 0);
    // Bounded time whatever the mesh: every pop costs a bounded amount of work, and the pops of
    // the whole run are at most WorkPerTet per input tet (plus a constant for tiny meshes).
    this->R.WorkBudget = static_cast<std::size_t>(
      std::clamp(p.WorkPerTet, 1.0, 1e6) * static_cast<double>(slots) + 1000.0);
    this->WorkLeft = static_cast<long long>(this->R.WorkBudget);
    this->Ctx.Cached = &this->Q;
    // Kept from the input: sliding vertices project back onto the original surface and
    // curves, not onto the chords the moves, flips and peels make.
    this->Model.Capture(this->Topo,
      p.Smoothing && p.SmoothBoundaryVertices,
      p.Smoothing && p.SmoothCurveVertices,
      this->NumberOfThreads,
      &this->Stop);
    this->Smoother.SetNormalDeviation(p.MaximumNormalDeviation);
  }

  /// The vertex classes and constraints (again after the enhancement: interfaces may move).
  /// False when stopped, here or while the constructor built the adjacency.
  bool SetClasses(const std::vector<std::uint8_t>* given)
  {
    if (this->Stopped())
    {
      return this->Abort("while setting up the mesh");
    }
    this->Classes = DeriveVertexClasses(this->Topo, given, this->NumberOfThreads, &this->Stop);
    if (!given)
    {
      // Without the mesher's classes, the curves of the surface are unknown (the derived class
      // sees only labels): keep the vertices of sharp patches, such as a cube's edges, fixed.
      this->Model.DropSharpPatches(SharpFeatureAngle);
    }
    this->Constraints.resize(this->Classes.size());
    this->ForEach(this->Topo.NumberOfPoints(),
      256,
      [this](int v) { this->Constraints[v] = this->ConstraintOf(v); });
    return !this->Stopped() || this->Abort("while setting up the mesh");
  }

  /// True once the user asked to stop (a parallel loop of the set-up then skipped its rest).
  bool Stopped() const { return this->Stop.Requested(); }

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
  /// min(its star's worst, SurfaceFit::FloorFraction x TargetQuality).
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
      this->Model.Refresh(this->Topo, w);
      this->Constraints[w] = this->ConstraintOf(w);
    }
    this->R.SurfaceFitMoves += fit.Moved.size();
  }

  /// Paper 4.2.3 with the image: the boundary enhancement, then the classes again; from then
  /// on the peels know the image (Supported). False when stopped.
  bool Enhance(const LabelGrid& labels, const std::vector<std::uint8_t>* given);
  /// The rounds of (flip queue, surface fit, smoothing sweep) until the target, the round
  /// count, the work budget or no change. False when stopped.
  bool Optimise(SurfaceFit& fit, const std::vector<std::uint8_t>* given);
  /// The last fit, the stop reason of a spent budget, the output mesh and its measures.
  void Finish(SurfaceFit& fit, const std::vector<std::uint8_t>* given);

private:
  /// Paper 4.2.2: pop the worst tet, apply the flip with the best local worst quality, else
  /// smooth its vertices. Returns the number of operations (check Stopped() after it).
  std::size_t QueuePass(double base, double span);
  /// Smooths, worst first, every vertex of a tet below the target once; polls the stop flag
  /// every 256 vertices (check Stopped() after it).
  std::size_t SmoothingSweep();
  bool Abort(const char* when)
  {
    this->R.Reason = StopReason::Aborted;
    this->R.Message = std::string("aborted ") + when;
    return false;
  }
  /// body(i) for i in [0, n), in parallel chunks of `grain`; the workers poll the stop flag.
  template<class Body>
  void ForEach(int n, int grain, Body&& body)
  {
    ParallelFor(0,
      n,
      grain,
      this->NumberOfThreads,
      &this->Stop,
      [&](std::int64_t lo, std::int64_t hi, int)
      {
        for (int i = int(lo); i < int(hi); ++i)
        {
          body(i);
        }
      });
  }
  VertexConstraint ConstraintOf(int v) const
  {
    return this->Model.Compute(this->Topo, v, this->Classes[v]);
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
  bool TryRelabel(int t);
  bool TryRelocate(int t);

  const FlipOptimizerParameters& P;
  int NumberOfThreads = 1;
  StopFlag Stop;                     // polled by the workers of the parallel loops
  const LabelGrid* Labels = nullptr; // the image, for the boundary peel's voxel test
  double Target = 0;                 // rank of the target quality (FastQuality.h)
  TetTopology Topo;
  std::vector<double> Q;   // per slot quality
  std::vector<double> Key; // per slot key in the heap, NotQueued otherwise
  FlipContext Ctx;
  MaterialVolumeBudget Budget; // what the inexact surface flips may still move
  InterfaceAreaBudget Areas;   // the interface area the peels may still expose
  FlipSelection Select;
  VertexSmoother Smoother;
  RelocationBudget Relocation; // what the relocations may still move
  double RelocateBelow = 0;    // rank below which a tet's vertices may be relocated
  std::vector<std::uint8_t> Classes;
  std::vector<VertexConstraint> Constraints;
  ConstraintModel Model; // the input's surfaces and curves around the sliding vertices
  std::priority_queue<std::pair<double, int>,
    std::vector<std::pair<double, int>>,
    std::greater<std::pair<double, int>>>
    Heap;
  std::vector<FlipCandidate> Candidates;
  long long WorkLeft = 0;               // queue pops left for the whole run (WorkPerTet)
  std::vector<unsigned> Moves;          // per vertex: accepted moves (Supported's cache key)
  std::vector<unsigned> SupportStamp;   // per slot: the key of Support, 0 = none
  std::vector<std::uint8_t> Support;    // per slot: Supported(t)
  std::vector<std::uint8_t> Relabelled; // per slot: made by TryRelabel (never relabelled again)
  Progress& Prog;
  FlipOptimizerResult& R;
  bool BudgetHit = false; // a flip queue ran out of MaximumNumberOfIterations or WorkLeft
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
  const std::int32_t peeled = this->Topo.Material(cand.Old.front());
  if (cand.VolumeChange > 0.0 && cand.New.empty())
  {
    this->Areas.ChargePeel(this->Topo, cand.Old.front()); // its interface faces, before it goes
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
    // The surface around these vertices changed: their mobility may have too (a peel across
    // an interface puts its vertices on the domain boundary: their class may rise).
    for (int o : cand.Old)
    {
      for (int v : this->Topo.Tet(o))
      {
        this->Classes[v] = std::max(this->Classes[v], DeriveVertexClass(this->Topo, v));
        this->Constraints[v] = this->ConstraintOf(v);
      }
    }
  }
  if (cand.VolumeChange > 0.0 && cand.New.empty())
  {
    this->Budget.Charge(peeled, cand.VolumeChange); // a peel across an interface
  }
  else if (cand.VolumeChange > 0.0)
  {
    // An interface flip within the tolerance moved the lens from one side to the other (the
    // first and the last new tets are of the two sectors): both materials changed.
    this->Budget.Charge(cand.New.front().Material, cand.VolumeChange);
    this->Budget.Charge(cand.New.back().Material, cand.VolumeChange);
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

bool Session::TryLensPeel(int t)
{
  // The lens goes as a whole (LensPeel.h): its smallest breadth-first prefix from t that keeps
  // every material a 2-manifold and turns the surface by less than BoundarySliverAngle.
  if (!this->Select.Surface || this->Ctx.PeelCosine > 1.0)
  {
    return false;
  }
  const LensRemoval lens = FindLensPeel(this->Topo,
    this->Classes,
    t,
    std::clamp(this->P.BoundarySliverAngle, 0.0, 45.0),
    this->Ctx.PeelCosine);
  if (lens.Tets.empty())
  {
    return false;
  }
  std::vector<int> touched;
  for (int s : lens.Tets)
  {
    for (int f = 0; f < 4; ++f)
    {
      touched.push_back(this->Topo.Neighbor(s, f));
    }
  }
  for (int v : lens.Vertices)
  {
    this->Smoother.Touch(v);
  }
  this->Topo.Replace(lens.Tets, {});
  for (int s : touched)
  {
    if (s >= 0 && this->Topo.Alive(s))
    {
      this->Push(s);
    }
  }
  for (int v : lens.Vertices)
  {
    this->Constraints[v] = this->ConstraintOf(v);
  }
  ++this->R.Flips[static_cast<int>(FlipKind::LensPeel)];
  return true;
}

bool Session::TryRelabel(int t)
{
  // Section 5, interface slivers: t goes to its neighbour material B once (no way back), and
  // its vertices' classes drop by the labels they lost (a given class keeps its excess).
  // A surface change (with BoundaryFlips only); with CoplanarityTolerance 0 every material
  // keeps its volume exactly: no relabel.
  if (!this->P.RelabelInterfaceSlivers || !this->Select.Surface ||
      this->Ctx.CoplanarCosine >= 1.0 ||
      (t < static_cast<int>(this->Relabelled.size()) && this->Relabelled[t]))
  {
    return false;
  }
  const std::optional<std::int32_t> b = FindInterfaceRelabel(
    this->Topo, this->Budget, t, std::clamp(this->P.BoundarySliverAngle, 0.0, 45.0));
  if (!b)
  {
    return false;
  }
  const std::array<int, 4> tet = this->Topo.Tet(t);
  const std::int32_t a = this->Topo.Material(t);
  const double dv = std::abs(SignedVolume(this->Topo.Point(tet[0]),
    this->Topo.Point(tet[1]),
    this->Topo.Point(tet[2]),
    this->Topo.Point(tet[3])));
  std::array<int, 4> before{};
  for (int i = 0; i < 4; ++i)
  {
    before[i] = DeriveVertexClass(this->Topo, tet[i]);
  }
  FlipCandidate cand;
  cand.Kind = FlipKind::InterfaceRelabel;
  cand.Old = { t };
  cand.New = { { tet, *b } };
  this->Apply(cand, { this->Q[t] }); // counts it, pushes t's neighbours
  const int s = this->Topo.NumberOfSlots() - 1;
  this->Relabelled.resize(this->Topo.NumberOfSlots(), 0);
  this->Relabelled[s] = 1;
  this->Budget.Charge(a, dv);
  this->Budget.Charge(*b, dv);
  for (int i = 0; i < 4; ++i)
  {
    const int v = tet[i];
    const int c = this->Classes[v] + DeriveVertexClass(this->Topo, v) - before[i];
    this->Classes[v] = static_cast<std::uint8_t>(std::clamp(c, 0, 3));
    this->Model.Refresh(this->Topo, v);
    this->Constraints[v] = this->ConstraintOf(v);
    for (int n : this->Topo.VertexTets(v))
    {
      this->Push(n); // the vertex may move now: its star may improve
    }
  }
  return true;
}

bool Session::TryRelocate(int t)
{
  // The last resort: a constrained vertex of t moves freely, within the relocation budget;
  // with the image and its fit only (without the fit the surface vertices keep to the
  // input's surface), and none when the volumes are kept exactly.
  if (!this->P.Smoothing || !this->P.RelabelInterfaceSlivers || !this->Labels ||
      !this->P.FitSurface || this->Ctx.CoplanarCosine >= 1.0 || !(this->Q[t] < this->RelocateBelow))
  {
    return false;
  }
  for (int v : this->Topo.Tet(t))
  {
    // Junction-curve and corner vertices: a patch vertex slides already.
    if (this->Classes[v] < 2 || this->Constraints[v].Mobility == VertexConstraint::Free ||
        !this->Smoother.Relocate(
          v, [this, v](const Vec3& p) { return this->Relocation.Allows(this->Topo, v, p); }))
    {
      continue;
    }
    this->Relocation.Charge();
    ++this->Moves[v];
    ++this->R.VertexMoves;
    for (int s : this->Topo.VertexTets(v))
    {
      this->Push(s);
      for (int w : this->Topo.Tet(s))
      {
        this->Model.Refresh(this->Topo, w); // its surface or curve moved with v
        this->Constraints[w] = this->ConstraintOf(w);
      }
    }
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

std::size_t Session::QueuePass(double base, double span)
{
  this->Key.resize(this->Topo.NumberOfSlots(), NotQueued); // the enhancement may add slots
  this->Relocation.Refresh(this->Topo); // the fit and the flips changed the volumes
  for (int t = 0; t < this->Topo.NumberOfSlots(); ++t)
  {
    this->Push(t);
  }
  const double initial = static_cast<double>(std::max<std::size_t>(1, this->Heap.size()));
  std::size_t operations = 0;
  long long pops = 0;
  if (this->Stop.Poll())
  {
    return operations;
  }
  while (!this->Heap.empty())
  {
    if (pops >= this->P.MaximumNumberOfIterations || this->WorkLeft <= 0)
    {
      this->BudgetHit = true;
      break;
    }
    --this->WorkLeft;
    if (++pops % 256 == 0)
    {
      if (this->Stop.Poll())
      {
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
    operations += this->TryFlips(t) || this->TrySmoothing(t) || this->TryPeel(t) ||
                  this->TryLensPeel(t) || this->TryRelabel(t) || this->TryRelocate(t);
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
  for (std::size_t i = 0; i < order.size(); ++i)
  {
    const int v = order[i].second;
    if (i % 256 == 255 && this->Stop.Poll())
    {
      break; // Optimise reports the stop
    }
    if (this->Smoother.Improve(v, this->Constraints[v]))
    {
      ++moves;
      ++this->Moves[v];
    }
  }
  this->R.VertexMoves += moves;
  return moves;
}

bool Session::Enhance(const LabelGrid& labels, const std::vector<std::uint8_t>* given)
{
  this->Prog.Report(0.0, "boundary enhancement");
  // Its first count of every tet's voxels polls the Progress per chunk, its queue every 256 pops.
  BoundaryEnhancement enhance(
    this->Topo, this->Q, this->Ctx, labels, this->NumberOfThreads, &this->Prog);
  this->R.MisassignedVoxelsBefore = enhance.MisassignedVoxels();
  this->R.EnhancementFlips = enhance.Run(this->WorstQuality(), &this->Prog);
  if (enhance.Aborted())
  {
    return this->Abort("during the boundary enhancement");
  }
  this->R.MisassignedVoxelsAfter = enhance.MisassignedVoxels();
  this->Labels = &labels;
  this->Relocation.SetImage(labels);
  return this->SetClasses(given); // the interfaces may have moved
}

bool Session::Optimise(SurfaceFit& fit, const std::vector<std::uint8_t>* given)
{
  const int rounds = this->P.Smoothing ? std::clamp(this->P.NumberOfSmoothingPasses, 0, 50) : 0;
  this->R.Reason = StopReason::Converged;
  if (fit.Active())
  {
    // A curve vertex the fit put on the target slides along the target's curve (section 5.1).
    this->Smoother.SetTargetProjection([this, &fit](int v, Vec3& p)
      { return fit.KeepOnTarget(this->Topo, v, p); },
      [&fit](int v, const Vec3& p) { fit.MarkOnTarget(v, p); });
  }
  for (int round = 0; round <= rounds; ++round)
  {
    this->R.Rounds = round + 1;
    const double span = 1.0 / (rounds + 1);
    std::size_t operations = this->QueuePass(round * span, span);
    if (this->Stopped())
    {
      return this->Abort("during the flip queue");
    }
    this->FitSurface(fit, given);
    if (this->WorstQuality() >= this->Target)
    {
      this->R.Reason = StopReason::TargetReached;
      break;
    }
    if (round == rounds || this->R.QueuePops >= this->R.WorkBudget)
    {
      break;
    }
    operations += this->SmoothingSweep();
    if (this->Stopped())
    {
      return this->Abort("during a smoothing sweep");
    }
    if (operations == 0)
    {
      break;
    }
  }
  return true;
}

void Session::Finish(SurfaceFit& fit, const std::vector<std::uint8_t>* given)
{
  this->FitSurface(fit, given); // after the last smoothing sweep
  FlipOptimizerResult& r = this->R;
  if (this->BudgetHit && r.Reason == StopReason::Converged)
  {
    r.Reason = StopReason::PassLimit;
  }
  if (r.QueuePops >= r.WorkBudget)
  {
    r.Reason = StopReason::PassLimit;
    r.Message = "the optimizer's work budget (" + std::to_string(r.WorkBudget) +
                " queue pops, WorkPerTet per input tet) ran out: the mesh is valid but "
                "not optimised to convergence";
  }
  r.SurfaceRefusals = this->Topo.Guard()->Refusals();
  r.Mesh = this->Topo.ToMesh();
  // The final classes: those the relabels lowered (a given class keeps its excess only where
  // no relabel took it), raised where a peel exposed a vertex to more labels.
  r.VertexClasses.resize(this->Classes.size());
  for (int v = 0; v < this->Topo.NumberOfPoints(); ++v)
  {
    r.VertexClasses[v] = std::max(this->Classes[v], DeriveVertexClass(this->Topo, v));
  }
  r.After = SummarizeQuality(r.Mesh);
  this->Prog.Report(1.0, "flips");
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
  const FlipOptimizerParameters& p = this->Parameters;
  Session session(p, mesh, progress, result);
  // The surface fit's target: the given one, else the smooth surface of the labels (if any).
  SurfaceFit fit(
    p.FitSurface ? surface : nullptr, p.FitSurface ? labels : nullptr, p.SurfaceSmoothingScale);
  if (session.SetClasses(vertexClasses) &&
      (!labels || !p.BoundaryEnhancement || session.Enhance(*labels, vertexClasses)) &&
      session.Optimise(fit, vertexClasses))
  {
    session.Finish(fit, vertexClasses);
  }
  return result;
}
} // namespace voxeltet
