// Smoothing.h: the input's surface patches (SurfacePatch, ClosestPointOnPatch, IsSmoothPatch),
// the vertex classes (DeriveVertexClasses) and constraints (ComputeConstraint), and the
// VertexSmoother's move: a step along the worst tet's gradient or towards the ideal apex, kept
// only if the star's worst quality rises (TryMove, Improve).
#include "Flips/Smoothing.h"

#include "Common/MeshValidity.h"
#include "Common/Parallel.h"
#include "Common/Vec3.h"
#include "Flips/FastQuality.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace voxeltet
{
namespace
{
/// Calls visit(t, f) for every surface face f of an incident tet t that contains v.
template<typename Visit>
void ForSurfaceFaces(const TetTopology& topo, int v, Visit visit)
{
  for (int t : topo.VertexTets(v))
  {
    for (int f = 0; f < 4; ++f)
    {
      if (topo.Tet(t)[f] != v && topo.IsSurfaceFace(t, f))
      {
        visit(t, f);
      }
    }
  }
}
/// Closest point of triangle (a,b,c) to p (Ericson, Real-Time Collision Detection 5.1.5).
Vec3 ClosestOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c)
{
  const Vec3 ab = Sub(b, a), ac = Sub(c, a), ap = Sub(p, a);
  const double d1 = Dot(ab, ap), d2 = Dot(ac, ap);
  if (d1 <= 0 && d2 <= 0)
  {
    return a;
  }
  const Vec3 bp = Sub(p, b);
  const double d3 = Dot(ab, bp), d4 = Dot(ac, bp);
  if (d3 >= 0 && d4 <= d3)
  {
    return b;
  }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0)
  {
    return Axpy(d1 / (d1 - d3), ab, a);
  }
  const Vec3 cp = Sub(p, c);
  const double d5 = Dot(ab, cp), d6 = Dot(ac, cp);
  if (d6 >= 0 && d5 <= d6)
  {
    return c;
  }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0)
  {
    return Axpy(d2 / (d2 - d6), ac, a);
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
  {
    return Axpy((d4 - d3) / ((d4 - d3) + (d5 - d6)), Sub(c, b), b);
  }
  const double denom = 1.0 / (va + vb + vc);
  return Axpy(vc * denom, ac, Axpy(vb * denom, ab, a));
}
} // namespace

std::vector<SurfaceTriangle> SurfacePatch(const TetTopology& topo, int v)
{
  std::vector<SurfaceTriangle> patch;
  const auto& tets = topo.VertexTets(v);
  if (tets.empty())
  {
    return patch;
  }
  std::int32_t lowest = topo.Material(tets[0]);
  for (int t : tets)
  {
    lowest = std::min(lowest, topo.Material(t));
  }
  ForSurfaceFaces(topo,
    v,
    [&](int t, int f)
    {
      if (topo.Material(t) == lowest)
      {
        const auto& tet = topo.Tet(t);
        patch.push_back({ topo.Point(tet[TetFaces[f][0]]),
          topo.Point(tet[TetFaces[f][1]]),
          topo.Point(tet[TetFaces[f][2]]) });
      }
    });
  return patch;
}

Vec3 ClosestPointOnPatch(const std::vector<SurfaceTriangle>& patch, const Vec3& p)
{
  Vec3 best = p;
  double bestDistance = std::numeric_limits<double>::infinity();
  for (const SurfaceTriangle& tri : patch)
  {
    const Vec3 q = ClosestOnTriangle(p, tri[0], tri[1], tri[2]);
    const Vec3 d = Sub(q, p);
    if (Dot(d, d) < bestDistance)
    {
      bestDistance = Dot(d, d);
      best = q;
    }
  }
  return best;
}

bool IsSmoothPatch(const std::vector<SurfaceTriangle>& patch, double maxAngle)
{
  Vec3 n{ 0, 0, 0 };
  for (const SurfaceTriangle& tri : patch)
  {
    n = Axpy(1.0, Cross(Sub(tri[1], tri[0]), Sub(tri[2], tri[0])), n);
  }
  const double cosine = std::cos(maxAngle * M_PI / 180.0);
  for (const SurfaceTriangle& tri : patch)
  {
    const Vec3 m = Cross(Sub(tri[1], tri[0]), Sub(tri[2], tri[0]));
    if (Dot(m, n) < cosine * Norm(m) * Norm(n))
    {
      return false;
    }
  }
  return true;
}

