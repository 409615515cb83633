// Smoothing.h: the VertexSmoother's move, a step along the worst tet's gradient or towards the
// ideal apex, projected onto the vertex's constraint (VertexConstraint.h) and kept only if the
// star's worst quality rises (TryMove, Improve).
#include "Flips/Smoothing.h"

#include "Common/MeshValidity.h"
#include "Common/Parallel.h"
#include "Common/Vec3.h"
#include "Flips/FastQuality.h"
#include "Flips/VertexRelocation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace voxeltet
{
namespace
{
/// A sliding vertex moves only if the worst quality rank (FastQuality.h) of its tets closes
/// this fraction of its gap to the target: relative, so the same rule for every measure and
/// every quality level (an absolute step, 1e-5, had no scale and the 36k sphere's worst
/// tet hinged on it).
constexpr double SlidingGain = 2e-4;
/// A relocation moves volume and area within a budget: it must close this fraction of the
/// gap, so that the budget goes to moves that matter.
constexpr double RelocationGain = 0.02;
/// A slid patch vertex, after its volume-keeping correction, may lie off its captured patch by at
/// most this fraction of half its mean surface edge (or by what it is off already): the
/// correction of a short slide on a smooth surface is of second order in the step (the chord's
/// sagitta), while the slides across a ridge of the patch (a cube's edge) turn with it and
/// their corrections, of the order of the slide itself, took the vertex off the surface (a
/// 2-voxel wall across a cube at N 300: patch vertices 8 voxels out of the domain).
constexpr double MaximumPatchOffset = 0.25;

/// The distance from q (grid coordinates) to the nearest centre of a domain voxel of labels when
/// it is at most r, else infinity; with first, the distance of the first such centre found.
double DomainDistance(const LabelGrid& labels, const Vec3& q, double r, bool first)
{
  const GridGeometry& g = labels.Geometry;
  int lo[3], hi[3];
  for (int a = 0; a < 3; ++a)
  {
    lo[a] = std::max(0, static_cast<int>(std::ceil((q[a] - r) / g.Spacing[a])));
    hi[a] = std::min(g.Dims[a] - 1, static_cast<int>(std::floor((q[a] + r) / g.Spacing[a])));
    if (lo[a] > hi[a])
    {
      return HUGE_VAL;
    }
  }
  double best = r * r;
  bool found = false;
  for (int k = lo[2]; k <= hi[2]; ++k)
    for (int j = lo[1]; j <= hi[1]; ++j)
      for (int i = lo[0]; i <= hi[0]; ++i)
      {
        if (labels.Material[g.Index(i, j, k)] == Outside)
        {
          continue;
        }
        const double d2 = SquaredDistance(q, g.Centre(i, j, k));
        if (d2 <= best)
        {
          best = d2;
          found = true;
          if (first)
          {
            return std::sqrt(best);
          }
        }
      }
  return found ? std::sqrt(best) : HUGE_VAL;
}
} // namespace

bool KeepsNearDomain(const LabelGrid& labels, const Vec3& x, const Vec3& p, double reach)
{
  const Vec3 q = labels.Geometry.ToGrid(p);
  if (DomainDistance(labels, q, reach, true) <= reach)
  {
    return true;
  }
  // p is beyond reach: v may move there only if it is no nearer to the domain now (it came
  // from elsewhere, the dual's tip rule or a contraction). Rare: the search widens as needed.
  const Vec3 y = labels.Geometry.ToGrid(x);
  double r = 2 * reach, from = HUGE_VAL;
  for (int widen = 0; widen < 40 && from == HUGE_VAL; ++widen, r *= 2)
  {
    from = DomainDistance(labels, y, r, false);
  }
  return from == HUGE_VAL || DomainDistance(labels, q, from, true) <= from;
}

double VertexSmoother::TetQuality(int t, int v, const Vec3& p) const
{
  return RankWith(this->Topo, this->Measure, t, v, p);
}

Vec3 VertexSmoother::IdealApexDirection(int v) const
{
  // Average of the apexes that would make each tet regular over its face opposite v.
  Vec3 target{ 0, 0, 0 };
  const auto& tets = this->Topo.VertexTets(v);
  for (int t : tets)
  {
    const int i = this->Topo.IndexOf(t, v);
    const auto& tet = this->Topo.Tet(t);
    const Vec3& a = this->Topo.Point(tet[TetFaces[i][0]]);
    const Vec3& b = this->Topo.Point(tet[TetFaces[i][1]]);
    const Vec3& c = this->Topo.Point(tet[TetFaces[i][2]]);
    const Vec3 n = Cross(Sub(b, a), Sub(c, a)); // points away from v
    const double edge = (Norm(Sub(b, a)) + Norm(Sub(c, b)) + Norm(Sub(a, c))) / 3.0;
    const double h = edge * std::sqrt(2.0 / 3.0) / Norm(n);
    for (int k = 0; k < 3; ++k)
    {
      target[k] += (a[k] + b[k] + c[k]) / 3.0 - h * n[k];
    }
  }
  const double inv = 1.0 / static_cast<double>(tets.size());
  return Sub({ target[0] * inv, target[1] * inv, target[2] * inv }, this->Topo.Point(v));
}

Vec3 VertexSmoother::WorstTetGradient(int v, int worst) const
{
  const Vec3 p = this->Topo.Point(v);
  const auto& tet = this->Topo.Tet(worst);
  double edge = 0;
  for (const auto& e : TetEdges)
  {
    edge += Norm(Sub(this->Topo.Point(tet[e[0]]), this->Topo.Point(tet[e[1]])));
  }
  const double h = 1e-5 * edge / 6.0;
  Vec3 g{ 0, 0, 0 };
  for (int k = 0; k < 3; ++k)
  {
    Vec3 plus = p, minus = p;
    plus[k] += h;
    minus[k] -= h;
    g[k] = (this->TetQuality(worst, v, plus) - this->TetQuality(worst, v, minus)) / (2 * h);
  }
  const double l = Norm(g);
  return l > 0 ? Vec3{ g[0] / l * edge / 6.0, g[1] / l * edge / 6.0, g[2] / l * edge / 6.0 }
               : Vec3{ 0, 0, 0 };
}

bool VertexSmoother::TrialPoint(int v,
  const VertexConstraint& constraint,
  const Vec3& step,
  Vec3& p) const
{
  Vec3 d = step;
  for (std::size_t k = 0; k < this->KeptCount; ++k)
  {
    d = Axpy(-Dot(d, this->Kept[k]), this->Kept[k], d); // no first-order volume change
  }
  if (constraint.Mobility == VertexConstraint::Curve)
  {
    d = { Dot(d, constraint.Tangent) * constraint.Tangent[0],
      Dot(d, constraint.Tangent) * constraint.Tangent[1],
      Dot(d, constraint.Tangent) * constraint.Tangent[2] }; // along the curve
  }
  else if (constraint.Mobility != VertexConstraint::Free)
  {
    d = Axpy(-Dot(d, constraint.Normal), constraint.Normal, d); // tangential part
  }
  // Back onto the input's surface or curve: the vertex stays on it (up to rounding) by
  // construction; the connectivity does not change, so the material boundaries stay closed
  // manifolds.
  p = ProjectOntoConstraint(constraint, Axpy(1.0, d, this->Topo.Point(v)));
  if (constraint.Mobility == VertexConstraint::Surface)
  {
    p = this->KeepStarVolume(v, p);
  }
  if (p == this->Topo.Point(v))
  {
    return false;
  }
  // Not exactly in the plane: the interface would bend.
  return constraint.Mobility != VertexConstraint::Planar ||
         ExactOrientation(constraint.Plane[0], constraint.Plane[1], constraint.Plane[2], p) == 0;
}

bool VertexSmoother::NearPatch(int v, const VertexConstraint& constraint, const Vec3& p)
{
  if (constraint.Mobility != VertexConstraint::Surface || !constraint.Around ||
      constraint.Around->Patch.empty())
  {
    return true;
  }
  const std::vector<SurfaceTriangle>& patch = constraint.Around->Patch;
  if (this->SlideOffset < 0)
  {
    // How far off its patch a slide may leave v: a quarter of half its mean surface edge, or
    // no farther than it is (the chords' cut of a curved patch is smaller). v does not move
    // before the trials of this Search or Step are done, so the bound is found once, at the
    // first trial that needs it (most trials fail the quality test before).
    double edges = 0;
    for (const SurfaceTriangle& f : patch)
    {
      for (int i = 0; i < 3; ++i)
      {
        edges += Distance(f[i], f[(i + 1) % 3]);
      }
    }
    const Vec3& x = this->Topo.Point(v);
    this->SlideOffset = std::max(Distance(x, ClosestPointOnPatch(patch, x)),
      MaximumPatchOffset * (0.5 * edges / static_cast<double>(3 * patch.size())));
  }
  return !(Distance(p, ClosestPointOnPatch(patch, p)) > this->SlideOffset);
}

void VertexSmoother::SlideVolumes(int v)
{
  this->SlideOffset = -1.0; // NearPatch finds it when a trial needs it
  // Each material's volume in v's star is affine in v's position, with gradient g_m (the area
  // vectors of the faces opposite v, a sixth of them): removing from p - x its components
  // along the span of the g_m keeps every volume of x exactly. A patch vertex has one
  // independent gradient (its other side is the outside, or a material that changes by the
  // opposite amount). The gradients depend on v's neighbours only: once per Search or Step.
  constexpr std::size_t Most = std::tuple_size<decltype(VertexSmoother::Slide)>::value;
  std::array<std::int32_t, Most> materials{};
  std::array<Vec3, Most>& g = this->Slide;
  std::size_t count = 0;
  this->SlideCount = 0;
  this->SlideKept = false;
  for (int t : this->Topo.VertexTets(v))
  {
    const std::int32_t m = this->Topo.Material(t);
    std::size_t k = 0;
    while (k < count && materials[k] != m)
    {
      ++k;
    }
    if (k == Most)
    {
      return; // a star of more materials than any patch or curve has: no correction
    }
    if (k == count)
    {
      materials[count] = m;
      g[count++] = Vec3{ 0, 0, 0 };
    }
    const auto& tet = this->Topo.Tet(t);
    const auto& f = TetFaces[this->Topo.IndexOf(t, v)];
    const Vec3& a = this->Topo.Point(tet[f[0]]);
    g[k] = Axpy(
      -1.0, Cross(Sub(this->Topo.Point(tet[f[1]]), a), Sub(this->Topo.Point(tet[f[2]]), a)), g[k]);
  }
  std::size_t basis = 0;
  for (std::size_t k = 0; k < count; ++k)
  {
    Vec3 e = g[k];
    for (std::size_t b = 0; b < basis; ++b)
    {
      e = Axpy(-Dot(e, g[b]), g[b], e);
    }
    // Within 1e-3 of the span so far: no new constraint (an interface's two sides).
    if (Norm(e) > 1e-3 * Norm(g[k]))
    {
      g[basis++] = Normalized(e);
    }
  }
  this->SlideCount = basis;
  this->SlideKept = true;
}

Vec3 VertexSmoother::KeepStarVolume(int v, const Vec3& p) const
{
  if (!this->SlideKept)
  {
    return p;
  }
  Vec3 d = Sub(p, this->Topo.Point(v));
  const Vec3 step = d;
  const double length = Norm(step);
  for (std::size_t b = 0; b < this->SlideCount; ++b)
  {
    d = Axpy(-Dot(d, this->Slide[b]), this->Slide[b], d);
  }
  // A slide along a flat patch keeps the volumes already: left as it is, so that it stays
  // exactly in its plane (no rounding of a correction).
  const double correction = Norm(Sub(step, d));
  if (correction <= 1e-12 * length)
  {
    return p;
  }
  return Axpy(1.0, d, this->Topo.Point(v));
}

bool VertexSmoother::RaisesAll(int v, const Vec3& p, double bar)
{
  const auto& tets = this->Topo.VertexTets(v);
  const std::size_t n = tets.size();
  this->Trial.resize(n);
  // All or nothing: start at the tet that refused the last trial (it likely refuses again).
  for (std::size_t k = 0; k < n; ++k)
  {
    const std::size_t i = (this->FirstCheck + k) % n;
    this->Trial[i] = this->TetQuality(tets[i], v, p);
    if (!(this->Trial[i] > bar))
    {
      this->FirstCheck = i;
      return false;
    }
  }
  return true;
}

bool VertexSmoother::Admits(int v, const Vec3& p, double bar)
{
  if (!this->Accept)
  {
    return this->RaisesAll(v, p, bar);
  }
  if (this->Worth && !(*this->Worth)(p))
  {
    return false;
  }
  const auto& tets = this->Topo.VertexTets(v);
  this->Trial.resize(tets.size());
  for (std::size_t i = 0; i < tets.size(); ++i)
  {
    this->Trial[i] = this->TetQuality(tets[i], v, p);
  }
  return (*this->Accept)(p, this->Trial);
}

int VertexSmoother::PlaceOnTarget(int v, const VertexConstraint& constraint, Vec3& p) const
{
  if (!this->TargetFirst || constraint.Mobility == VertexConstraint::Free || !this->OntoTarget)
  {
    return 0;
  }
  const int kept = this->OntoTarget(v, p);
  return kept < 0 || (kept > 0 && p == this->Topo.Point(v)) ? -1 : kept;
}

bool VertexSmoother::TryMove(int v,
  const VertexConstraint& constraint,
  const Vec3& step,
  double current)
{
  const bool sliding = constraint.Mobility == VertexConstraint::Surface ||
                       constraint.Mobility == VertexConstraint::Curve;
  bool onTarget = false;
  Vec3 p;
  if (!this->TrialPoint(v, constraint, step, p))
  {
    return false;
  }
  // A sliding vertex must gain visibly: on a curved patch the projection makes tiny steps
  // that would otherwise creep for thousands of moves. Free and planar vertices: any rise
  // beyond rounding.
  const double gain = this->Check ? RelocationGain * std::max(0.0, this->Target - current)
                      : sliding   ? SlidingGain * std::max(0.0, this->Target - current)
                                  : 1e-9;
  const auto& tets = this->Topo.VertexTets(v);
  // Along the target (SetTargetFirst): the trial goes onto the target before any test, and
  // the target, not the captured patch, bounds where it goes.
  const int placed = this->PlaceOnTarget(v, constraint, p);
  const bool projected = placed > 0;
  onTarget = projected;
  // The quality first: it refuses most trials. Then a slid patch vertex, after its volume-keeping
  // correction, must stay near its captured patch (NearPatch).
  if (placed < 0 || !this->Admits(v, p, current + gain) ||
      (!projected && !this->NearPatch(v, constraint, p)))
  {
    return false;
  }
  if (!projected && constraint.Mobility == VertexConstraint::Curve && this->OntoTarget)
  {
    // On the fit's target curve, v stays there: the target's point near the chord's, asked
    // only for a trial the chord already accepts (a projection costs Newton steps).
    const int kept = this->OntoTarget(v, p);
    onTarget = kept > 0;
    if (kept < 0 || (onTarget && (p == this->Topo.Point(v) || !this->Admits(v, p, current + gain))))
    {
      return false;
    }
  }
  // Curve moves only: on a smooth patch (a one-material torus) any bound cost quality.
  if (constraint.Mobility == VertexConstraint::Curve && this->NormalCosine >= -1.0 &&
      !KeepsSurfaceNormals(this->Topo, v, p, constraint, this->NormalCosine))
  {
    return false; // the surface would turn too far from its interface's normal
  }
  if (constraint.Mobility == VertexConstraint::Surface && current >= this->AnchorBar &&
      !KeepsAnchor(this->Topo, v, p, constraint))
  {
    return false; // the surface would leave where v was captured (a tip, Algorithm.md 5)
  }
  if (!StarStaysPositive(this->Topo, v, p))
  {
    return false;
  }
  if (this->Domain && !KeepsNearDomain(*this->Domain, this->Topo.Point(v), p, this->DomainReach))
  {
    return false; // off the object, beyond where the fit finds the surface again
  }
  // The star is valid; globally, a surface vertex must not push the domain boundary through a
  // nearby part of it (the guard of the topology, when enabled). A relocation's check first:
  // its voxel test refuses most of them (aal N 5000: 9 in 10), the guard few (1 in 100).
  if ((this->Check && !(*this->Check)(p)) || !this->Topo.SurfaceStaysEmbedded(v, p))
  {
    return false;
  }
  this->Topo.SetPoint(v, p);
  if (onTarget && this->MovedOnTarget)
  {
    this->MovedOnTarget(v, p);
  }
  for (std::size_t i = 0; i < tets.size(); ++i)
  {
    this->Quality[tets[i]] = this->Trial[i];
    for (int w : this->Topo.Tet(tets[i]))
    {
      this->Touch(w); // the stars of v's neighbours changed with v
    }
  }
  return true;
}

void VertexSmoother::Prepare()
{
  if (this->Version.size() != static_cast<std::size_t>(this->Topo.NumberOfPoints()))
  {
    this->Version.assign(this->Topo.NumberOfPoints(), 0);
    this->FailedVersion.assign(this->Topo.NumberOfPoints(), 0);
    this->RelocationFailed.assign(this->Topo.NumberOfPoints(), 0);
  }
}

bool VertexSmoother::Improve(int v, const VertexConstraint& constraint)
{
  if (constraint.Mobility == VertexConstraint::Fixed || this->Topo.VertexTets(v).empty())
  {
    return false;
  }
  this->Prepare();
  if (this->FailedVersion[v] == this->Version[v] + 1)
  {
    return false; // nothing around v changed since it last failed
  }
  if (this->Search(v, constraint))
  {
    return true;
  }
  this->FailedVersion[v] = this->Version[v] + 1;
  return false;
}

bool VertexSmoother::Step(int v,
  const VertexConstraint& constraint,
  const Vec3& step,
  const StarWorth& worth,
  const StarAcceptance& accept)
{
  if (constraint.Mobility == VertexConstraint::Fixed || this->Topo.VertexTets(v).empty())
  {
    return false;
  }
  this->Prepare();
  if (constraint.Mobility == VertexConstraint::Surface)
  {
    this->SlideVolumes(v);
  }
  this->Worth = &worth;
  this->Accept = &accept;
  const bool moved = this->TryMove(v, constraint, step, 0.0);
  this->Worth = nullptr;
  this->Accept = nullptr;
  return moved;
}

void VertexSmoother::KeepVolumes(int v)
{
  // Per material of v's star, the gradient of its volume in v: the sum over its tets of the
  // area vector of the face opposite v (pointing toward v, a third of it), orthonormalised.
  std::vector<std::pair<std::int32_t, Vec3>> gradients;
  for (int t : this->Topo.VertexTets(v))
  {
    const auto& tet = this->Topo.Tet(t);
    const auto& f = TetFaces[this->Topo.IndexOf(t, v)];
    const Vec3& a = this->Topo.Point(tet[f[0]]);
    const Vec3 n = Cross(Sub(this->Topo.Point(tet[f[1]]), a), Sub(this->Topo.Point(tet[f[2]]), a));
    auto it = std::find_if(gradients.begin(),
      gradients.end(),
      [&](const auto& g) { return g.first == this->Topo.Material(t); });
    if (it == gradients.end())
    {
      gradients.push_back({ this->Topo.Material(t), Vec3{ 0, 0, 0 } });
      it = gradients.end() - 1;
    }
    it->second = Axpy(-1.0, n, it->second);
  }
  this->KeptCount = 0;
  for (const auto& [m, g] : gradients)
  {
    Vec3 e = g;
    for (std::size_t k = 0; k < this->KeptCount; ++k)
    {
      e = Axpy(-Dot(e, this->Kept[k]), this->Kept[k], e);
    }
    // A gradient within 1e-3 of the span so far adds no constraint (an interface's two sides).
    if (this->KeptCount < 3 && Norm(e) > 1e-3 * Norm(g))
    {
      this->Kept[this->KeptCount++] = Normalized(e);
    }
  }
}

bool VertexSmoother::Relocate(int v, const MoveCheck& check)
{
  this->Prepare();
  if (this->Topo.VertexTets(v).empty() || this->RelocationFailed[v] == this->Version[v] + 1)
  {
    return false;
  }
  VertexConstraint free;
  free.Mobility = VertexConstraint::Free;
  this->Check = &check;
  // First the steps that keep every volume of the star to first order (a junction-curve vertex
  // leaves its chords along the curve), then the plain ones.
  this->KeepVolumes(v);
  bool moved = this->KeptCount < 3 && this->Search(v, free);
  this->KeptCount = 0;
  moved = moved || this->Search(v, free);
  if (!moved)
  {
    // The wider search (RelocationSteps): the star's steepest ascent, then a pattern.
    double current = std::numeric_limits<double>::infinity();
    for (int t : this->Topo.VertexTets(v))
    {
      current = std::min(current, this->Quality[t]);
    }
    const auto steps = RelocationSteps(this->Topo, this->Measure, this->Quality, this->Target, v);
    for (double alpha : { 1.0, 0.3, 0.1 })
    {
      for (std::size_t i = 0; i < steps.size() && !moved; ++i)
      {
        moved = this->TryMove(
          v, free, Vec3{ alpha * steps[i][0], alpha * steps[i][1], alpha * steps[i][2] }, current);
      }
    }
  }
  this->Check = nullptr;
  if (!moved)
  {
    this->RelocationFailed[v] = this->Version[v] + 1;
  }
  return moved;
}

bool VertexSmoother::Search(int v, const VertexConstraint& constraint)
{
  if (constraint.Mobility == VertexConstraint::Surface)
  {
    this->SlideVolumes(v);
  }
  const auto& tets = this->Topo.VertexTets(v);
  int worst = tets[0];
  this->FirstCheck = 0;
  for (std::size_t i = 0; i < tets.size(); ++i)
  {
    this->FirstCheck = this->Quality[tets[i]] < this->Quality[worst] ? i : this->FirstCheck;
    worst = tets[this->FirstCheck];
  }
  const double current = this->Quality[worst];
  const Vec3 ideal = this->IdealApexDirection(v);
  for (double alpha : { 1.0, 0.5, 0.25, 0.1 })
  {
    if (this->TryMove(
          v, constraint, { alpha * ideal[0], alpha * ideal[1], alpha * ideal[2] }, current))
    {
      return true;
    }
  }
  // Steepest ascent of the worst tet (the active piece of the non-smooth minimum).
  const Vec3 g = this->WorstTetGradient(v, worst);
  for (double alpha : { 1.0, 0.3, 0.1, 0.03, 0.01 })
  {
    if (this->TryMove(v, constraint, { alpha * g[0], alpha * g[1], alpha * g[2] }, current))
    {
      return true;
    }
  }
  return false;
}
} // namespace voxeltet
