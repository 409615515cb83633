// FlipOptimizer::Run (FlipOptimizer.h) on a Session (FlipSession.h), one run's state:
// SetClasses, Enhance (the boundary enhancement), Optimise (rounds of QueuePass, FitSurface and
// SmoothingSweep), Finish. A queue pop tries, in order, TryFlips, TrySmoothing, TryPeel,
// TryLensPeel (LensPeel.h), TryRelabel (InterfaceRelabel.h), TryRelocate (VertexRelocation.h),
// TryContract (EdgeContraction.h) and TryBoundaryFlip.
#include "Flips/FlipOptimizer.h"

#include "Flips/BoundaryEnhancement.h"
#include "Flips/FastQuality.h"
#include "Flips/FlipOptimizerInput.h"
#include "Flips/FlipSession.h"
#include "Flips/QualitySweep.h"
#include "Flips/SurfaceGuard.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <limits>

namespace voxeltet
{
namespace
{
/// The fractions of TargetQuality whose counts of tets below judge whether a flip queue still
/// progresses (Algorithm.md section 5, a stalled queue): 6 / 12 / 18 deg of the default 40,
/// the counts the quality summary reports.
constexpr double ProgressFractions[] = { 0.15, 0.3, 0.45 };
/// Windows in a row without progress that stop a pass.
constexpr int StalledWindows = 2;
/// A window of pops, as a fraction of the mesh's tets.
constexpr double WindowPerTet = 0.5;
/// A window progresses where the worst's gap to the target, or the bad tets' summed gap, fell
/// by this fraction of itself.
constexpr double DeficitProgress = 0.005;
/// The interior-only passes of the mean-quality sweep after the volume balance (Finish).
constexpr int FinalMeanPasses = 4;

/// A queue's progress: the worst rank and the tets below each ProgressFractions rank.
struct QueueProgress
{
  double Worst = std::numeric_limits<double>::infinity();
  double WorstGap = 0; // the target's rank less the worst
  std::array<std::size_t, std::size(ProgressFractions)> Below{};
  double Deficit = 0; // the summed rank gaps of the tets below the last fraction to it

