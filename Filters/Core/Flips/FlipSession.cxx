// FlipSession.h: the set-up of a run (the adjacency, the quality cache, the vertex classes and
// constraints, the surface fit's bookkeeping) and the steps a queue pop tries, in the order
// QueuePass tries them (FlipOptimizer.cxx).
#include "Flips/FlipSession.h"

#include "Flips/BoundaryEnhancement.h"
#include "Flips/EdgeContraction.h"
#include "Flips/FastQuality.h"
#include "Flips/InterfaceRelabel.h"
#include "Flips/LensPeel.h"
#include "Flips/SurfaceGuard.h"
#include "Flips/VolumeBalance.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace voxeltet
{
namespace flipsession
{
namespace
{
/// Without given vertex classes, a surface patch turning by more than this (degrees, from its
/// mean normal) is taken for a sharp feature; a 90 degree edge turns by at least 45.
constexpr double SharpFeatureAngle = 40.0;
/// Tets below this fraction of TargetQuality may have their vertices relocated.
constexpr double RelocationFraction = 0.5;
/// Tets below this fraction of TargetQuality may have an edge contracted (after the relocation
/// failed; section 5, contraction: measured against the fractions 0.15 and 0.3).
constexpr double ContractionFraction = 0.5;
/// The slides of a star below this fraction of TargetQuality are not held to their anchor
/// (KeepsAnchor, section 5, tips kept): they may rescue a bad tet.
constexpr double AnchorBarFraction = 0.25;
/// Tets below this fraction of TargetQuality may take a boundary 2-2 within the peel's turn,
/// the queue's last resort (section 5): at half the target, before the relabel, relocation and
/// contraction, it lowered the worst tet of meshes that had reached 15 deg (aal N 50000 19.87
/// -> 10.71 deg, JHU 1 mm N 5000 15.76 -> 13.16 deg).
constexpr double BoundaryFlipFraction = 0.25;
/// Tets below this fraction of TargetQuality (6 deg of the default 40) are rescued (section 5,
/// the rescue): their peels, relocations and contractions may misclassify voxels, each at most
/// the voxels of RescueStepTets of the mesh's mean tets, all of them together at most
/// RescueVoxelFraction of the domain's voxels (0.1 point of misclassification).
constexpr double RescueFraction = 0.15;
constexpr double RescueStepTets = 2.0;
constexpr double RescueVoxelFraction = 1e-3;
/// After the first queue pass the rescue takes the tets below this fraction (18 deg, the mean
/// sweep's floor), each step at most the voxels of RescueLateStepTets mean tets (section 5, the
/// rescue: at 0.3 the atlases' worst tets stopped at 12-15 deg, each with a move of a vertex to
/// 15-20 deg that misclassified 1-50 voxels while most of the run's allowance was left; at
/// 0.375 they stopped just above 15 deg, HarvardOxford N 5000 at 15.15).
constexpr double RescueLateFraction = 0.45;
constexpr double RescueLateStepTets = 1.0;
/// The first queue pass may spend the run's allowance down to this share of it: the rest is
/// the later rounds' (jhu189 N 5000's first pass left 34 of its 1771 voxels, and 10 tets below
/// 12 deg stayed; aal and HarvardOxford N 5000 left 30 % and 52 %).
constexpr double RescueLateShare = 0.25;
} // namespace

Session::Session(const FlipOptimizerParameters& p,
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
  , Contraction(Topo)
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
  this->ContractBelow = RankOf(p.Measure, ContractionFraction * p.TargetQuality);
  this->BoundaryFlipBelow = RankOf(p.Measure, BoundaryFlipFraction * p.TargetQuality);
  this->RescueBelow = RankOf(p.Measure, RescueFraction * p.TargetQuality);
  this->RescueLateBelow = RankOf(p.Measure, RescueLateFraction * p.TargetQuality);
  this->Smoother.SetTarget(this->Target);
  this->Smoother.SetAnchorBar(RankOf(p.Measure, AnchorBarFraction * p.TargetQuality));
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

bool Session::SetClasses(const std::vector<std::uint8_t>* given)
{
  if (this->Stopped())
  {
    return this->Abort("while setting up the mesh");
  }
  this->Classes = DeriveVertexClasses(this->Topo, given, this->NumberOfThreads, &this->Stop);
  if (given)
  {
    this->Given = *given; // a contraction's vertex takes the class of where it goes
  }
  else
  {
    // Without the mesher's classes, the curves of the surface are unknown (the derived class
    // sees only labels): keep the vertices of sharp patches, such as a cube's edges, fixed.
    this->Model.DropSharpPatches(SharpFeatureAngle);
  }
  if (this->Labels)
  {
    // After the enhancement: the vertices it put on a patch or a curve slide on it (Refresh
    // captures what a vertex did not have), the others on their surroundings as they are now.
    this->ForEach(
      this->Topo.NumberOfPoints(), 256, [this](int v) { this->Model.Refresh(this->Topo, v); });
  }
  this->Constraints.resize(this->Classes.size());
  this->ForEach(this->Topo.NumberOfPoints(),
    256,
    [this](int v) { this->Constraints[v] = this->ConstraintOf(v); });
  return !this->Stopped() || this->Abort("while setting up the mesh");
}

VertexConstraint Session::ConstraintOf(int v) const
{
  // Section 5, the constraint model: a vertex the mesher's class holds above what the mesh
  // shows around it (a curve vertex with two materials left, a patch vertex inside one) has no
  // curve or patch of that class to keep to; with the image (after the enhancement matched the
  // materials to the voxels) it moves as the mesh's class lets it (session 13, aal N 20000: 3
  // of the 9 tets below 12 deg had such a vertex). Without it a given class is the caller's
  // word: a given corner stays (TestFlipOptimizer).
  VertexConstraint c = this->Model.Compute(this->Topo, v, this->Classes[v]);
  if (c.Mobility == VertexConstraint::Fixed && this->Classes[v] > 0 && this->Labels)
  {
    const std::uint8_t derived = DeriveVertexClass(this->Topo, v);
    if (derived < this->Classes[v] && derived < 3)
    {
      c = this->Model.Compute(this->Topo, v, derived);
    }
  }
  return c;
}

double Session::WorstQuality() const
{
  double worst = std::numeric_limits<double>::infinity();
  for (int t = 0; t < this->Topo.NumberOfSlots(); ++t)
  {
    worst = this->Topo.Alive(t) ? std::min(worst, this->Q[t]) : worst;
  }
  return worst;
}

double Session::SurfaceFloor(bool last) const
{
  const double floor = SurfaceFit::FloorFraction * this->P.TargetQuality;
  if (!last)
  {
    return floor;
  }
  return std::min(
    this->P.TargetQuality, std::max(floor, ValueOfRank(this->P.Measure, this->WorstQuality())));
}

void Session::FitSurface(SurfaceFit& surface, const std::vector<std::uint8_t>* given, bool last)
{
  const SurfaceFittingResult fit = surface.Fit(this->Topo,
    given ? &this->Given : nullptr,
    this->P.Measure,
    this->SurfaceFloor(last),
    this->NumberOfThreads);
  this->AfterSurfaceMoves(fit.Moved, fit.Touched);
  this->R.SurfaceFitMoves += fit.Moved.size();
}

void Session::KeepNearDomain(const LabelGrid& labels)
{
  const Vec3& s = labels.Geometry.Spacing;
  this->Smoother.SetDomain(&labels, 2.0 * std::max({ s[0], s[1], s[2] }));
}

void Session::BalanceVolumes(const LabelGrid& labels)
{
  std::vector<std::uint8_t> classes(this->Topo.NumberOfPoints());
  for (int v = 0; v < this->Topo.NumberOfPoints(); ++v)
    classes[v] = std::max(this->Classes[v], DeriveVertexClass(this->Topo, v));
  VolumeBalanceParameters p;
  p.Measure = this->P.Measure;
  p.Floor = this->SurfaceFloor(true);
  const Vec3& s = labels.Geometry.Spacing;
  p.MaximumOffset = std::min({ s[0], s[1], s[2] });
  const VolumeBalanceResult balance =
    BalanceMaterialVolumes(this->Topo, MaterialVoxelVolumes(labels), classes, p);
  this->AfterSurfaceMoves(balance.Moved, balance.Touched);
  this->R.BalanceMoves = balance.Moved.size();
  this->R.VolumeErrorBefore = balance.ErrorBefore;
  this->R.VolumeErrorAfter = balance.ErrorAfter;
}

void Session::AfterSurfaceMoves(const std::vector<int>& moved, const std::vector<int>& touched)
{
  for (int v : moved)
  {
    ++this->Moves[v];
    for (int t : this->Topo.VertexTets(v))
      this->Q[t] = this->TetQuality(t);
  }
  for (int w : touched)
  {
    this->Smoother.Touch(w);
    this->Model.Refresh(this->Topo, w);
    this->Constraints[w] = this->ConstraintOf(w);
  }
}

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
  return this->ApplyBestCandidate();
}

bool Session::ApplyBestCandidate()
{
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
    // data (a spike of the dual, paper 4.2.3): it may go whatever the surface turn, and below
    // a quarter of the target whatever the budgets of the interface flips and peels (section
    // 5, boundary peel: of the 13 tets below 12 deg of aal and HarvardOxford N 20000, the area
    // budget refused 9 flat peels; at any quality the peels shortened the octant cube's
    // junction curves by 37 %, TestVertexConstraint).
    FlipContext context = this->Ctx;
    context.PeelCosine = -1.0;
    context.Unsupported = this->Q[t] < this->BoundaryFlipBelow;
    BoundaryPeel::Propose(context, t, this->Candidates);
    best = this->BestCandidate(q);
  }
  const int slack = this->Labels && this->Ctx.PeelCosine <= 1.0 ? this->RescueSlack(t) : 0;
  int loss = 0;
  if (best < 0 && slack > 0)
  {
    // Section 5, the rescue: a very bad tet may go whatever the turn and the budgets if that
    // misclassifies no more voxels than the rescue's allowance (of aal and HarvardOxford N
    // 5000's last tets below 6 deg, slivers with two domain-boundary faces, none had a peel
    // within the budgets).
    FlipContext context = this->Ctx;
    context.PeelCosine = -1.0;
    context.Unsupported = true;
    this->Candidates.clear();
    BoundaryPeel::Propose(context, t, this->Candidates);
    best = this->BestCandidate(q);
    loss = best < 0
             ? 0
             : ReplacementVoxelLoss(
                 *this->Labels, this->Topo, this->Candidates[best].Old, this->Candidates[best].New);
    best = loss <= slack ? best : -1;
  }
  if (best < 0)
  {
    return false;
  }
  this->RescueVoxels -= loss;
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

bool Session::TryBoundaryFlip(int t)
{
  // Section 5, boundary 2-2 within the turn: on the domain boundary TryFlips flips only exactly
  // coplanar faces, which the fit leaves nowhere. For a tet below BoundaryFlipBelow, faces
  // within the peel's turn (BoundarySliverAngle) may flip too, if no voxel more is
  // misclassified: the image judges the lens (a,b,c,d) the flip adds or removes.
  if (!this->Labels || !this->Select.Surface || this->Ctx.PeelCosine > 1.0 ||
      this->Ctx.CoplanarCosine >= 1.0 || !(this->Q[t] < this->BoundaryFlipBelow))
  {
    return false;
  }
  FlipContext context = this->Ctx;
  context.BoundaryCosine = this->Ctx.PeelCosine;
  this->Candidates.clear();
  SurfaceFlip::Propose(context, t, this->Candidates);
  const auto refused = [this](const FlipCandidate& c)
  {
    return c.Kind != FlipKind::Boundary22 ||
           !ReplacementKeepsVoxels(*this->Labels, this->Topo, c.Old, c.New);
  };
  this->Candidates.erase(std::remove_if(this->Candidates.begin(), this->Candidates.end(), refused),
    this->Candidates.end());
  return this->ApplyBestCandidate();
}

bool Session::TryRelabel(int t)
{
  // Section 5, interface slivers: t goes to its neighbour material B once (no way back), and
  // its vertices' classes drop by the labels they lost (a given class keeps its excess).
  // A surface change (with BoundaryFlips only); with CoplanarityTolerance 0 every material
  // keeps its volume exactly: no relabel.
  if (!this->P.RelabelInterfaceSlivers || !this->Select.Surface || this->Ctx.CoplanarCosine >= 1.0)
  {
    return false;
  }
  const double flat = std::clamp(this->P.BoundarySliverAngle, 0.0, 45.0);
  const bool relabelled = t < static_cast<int>(this->Relabelled.size()) && this->Relabelled[t];
  std::optional<std::int32_t> b =
    relabelled ? std::nullopt : FindInterfaceRelabel(this->Topo, this->Budget, t, flat);
  if (!b && this->Labels && this->Rescued(t) && !this->Supported(t))
  {
    // Section 5, the rescue: a very bad tet that covers no voxel of its material (a relabel
    // gave it one without its voxels: HarvardOxford N 5000's worst, 3.85 deg) goes to a
    // neighbour material whose voxels it covers, whatever the budget and its earlier relabel.
    b = FindInterfaceRelabel(this->Topo, this->Budget, t, flat, this->Labels);
  }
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
  const std::array<int, 4> before = this->DerivedClasses(tet);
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
  this->Reclassify(tet, before);
  return true;
}

std::array<int, 4> Session::DerivedClasses(const std::array<int, 4>& tet) const
{
  std::array<int, 4> classes{};
  for (int i = 0; i < 4; ++i)
  {
    classes[i] = DeriveVertexClass(this->Topo, tet[i]);
  }
  return classes;
}

void Session::Reclassify(const std::array<int, 4>& tet, const std::array<int, 4>& before)
{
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
}

bool Session::Relocates() const
{
  // With the image and its fit only (without the fit the surface vertices keep to the input's
  // surface), and none when the volumes are kept exactly.
  return this->P.Smoothing && this->P.RelabelInterfaceSlivers && this->Labels &&
         this->P.FitSurface && this->Ctx.CoplanarCosine < 1.0;
}

bool Session::LastResort(int t) const
{
  return this->Relocates() && this->Q[t] < this->RelocateBelow;
}

void Session::SetRescueVoxels(const LabelGrid& labels)
{
  const double voxels = static_cast<double>(labels.NumberOfDomainVoxels());
  this->RescueVoxels = static_cast<long long>(RescueVoxelFraction * voxels);
  this->RescueReserve = static_cast<long long>(RescueLateShare * this->RescueVoxels);
  int tets = 0;
  for (int t = 0; t < this->Topo.NumberOfSlots(); ++t)
  {
    tets += this->Topo.Alive(t) ? 1 : 0;
  }
  this->RescueStepVoxels = static_cast<int>(RescueStepTets * voxels / std::max(1, tets));
  this->RescueLateStepVoxels = static_cast<int>(RescueLateStepTets * voxels / std::max(1, tets));
}

bool Session::Rescued(int t) const
{
  // After the first queue pass the survivors are few (aal N 5000: 30 below 12 deg, 4731 in
  // the dual; 13 below 15 at the session-18 head): the rescue takes them up to
  // RescueLateFraction.
  return this->Q[t] < (this->R.Rounds > 1 ? this->RescueLateBelow : this->RescueBelow);
}

int Session::RescueSlack(int t) const
{
  const bool late = this->R.Rounds > 1;
  const int step = late ? this->RescueLateStepVoxels : this->RescueStepVoxels;
  const long long left = this->RescueVoxels - (late ? 0 : this->RescueReserve);
  return this->Rescued(t) ? static_cast<int>(std::clamp<long long>(left, 0, step)) : 0;
}

bool Session::TryRelocate(int t)
{
  // The last resort: a constrained vertex of t moves freely, within the relocation budget
  // (for a very bad tet, with the rescue's allowance).
  if (!this->LastResort(t))
  {
    return false;
  }
  this->Relocation.AllowVoxelLoss(this->RescueSlack(t));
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
    this->RescueVoxels -= this->Relocation.LastVoxelLoss();
    this->Relocation.AllowVoxelLoss(0);
    ++this->Moves[v];
    ++this->R.VertexMoves;
    for (int s : this->Topo.VertexTets(v))
    {
      this->Push(s);
    }
    this->RefreshStar(v);
    return true;
  }
  this->Relocation.AllowVoxelLoss(0);
  return false;
}

void Session::RefreshStar(int v)
{
  // A vertex is in several of v's tets: refreshed once (Refresh and ConstraintOf read the mesh
  // only, so the order and the repeats do not matter).
  std::vector<int> star;
  for (int s : this->Topo.VertexTets(v))
  {
    for (int w : this->Topo.Tet(s))
    {
      if (std::find(star.begin(), star.end(), w) == star.end())
      {
        star.push_back(w);
        this->Model.Refresh(this->Topo, w); // its surface or curve moved with v
        this->Constraints[w] = this->ConstraintOf(w);
      }
    }
  }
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
} // namespace flipsession
} // namespace voxeltet
