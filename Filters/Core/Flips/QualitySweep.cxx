// QualitySweep.h: the mean-raising vertex moves (along the gradient of the star's summed mean
// ratio, through VertexSmoother::Step) and interior flips, both kept only where they keep the
// bad tets (KeepsTheBadTets).
#include "Flips/QualitySweep.h"

#include "Common/LabelGrid.h"
#include "Common/Parallel.h"
#include "Common/TetQuality.h"
#include "Common/Vec3.h"
#include "Flips/FastQuality.h"
#include "Flips/FlipSession.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <limits>
#include <optional>

namespace voxeltet
{
namespace
{
/// A move or a flip must raise the summed mean ratio by this much per tet it changes: above
/// rounding, and no creeping by tiny steps.
constexpr double MinimumGain = 1e-5;
/// The steps of a vertex move, in mean edge lengths of its star, longest first.
constexpr double StepLengths[] = { 0.2, 0.08, 0.03, 0.01 };
/// The flips are tried around tets below the mesh's mean ratio and below this one: around a
/// tet above it a flip raises the summed Q4 seven times less per try than around one at 0.7-0.8
/// (blobs 256^3, N 125000, the sweep's first pass: 0.0025 against 0.018 per try), and such tets
/// were 86 % of the tries there (the flips 85 % of the sweep's time for +0.005 of its +0.033
/// mean Q4). Below 0.8 the mean itself is the bound (the atlases: the same meshes). Before the
/// fit a tet with a surface vertex is still tried above it: the fit needs those flips (the
/// skull's vertices within 0.25 voxel of the iso-surface 94.4 % with them, 93.0 % without).
constexpr double FlipTriesBelow = 0.8;
/// The floor of the sweep (KeepsTheBadTets), as a fraction of TargetQuality: 18 deg of the
/// default 40, the highest of the three counts the summary reports (tets below 6, 12, 18 deg).
/// Measured on aal N20000: with a floor of 40 deg (the target) the mean Q4 rose 0.647 -> 0.649,
/// 22.5 deg 0.679, 18 deg 0.70; keeping every star's worst as well, 0.655.
constexpr double MeanFloorFraction = 0.45;

/// Whether tet t has a vertex on the surface (every tet without the classes).
bool OnSurface(const FlipContext& context, int t)
{
  if (!context.Classes)
  {
    return true;
  }
  for (int v : context.Topology.Tet(t))
  {
    if ((*context.Classes)[v] >= 1)
    {
      return true;
    }
  }
  return false;
}
/// Without the image, how far a material's volume may leave its volume at the start of the
/// slides along the target (VolumeBand), as a fraction of it.
constexpr double UnimagedVolumeBand = 0.001;

/// The materials' volumes during the slides along the target (MeanSweep::AlongTarget;
/// Documentation/Algorithm.md section 5, mean quality): a move keeps each material of its star
/// no farther from its reference volume than the larger of its gap before the move and its gap
/// at the sweep's start, so that no material ends farther from it than the fit and the balance
/// left it. The reference: the material's voxels' volume, or without the image the material's
/// volume at the start, with a gap of UnimagedVolumeBand of it. The slides keep each vertex's
/// offset from the target, not the star's volumes: on the split ball N 2000 they took a half's
/// volume error from -0.08 % to -0.11 % without this bound.
class VolumeBand
{
public:
  VolumeBand(const TetTopology& topo, const LabelGrid* labels)
  {
    for (int t = 0; t < topo.NumberOfSlots(); ++t)
    {
      const std::int32_t m = topo.Material(t);
      if (topo.Alive(t) && m >= 0)
      {
        this->Volume.resize(std::max<std::size_t>(this->Volume.size(), m + 1), 0.0);
        this->Volume[m] += topo.Volume(t);
      }
    }
    this->Reference = labels ? MaterialVoxelVolumes(*labels) : this->Volume;
    this->Reference.resize(std::max(this->Reference.size(), this->Volume.size()), 0.0);
    this->Volume.resize(this->Reference.size(), 0.0);
    for (std::size_t m = 0; m < this->Volume.size(); ++m)
    {
      this->Bound.push_back(labels ? std::abs(this->Volume[m] - this->Reference[m])
                                   : UnimagedVolumeBand * this->Reference[m]);
    }
  }
  /// Whether moving v to p keeps the band; its changes are kept for Charge.
  bool Allows(const TetTopology& topo, int v, const Vec3& p)
  {
    this->Changes.clear();
    for (int t : topo.VertexTets(v))
    {
      const std::int32_t m = topo.Material(t);
      if (m < 0 || static_cast<std::size_t>(m) >= this->Volume.size())
      {
        continue;
      }
      std::array<Vec3, 4> x;
      for (int k = 0; k < 4; ++k)
      {
        x[k] = topo.Tet(t)[k] == v ? p : topo.Point(topo.Tet(t)[k]);
      }
      const double d = SignedVolume(x[0], x[1], x[2], x[3]) - topo.Volume(t);
      auto it = std::find_if(this->Changes.begin(),
        this->Changes.end(),
        [m](const std::pair<std::int32_t, double>& c) { return c.first == m; });
      if (it == this->Changes.end())
      {
        this->Changes.push_back({ m, d });
      }
      else
      {
        it->second += d;
      }
    }
    for (const auto& [m, d] : this->Changes)
    {
      const double before = std::abs(this->Volume[m] - this->Reference[m]);
      const double after = std::abs(this->Volume[m] + d - this->Reference[m]);
      if (after > std::max(before, this->Bound[m]))
      {
        return false;
      }
    }
    return true;
  }
  /// Applies the changes of the last move Allows accepted.
  void Charge()
  {
    for (const auto& [m, d] : this->Changes)
    {
      this->Volume[m] += d;
    }
  }

private:
  std::vector<double> Reference, Volume, Bound;         // per material index
  std::vector<std::pair<std::int32_t, double>> Changes; // of the last allowed move
};
} // namespace

bool KeepsTheBadTets(const std::vector<double>& before,
  const std::vector<double>& after,
  double floor)
{
  const auto bad = [floor](double x) { return x < floor; };
  const auto later = std::count_if(after.begin(), after.end(), bad);
  if (later == 0)
  {
    return true; // the common case, no copy
  }
  if (later > std::count_if(before.begin(), before.end(), bad))
  {
    return false;
  }
  // The bad ones of each, sorted: none of after below its rank's in before.
  thread_local std::vector<double> b, a;
  b.clear();
  a.clear();
  std::copy_if(before.begin(), before.end(), std::back_inserter(b), bad);
  std::copy_if(after.begin(), after.end(), std::back_inserter(a), bad);
  std::sort(b.begin(), b.end());
  std::sort(a.begin(), a.end());
  for (std::size_t k = 0; k < a.size(); ++k)
  {
    if (a[k] < b[k])
    {
      return false;
    }
  }
  return true;
}

double MeanRatioWith(const TetTopology& topo, int t, int v, const Vec3& p)
{
  return std::max(0.0, RankWith(topo, QualityMeasure::MeanRatio, t, v, p));
}

double SumOfMeanRatios(const TetTopology& topo, double& count)
{
  double sum = 0;
  count = 0;
  for (int t = 0; t < topo.NumberOfSlots(); ++t)
  {
    if (topo.Alive(t))
    {
      sum += MeanRatioWith(topo, t, -1, {});
      count += 1;
    }
  }
  return sum;
}

Vec3 MeanRatioGradient(const TetTopology& topo, int v)
{
  // Q4 = 12 (3V)^(2/3) / S (S: the summed squared edges), so grad Q4 = Q4 (2/3 grad V / V -
  // grad S / S); V is linear in v (grad V = -n / 6, n the opposite face's normal pointing
  // away from v) and grad S = 2 (3 v - a - b - c).
  const Vec3& p = topo.Point(v);
  Vec3 g{ 0, 0, 0 };
  for (int t : topo.VertexTets(v))
  {
    const auto& tet = topo.Tet(t);
    const auto& f = TetFaces[topo.IndexOf(t, v)];
    const Vec3& a = topo.Point(tet[f[0]]);
    const Vec3& b = topo.Point(tet[f[1]]);
    const Vec3& c = topo.Point(tet[f[2]]);
    const Vec3 n = Cross(Sub(b, a), Sub(c, a));
    const double volume = -Dot(Sub(p, a), n) / 6.0;
    double s = 0;
    for (const auto& e : TetEdges)
    {
      s += SquaredDistance(topo.Point(tet[e[0]]), topo.Point(tet[e[1]]));
    }
    const double q = MeanRatioWith(topo, t, -1, p);
    if (!(volume > 0) || !(s > 0) || !(q > 0))
    {
      continue;
    }
    for (int k = 0; k < 3; ++k)
    {
      const double dv = -n[k] / 6.0;
      const double ds = 2.0 * (3.0 * p[k] - a[k] - b[k] - c[k]);
      g[k] += q * (2.0 / 3.0 * dv / volume - ds / s);
    }
  }
  return g;
}

bool QualitySweep::MoveVertex(int v, const VertexConstraint& constraint)
{
  // A constrained vertex first along its constraint; then, where the caller's budget lets it
  // (a corner, a curve vertex that cannot slide, FixedMoves), freely within that budget.
  if (this->Topo.VertexTets(v).empty())
  {
    return false;
  }
  if (constraint.Mobility != VertexConstraint::Fixed)
  {
    const bool budgeted =
      this->BudgetedSlides && constraint.Mobility != VertexConstraint::Free && this->Fixed.Allows;
    if (this->MoveAlong(v, constraint, budgeted))
    {
      if (budgeted)
      {
        this->Fixed.Moved(v);
      }
      return true;
    }
  }
  if (constraint.Mobility == VertexConstraint::Free || !this->Fixed.Movable ||
      !this->Fixed.Movable(v))
  {
    return false;
  }
  VertexConstraint free = constraint;
  free.Mobility = VertexConstraint::Free;
  if (!this->MoveAlong(v, free, true))
  {
    return false;
  }
  this->Fixed.Moved(v);
  return true;
}

bool QualitySweep::MoveAlong(int v, const VertexConstraint& mobility, bool budgeted)
{
  const auto& tets = this->Topo.VertexTets(v);
  const Vec3 g = MeanRatioGradient(this->Topo, v);
  const double norm = Norm(g);
  if (!(norm > 0))
  {
    return false;
  }
  double edge = 0, sum = 0;
  this->Before.clear(); // the star's ranks
  for (int t : tets)
  {
    for (int w : this->Topo.Tet(t))
    {
      edge += w == v ? 0.0 : Distance(this->Topo.Point(v), this->Topo.Point(w));
    }
    sum += MeanRatioWith(this->Topo, t, -1, {});
    this->Before.push_back(this->Ranks[t]);
  }
  edge /= 3.0 * static_cast<double>(tets.size());
  const double bar = sum + MinimumGain * static_cast<double>(tets.size());
  // The summed mean ratio first: it refuses most trials, before the star's ranks are found.
  const StarWorth worth = [&](const Vec3& p)
  {
    double after = 0;
    for (std::size_t i = 0; i < tets.size(); ++i)
    {
      after += MeanRatioWith(this->Topo, tets[i], v, p);
    }
    return after > bar;
  };
  // The budget last, so that the position it passed last is the one applied (Moved charges
  // it): a later refusal by the orientation or the surface guard leads to another trial.
  const StarAcceptance accept = [&](const Vec3& p, const std::vector<double>& trial)
  {
    return KeepsTheBadTets(this->Before, trial, this->Floor) &&
           (!budgeted || this->Fixed.Allows(v, p));
  };
  for (double length : StepLengths)
  {
    const double s = length * edge / norm;
    if (this->Smoother.Step(v, mobility, { s * g[0], s * g[1], s * g[2] }, worth, accept))
    {
      return true;
    }
  }
  return false;
}

std::size_t QualitySweep::SmoothVertices(const std::vector<VertexConstraint>& constraints,
  bool interiorOnly,
  StopFlag* stop)
{
  std::size_t moves = 0;
  for (int v = 0; v < this->Topo.NumberOfPoints(); ++v)
  {
    if (v % 256 == 255 && stop && stop->Poll())
    {
      break;
    }
    if (!interiorOnly || constraints[v].Mobility == VertexConstraint::Free)
    {
      if (this->MoveVertex(v, constraints[v]))
      {
        ++moves;
        this->Changed(v);
      }
    }
  }
  return moves;
}

double QualitySweep::FlipGain(const FlipContext& context,
  const FlipCandidate& cand,
  double mean,
  std::vector<double>& after)
{
  // The mesh's mean rises when the new tets' sum beats the old ones' plus the mean for each
  // tet added.
  double gain =
    -mean * (static_cast<double>(cand.New.size()) - static_cast<double>(cand.Old.size()));
  this->Before.clear();
  after.clear();
  for (int o : cand.Old)
  {
    this->Before.push_back(this->Ranks[o]);
    gain -= MeanRatioWith(this->Topo, o, -1, {});
  }
  for (const NewTet& n : cand.New)
  {
    after.push_back(context.Quality(n.V[0], n.V[1], n.V[2], n.V[3]));
    gain += std::max(0.0,
      QualityRank(QualityMeasure::MeanRatio,
        this->Topo.Point(n.V[0]),
        this->Topo.Point(n.V[1]),
        this->Topo.Point(n.V[2]),
        this->Topo.Point(n.V[3])));
  }
  return KeepsTheBadTets(this->Before, after, this->Floor)
           ? gain
           : -std::numeric_limits<double>::infinity();
}

void QualitySweep::Changed(int v)
{
  if (v >= static_cast<int>(this->Changes.size()))
  {
    this->Changes.resize(this->Topo.NumberOfPoints(), 0);
  }
  ++this->Changes[v];
}

std::uint64_t QualitySweep::ChangeStamp(int t) const
{
  // FNV-1a over the tet's vertices and their changes: a slot refilled by another tet, or a
  // vertex of it moved or flipped, gives another stamp.
  std::uint64_t h = 14695981039346656037ull;
  for (int v : this->Topo.Tet(t))
  {
    const unsigned changes = v < static_cast<int>(this->Changes.size()) ? this->Changes[v] : 0;
    h = (h ^ ((static_cast<std::uint64_t>(static_cast<std::uint32_t>(v)) << 32) | changes)) *
        1099511628211ull;
  }
  return h | 1; // never 0, the mark of a tet not tried
}

std::size_t QualitySweep::Flip(const FlipContext& context,
  const FlipSelection& kinds,
  const ApplyFlip& apply,
  StopFlag* stop)
{
  double count = 0;
  double sum = SumOfMeanRatios(this->Topo, count);
  std::vector<FlipCandidate> candidates;
  std::vector<double> after, best;
  std::size_t flips = 0;
  const int slots = this->Topo.NumberOfSlots();
  for (int t = 0; t < slots; ++t)
  {
    if (t % 256 == 255 && stop && stop->Poll())
    {
      break;
    }
    // Around a tet above the mean a flip rarely raises it: those are not tried (on the
    // sphere's 197k tets most of the sweep's time went to them); above FlipTriesBelow only
    // those at the surface, and only before the fit.
    const double q = this->Topo.Alive(t) ? MeanRatioWith(this->Topo, t, -1, {}) : 1.0;
    if (q >= sum / count || (q >= FlipTriesBelow && !(kinds.Surface && OnSurface(context, t))))
    {
      continue;
    }
    // A tet that found no flip keeps finding none while its vertices stay (its neighbours'
    // moves change its candidates little): the interior passes after the balance move a few
    // thousand of aal N 50000's vertices, and 60-90 % of their tries go, the flips the same.
    if (t >= static_cast<int>(this->NoFlipStamp.size()))
    {
      this->NoFlipStamp.resize(slots, 0);
    }
    const std::uint64_t stamp = this->ChangeStamp(t);
    if (this->NoFlipStamp[t] == stamp)
    {
      continue;
    }
    candidates.clear();
    ProposeFlips(context, kinds, t, candidates);
    int chosen = -1;
    double bestGain = 0;
    for (std::size_t c = 0; c < candidates.size(); ++c)
    {
      const FlipCandidate& cand = candidates[c];
      const double gain = this->FlipGain(context, cand, sum / count, after);
      if (gain > std::max(bestGain, MinimumGain * static_cast<double>(cand.New.size())) &&
          this->Topo.IsValidReplacement(cand.Old, cand.New, cand.Change))
      {
        chosen = static_cast<int>(c);
        bestGain = gain;
        best = after;
      }
    }
    if (chosen < 0)
    {
      this->NoFlipStamp[t] = stamp;
    }
    else
    {
      const FlipCandidate& cand = candidates[chosen];
      const double added =
        static_cast<double>(cand.New.size()) - static_cast<double>(cand.Old.size());
      sum += bestGain + added * sum / count;
      count += added;
      for (const NewTet& n : cand.New)
      {
        for (int v : n.V)
        {
          this->Changed(v);
        }
      }
      apply(cand, best);
      ++flips;
    }
  }
  return flips;
}

namespace flipsession
{
void Session::RaiseMeanQuality(int passes, MeanSweep kind)
{
  const bool surface = kind != MeanSweep::Interior;
  if (this->R.Reason == StopReason::TargetReached)
  {
    return; // the optimizer stops once every tet is above the target
  }
  // The floor: 18 deg of the default target, or the mesh's worst if that is higher (so the
  // worst is never lowered), at most the target.
  const double floor = std::min(this->Target,
    std::max(
      RankOf(this->P.Measure, MeanFloorFraction * this->P.TargetQuality), this->WorstQuality()));
  QualitySweep sweep(this->Topo, this->Smoother, this->Q, floor);
  // Section 5, mean quality: where the relocation may act, the surface vertices whose slide
  // finds no step, and those that cannot slide, move freely too (the sweep's own volume
  // budget, from the mesh now; its voxel test keeps them to the image).
  std::optional<RelocationBudget> budget;
  std::optional<VolumeBand> band;
  const bool along = kind == MeanSweep::AlongTarget;
  if (surface && this->Relocates())
  {
    budget.emplace(this->Topo);
    budget->SetImage(*this->Labels);
    budget->Refresh(this->Topo);
    budget->KeepVoxels();
  }
  if (along)
  {
    band.emplace(this->Topo, this->Relocates() ? this->Labels : nullptr);
  }
  if (budget || band)
  {
    sweep.SetBudgetedSlides(along);
    sweep.SetFixedMoves({ [this, along](int v) { return !along && this->Classes[v] >= 1; },
      [this, &budget, &band](int v, const Vec3& p)
      {
        return (!band || band->Allows(this->Topo, v, p)) &&
               (!budget || budget->Allows(this->Topo, v, p));
      },
      [this, &budget, &band, along](int v)
      {
        if (budget)
          budget->Charge();
        if (band)
          band->Charge();
        this->Moves[v] += along ? 0 : 1;
        if (!along)
          this->RefreshStar(v); // a slide along the target keeps v's constraint
      } });
  }
  FlipContext context = this->Ctx;
  context.ImprovingOnly = false; // the sweep's own rule decides
  FlipSelection kinds = this->Select;
  kinds.Surface = kinds.Surface && kind == MeanSweep::BeforeFit;
  const auto apply = [this](const FlipCandidate& c, const std::vector<double>& q)
  { this->Apply(c, q); };
  for (int pass = 0; pass < passes && !this->Stopped(); ++pass)
  {
    std::size_t changes = 0;
    if (kinds.Interior || kinds.Surface)
    {
      const std::size_t flips = sweep.Flip(context, kinds, apply, &this->Stop);
      this->R.MeanFlips += flips;
      changes += flips;
    }
    if (this->P.Smoothing && !this->Stopped())
    {
      const std::size_t moves = sweep.SmoothVertices(this->Constraints, !surface, &this->Stop);
      this->R.VertexMoves += moves;
      this->R.MeanMoves += moves;
      changes += moves;
    }
    if (changes == 0)
    {
      break;
    }
  }
}
} // namespace flipsession
} // namespace voxeltet