  /// Whether this is better than before: a count fell, or the worst's gap to the target or
  /// the bad tets' summed gap fell by DeficitProgress of itself (a rise of the worst by a few
  /// thousandths of a degree, which the surface fit's moves make, is no progress).
  bool Beyond(const QueueProgress& before) const
  {
    bool fewer = false;
    for (std::size_t k = 0; k < this->Below.size(); ++k)
    {
      fewer = fewer || this->Below[k] < before.Below[k];
    }
    return fewer || this->WorstGap < (1.0 - DeficitProgress) * before.WorstGap ||
           this->Deficit < (1.0 - DeficitProgress) * before.Deficit;
  }
};

QueueProgress MeasureProgress(const TetTopology& topo,
  const std::vector<double>& q,
  const FlipOptimizerParameters& p)
{
  std::array<double, std::size(ProgressFractions)> ranks{};
  for (std::size_t k = 0; k < ranks.size(); ++k)
  {
    ranks[k] = RankOf(p.Measure, ProgressFractions[k] * p.TargetQuality);
  }
  QueueProgress progress;
  for (int t = 0; t < topo.NumberOfSlots(); ++t)
  {
    if (topo.Alive(t))
    {
      progress.Worst = std::min(progress.Worst, q[t]);
      for (std::size_t k = 0; k < ranks.size(); ++k)
      {
        progress.Below[k] += q[t] < ranks[k] ? 1 : 0;
      }
      progress.Deficit += std::max(0.0, ranks.back() - q[t]);
    }
  }
  progress.WorstGap = RankOf(p.Measure, p.TargetQuality) - progress.Worst;
  return progress;
}

/// The rounds after the first (Session::Optimise).
int SmoothingRounds(const FlipOptimizerParameters& p)
{
  return p.Smoothing ? std::clamp(p.NumberOfSmoothingPasses, 0, 50) : 0;
}

/// Section 5, a stalled queue: every window of pops (half a pop per tet, stale entries
/// included, as MaximumNumberOfIterations counts them) the queue's progress is measured;
/// StalledWindows of them in a row without progress stop the pass, at any worst and in every
/// round.
class StallWatch
{
public:
  StallWatch(const TetTopology& topo,
    const std::vector<double>& q,
    const FlipOptimizerParameters& p,
    long long tets)
    : Topo(topo)
    , Q(q)
    , P(p)
    , Window(std::max<long long>(1024, static_cast<long long>(WindowPerTet * tets)))
    , Before(MeasureProgress(topo, q, p))
  {
  }
  /// Whether the pass stops after `pops` pops.
  bool Stalled(long long pops)
  {
    if (pops == 0 || pops % this->Window != 0)
    {
      return false;
    }
    const QueueProgress now = MeasureProgress(this->Topo, this->Q, this->P);
    const bool still = !now.Beyond(this->Before);
    this->Windows = still ? this->Windows + 1 : 0;
    this->Before = now;
    return this->Windows == StalledWindows;
  }

private:
  const TetTopology& Topo;
  const std::vector<double>& Q;
  const FlipOptimizerParameters& P;
  long long Window;
  QueueProgress Before;
  int Windows = 0; // in a row without progress
};

/// Whether the mean-quality sweep runs (Session::Finish): where the mesh's worst is below the
/// fit's floor (stars the queue left locked), or where its worst is below midway between that
/// floor and the target and its mean ratio below SweepMeanBelow. A worst at the fit's floor is
/// one the floor holds there, and the sweep raises such a mesh's mean (the sandwich of
/// TestInterfaceFlips: 22.50 deg, mean Q4 0.813 without the sweep, 0.861 with it); a mesh
/// already above that mean gains little for its cost (the 512^3 phantom at 1 M vertices, worst
/// 22.50 deg, mean Q4 0.888: +0.03 for 2.5x the optimizer's CPU, 110 -> 278 s).
constexpr double SweepMeanBelow = 0.82;

bool SweepRuns(const FlipOptimizerParameters& p, double worst, const TetTopology& topo)
{
  if (worst < RankOf(p.Measure, SurfaceFit::FloorFraction * p.TargetQuality))
  {
    return true;
  }
  if (!(worst < RankOf(p.Measure, 0.5 * (SurfaceFit::FloorFraction + 1.0) * p.TargetQuality)))
  {
    return false;
  }
  double count = 0;
  const double sum = SumOfMeanRatios(topo, count);
  return count > 0 && sum < SweepMeanBelow * count;
}
} // namespace

namespace flipsession
{
std::size_t Session::QueuePass(double base, double span)
{
  this->Key.resize(this->Topo.NumberOfSlots(), NotQueued); // the enhancement may add slots
  this->Relocation.Refresh(this->Topo); // the fit and the flips changed the volumes
  this->Contraction.Refresh(this->Topo);
  long long tets = 0;
  for (int t = 0; t < this->Topo.NumberOfSlots(); ++t)
  {
    tets += this->Topo.Alive(t) ? 1 : 0;
    this->Push(t);
  }
  const double initial = static_cast<double>(std::max<std::size_t>(1, this->Heap.size()));
  std::size_t operations = 0;
  long long pops = 0;
  if (this->Stop.Poll())
  {
    return operations;
  }
  // Section 5, a stalled queue: the pops left would go to tets between the worst and the
  // target, whose gains the mean-quality sweep supersedes (they lower the mean meanwhile).
  StallWatch watch(this->Topo, this->Q, this->P, tets);
  while (!this->Heap.empty())
  {
    if (pops >= this->P.MaximumNumberOfIterations || this->WorkLeft <= 0)
    {
      this->BudgetHit = true;
      break;
    }
    if (watch.Stalled(pops))
    {
      ++this->R.StalledPasses;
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
                  this->TryLensPeel(t) || this->TryRelabel(t) || this->TryRelocate(t) ||
                  this->TryContract(t) || this->TryBoundaryFlip(t);
  }
  this->R.QueuePops += static_cast<std::size_t>(pops);
  this->Heap.Drain([this](const RankQueue::Entry& e) { this->Key[e.second] = NotQueued; });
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
  this->Relocation.KeepVoxels(); // section 5, the voxel test
  // A contraction moves a vertex all the way onto its neighbour: no reach, but the same
  // voxel test, on a budget of their own.
  this->Contraction.SetImage(labels, std::numeric_limits<double>::infinity());
  this->Contraction.KeepVoxels();
  this->SetRescueVoxels(labels);
  return this->SetClasses(given); // the interfaces may have moved
}

bool Session::Optimise(SurfaceFit& fit, const std::vector<std::uint8_t>* given)
{
  const int rounds = SmoothingRounds(this->P);
  this->R.Reason = StopReason::Converged;
  if (fit.Active())
  {
    // A curve vertex the fit put on the target slides along the target's curve (section 5.1).
    this->Smoother.SetTargetProjection([this, &fit](int v, Vec3& p)
      { return fit.KeepOnTarget(this->Topo, v, p); },
      [&fit](int v, const Vec3& p) { fit.MarkOnTarget(v, p); });
  }
  QueueProgress before; // after the last round's fit
  for (int round = 0; round <= rounds; ++round)
  {
    this->R.Rounds = round + 1;
    const double span = 1.0 / (rounds + 1);
    std::size_t operations = this->QueuePass(round * span, span);
    if (this->Stopped())
    {
      return this->Abort("during the flip queue");
    }
    // The last round's fit has no queue pass after it: it keeps the worst (SurfaceFloor).
    const bool last = round == rounds || this->R.QueuePops >= this->R.WorkBudget;
    this->FitSurface(fit, given, last);
    if (this->WorstQuality() >= this->Target)
    {
      this->R.Reason = StopReason::TargetReached;
      break;
    }
    // Section 5, rounds without progress: a round after the first (the rescue's bound rises
    // after it) that left the bad tets as they were (QueueProgress::Beyond, its pass stalled or
    // run out) ends the rounds when the mean-quality sweep follows (SweepRuns); the next rounds
    // would not raise the bad tets either, and the sweep supersedes their pops on the others
    // (JHU 2 mm N 5000: worst 20.31 deg and none below 18 deg from the first round's fit to
    // the fifth's, mean Q4 falling 0.758 -> 0.725, 62 % of the optimizer's time).
    const QueueProgress now = MeasureProgress(this->Topo, this->Q, this->P);
    const bool progressed =
      round == 0 || now.Beyond(before) || !SweepRuns(this->P, this->WorstQuality(), this->Topo);
    before = now;
    if (!progressed || last)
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
  // Section 5, mean quality: the sweep before the last fit (which places the moved surface
  // vertices back onto the target), after the balance along the target, then once more inside
  // the materials only. Not where the queue nearly reached the target (SweepRuns): there (the
  // 200^3 sphere at 37.8 deg) the sweep cost 5x the rest of the optimizer for +0.02 mean Q4
  // and lost 1.4 deg of the minimum.
  const bool sweep = SweepRuns(this->P, this->WorstQuality(), this->Topo);
  if (sweep)
  {
    this->RaiseMeanQuality(3, MeanSweep::BeforeFit);
  }
  this->FitSurface(fit, given, true); // after the last smoothing sweep; it keeps the worst
  if (this->P.BalanceVolumes && fit.Active() && fit.LabelImage())
  {
    this->BalanceVolumes(*fit.LabelImage());
  }
  if (sweep && fit.Active())
  {
    // The fit takes back part of the sweep's gain (its surface moves left the target): the
    // surface vertices move again, along the target only, each keeping its offset from it
    // (the fit's chord compensation, the balance's shift), on the voxel test and within the
    // volumes the balance left (section 5, mean quality; BENCHMARKS.md, session 22).
    constexpr int AlongTargetPasses = 2;
    fit.BeginSlides(this->Topo);
    this->Smoother.SetTargetFirst(true);
    this->RaiseMeanQuality(AlongTargetPasses, MeanSweep::AlongTarget);
    this->Smoother.SetTargetFirst(false);
    fit.EndSlides();
  }
  if (sweep)
  {
    // Inside the materials only: the surface stays where the fit and the balance put it.
    // FinalMeanPasses, not one: the stalled passes' pops no longer polish the tets near the
    // target, the sweep does (JHU 2 mm N 5000 with them: mean Q4 0.8198 with three passes here,
    // 0.8202 with four; BENCHMARKS.md, session 20).
    this->RaiseMeanQuality(FinalMeanPasses, MeanSweep::Interior);
  }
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
} // namespace flipsession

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
  return this->Optimise(mesh, nullptr, vertexClasses, labels, progress, surface);
}

FlipOptimizerResult FlipOptimizer::Run(TetMesh&& mesh,
  const std::vector<std::uint8_t>* vertexClasses,
  const LabelGrid* labels,
  Progress& progress,
  const SurfaceTarget* surface) const
{
  return this->Optimise(mesh, &mesh, vertexClasses, labels, progress, surface);
}

FlipOptimizerResult FlipOptimizer::Optimise(const TetMesh& mesh,
  TetMesh* release,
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
  flipsession::Session session(p, mesh, progress, result);
  if (release)
  {
    *release = TetMesh(); // the session's topology has it all
  }
  if (labels)
  {
    session.KeepNearDomain(*labels);
  }
  // The surface fit's target: the given one, else the smooth surface of the labels (if any).
  SurfaceFit fit(p.FitSurface ? surface : nullptr,
    p.FitSurface ? labels : nullptr,
    p.SurfaceSmoothingScale,
    ResolveThreads(p.NumberOfThreads));
  if (session.SetClasses(vertexClasses) &&
      (!labels || !p.BoundaryEnhancement || session.Enhance(*labels, vertexClasses)) &&
      session.Optimise(fit, vertexClasses))
  {
    session.Finish(fit, vertexClasses);
  }
  return result;
}
} // namespace voxeltet