namespace
{
/// The class of one vertex (DeriveVertexClasses).
std::uint8_t DerivedClass(const TetTopology& topo, int v, const std::vector<std::uint8_t>* given)
{
  std::vector<std::int32_t> labels;
  for (int t : topo.VertexTets(v))
  {
    labels.push_back(topo.Material(t));
  }
  ForSurfaceFaces(topo,
    v,
    [&](int t, int f)
    {
      if (topo.Neighbor(t, f) < 0)
      {
        labels.push_back(Outside);
      }
    });
  std::sort(labels.begin(), labels.end());
  const auto distinct = std::unique(labels.begin(), labels.end()) - labels.begin();
  std::uint8_t c = static_cast<std::uint8_t>(std::clamp<long>(distinct - 1, 0, 3));
  if (given && v < static_cast<int>(given->size()))
  {
    c = std::max(c, std::min<std::uint8_t>((*given)[v], 3));
  }
  return c;
}
} // namespace

std::vector<std::uint8_t> DeriveVertexClasses(const TetTopology& topo,
  const std::vector<std::uint8_t>* given,
  int threads,
  StopFlag* stop)
{
  std::vector<std::uint8_t> classes(topo.NumberOfPoints(), 0);
  ParallelFor(0,
    topo.NumberOfPoints(),
    256,
    threads,
    stop,
    [&](std::int64_t lo, std::int64_t hi, int)
    {
      for (int v = int(lo); v < int(hi); ++v)
      {
        classes[v] = DerivedClass(topo, v, given);
      }
    });
  return classes;
}

namespace
{
/// A sliding vertex moves only if the worst quality rank (FastQuality.h) of its tets closes
/// this fraction of its gap to the target: relative, so the same rule for every measure and
/// every quality level (an absolute step, 1e-5, had no scale and the 36k sphere's worst
/// tet hinged on it).
constexpr double SlidingGain = 2e-4;

/// A curved-interface vertex slides on its original patch if it has one (else stays fixed).
VertexConstraint SlidingConstraint(const std::vector<SurfaceTriangle>* patch)
{
  VertexConstraint c;
  if (!patch || patch->empty())
  {
    return c;
  }
  Vec3 n{ 0, 0, 0 };
  for (const SurfaceTriangle& tri : *patch)
  {
    n = Axpy(1.0, Cross(Sub(tri[1], tri[0]), Sub(tri[2], tri[0])), n); // area-weighted
  }
  const double l = Norm(n);
  if (!(l > 0))
  {
    return c;
  }
  c.Normal = { n[0] / l, n[1] / l, n[2] / l };
  c.Patch = patch;
  c.Mobility = VertexConstraint::Surface;
  return c;
}
} // namespace

VertexConstraint ComputeConstraint(const TetTopology& topo,
  int v,
  std::uint8_t vertexClass,
  const std::vector<SurfaceTriangle>* patch)
{
  VertexConstraint c;
  if (vertexClass == 0)
  {
    c.Mobility = VertexConstraint::Free;
    return c;
  }
  if (vertexClass > 1)
  {
    return c; // curves and corners stay
  }
  std::vector<int> others;
  ForSurfaceFaces(topo,
    v,
    [&](int t, int f)
    {
      for (int k : TetFaces[f])
      {
        if (topo.Tet(t)[k] != v)
        {
          others.push_back(topo.Tet(t)[k]);
        }
      }
    });
  if (others.size() < 2)
  {
    return c; // the given class says interface but the mesh shows none: keep it
  }
  c.Plane = { topo.Point(v), topo.Point(others[0]), topo.Point(others[1]) };
  for (int o : others)
  {
    if (ExactOrientation(c.Plane[0], c.Plane[1], c.Plane[2], topo.Point(o)) != 0)
    {
      return SlidingConstraint(patch); // curved: only the original surface may carry v
    }
  }
  const Vec3 n = Cross(Sub(c.Plane[1], c.Plane[0]), Sub(c.Plane[2], c.Plane[0]));
  const double l = Norm(n);
  if (!(l > 0))
  {
    return c;
  }
  c.Normal = { n[0] / l, n[1] / l, n[2] / l };
  c.Mobility = VertexConstraint::Planar;
  return c;
}

double VertexSmoother::TetQuality(int t, int v, const Vec3& p) const
{
  const auto& tet = this->Topo.Tet(t);
  const Vec3* q[4];
  for (int i = 0; i < 4; ++i)
  {
    q[i] = tet[i] == v ? &p : &this->Topo.Point(tet[i]);
  }
  return QualityRank(this->Measure, *q[0], *q[1], *q[2], *q[3]);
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

bool VertexSmoother::TryMove(int v,
  const VertexConstraint& constraint,
  const Vec3& step,
  double current)
{
  Vec3 d = step;
  if (constraint.Mobility != VertexConstraint::Free)
  {
    d = Axpy(-Dot(d, constraint.Normal), constraint.Normal, d); // tangential part
  }
  Vec3 p = Axpy(1.0, d, this->Topo.Point(v));
  if (constraint.Mobility == VertexConstraint::Surface)
  {
    // Back onto the input's surface: the vertex stays on it (up to rounding) by construction;
    // the connectivity does not change, so the material boundaries stay closed manifolds.
    p = ClosestPointOnPatch(*constraint.Patch, p);
    if (p == this->Topo.Point(v))
    {
      return false;
    }
  }
  if (constraint.Mobility == VertexConstraint::Planar &&
      ExactOrientation(constraint.Plane[0], constraint.Plane[1], constraint.Plane[2], p) != 0)
  {
    return false; // not exactly in the plane: the interface would bend
  }
  // A sliding vertex must gain visibly: on a curved patch the projection makes tiny steps
  // that would otherwise creep for thousands of moves. Free and planar vertices: any rise
  // beyond rounding.
  const double gain = constraint.Mobility == VertexConstraint::Surface
                        ? SlidingGain * std::max(0.0, this->Target - current)
                        : 1e-9;
  const auto& tets = this->Topo.VertexTets(v);
  const std::size_t n = tets.size();
  this->Trial.resize(n);
  // All or nothing: start at the tet that refused the last trial (it likely refuses again).
  for (std::size_t k = 0; k < n; ++k)
  {
    const std::size_t i = (this->FirstCheck + k) % n;
    this->Trial[i] = this->TetQuality(tets[i], v, p);
    if (!(this->Trial[i] > current + gain))
    {
      this->FirstCheck = i;
      return false;
    }
  }
  for (int t : tets)
  {
    const auto& tet = this->Topo.Tet(t);
    const Vec3* q[4];
    for (int i = 0; i < 4; ++i)
    {
      q[i] = tet[i] == v ? &p : &this->Topo.Point(tet[i]);
    }
    if (ExactOrientation(*q[0], *q[1], *q[2], *q[3]) <= 0)
    {
      return false;
    }
  }
  // The star is valid; globally, a surface vertex must not push the domain boundary through a
  // nearby part of it (the guard of the topology, when enabled).
  if (!this->Topo.SurfaceStaysEmbedded(v, p))
  {
    return false;
  }
  this->Topo.SetPoint(v, p);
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

bool VertexSmoother::Improve(int v, const VertexConstraint& constraint)
{
  const auto& tets = this->Topo.VertexTets(v);
  if (constraint.Mobility == VertexConstraint::Fixed || tets.empty())
  {
    return false;
  }
  if (this->Version.size() != static_cast<std::size_t>(this->Topo.NumberOfPoints()))
  {
    this->Version.assign(this->Topo.NumberOfPoints(), 0);
    this->FailedVersion.assign(this->Topo.NumberOfPoints(), 0);
  }
  if (this->FailedVersion[v] == this->Version[v] + 1)
  {
    return false; // nothing around v changed since it last failed
  }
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
  this->FailedVersion[v] = this->Version[v] + 1;
  return false;
}
} // namespace voxeltet
