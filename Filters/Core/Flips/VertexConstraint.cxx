// VertexConstraint.h: the surroundings of a vertex in the input (SurfacePatch, JunctionCurve,
// InterfaceNormals), its class (DeriveVertexClasses) and constraint (ComputeConstraint), the
// projection onto it and the normal bound of a move, and the ConstraintModel that keeps them.
#include "Flips/VertexConstraint.h"

#include "Common/MeshValidity.h"
#include "Common/Parallel.h"
#include "Common/Vec3.h"
#include "Flips/SurfaceTarget.h"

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

std::uint8_t DeriveVertexClass(const TetTopology& topo, int v)
{
  return DerivedClass(topo, v, nullptr);
}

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
/// The sorted distinct materials around edge (v, w): those of the tets holding both, and
/// Outside when a domain-boundary face holds both.
std::vector<std::int32_t> MaterialsAroundEdge(const TetTopology& topo, int v, int w)
{
  std::vector<std::int32_t> materials;
  for (int t : topo.VertexTets(v))
  {
    const int j = topo.IndexOf(t, w);
    if (j < 0)
    {
      continue;
    }
    const int i = topo.IndexOf(t, v);
    materials.push_back(topo.Material(t));
    for (int f = 0; f < 4; ++f)
    {
      if (f != i && f != j && topo.Neighbor(t, f) < 0)
      {
        materials.push_back(Outside);
      }
    }
  }
  std::sort(materials.begin(), materials.end());
  materials.erase(std::unique(materials.begin(), materials.end()), materials.end());
  return materials;
}

/// The normal of surface face f of tet t with v at p, area-weighted, from the lower material
/// of the face into the higher (the key of InterfaceNormal); the pair in low, high.
Vec3 OrientedFaceNormal(const TetTopology& topo,
  int t,
  int f,
  int v,
  const Vec3& p,
  std::int32_t& low,
  std::int32_t& high)
{
  const auto& tet = topo.Tet(t);
  const int n = topo.Neighbor(t, f);
  const std::int32_t own = topo.Material(t), other = n < 0 ? Outside : topo.Material(n);
  low = std::min(own, other);
  high = std::max(own, other);
  const Vec3* q[3];
  for (int k = 0; k < 3; ++k)
  {
    const int w = tet[TetFaces[f][k]];
    q[k] = w == v ? &p : &topo.Point(w);
  }
  const Vec3 outward = Cross(Sub(*q[1], *q[0]), Sub(*q[2], *q[0])); // out of t
  return own < other ? outward : Vec3{ -outward[0], -outward[1], -outward[2] };
}

const InterfaceNormal* FindInterface(const std::vector<InterfaceNormal>& normals,
  std::int32_t low,
  std::int32_t high)
{
  for (const InterfaceNormal& n : normals)
  {
    if (n.Low == low && n.High == high)
    {
      return &n;
    }
  }
  return nullptr;
}
} // namespace

std::vector<CurveSegment> JunctionCurve(const TetTopology& topo, int v)
{
  const std::vector<std::int32_t> around = MaterialsAround(topo, v);
  if (around.size() < 3)
  {
    return {};
  }
  std::vector<int> neighbours;
  for (int t : topo.VertexTets(v))
  {
    for (int w : topo.Tet(t))
    {
      if (w != v)
      {
        neighbours.push_back(w);
      }
    }
  }
  std::sort(neighbours.begin(), neighbours.end());
  neighbours.erase(std::unique(neighbours.begin(), neighbours.end()), neighbours.end());
  std::vector<int> ends;
  for (int w : neighbours)
  {
    if (MaterialsAroundEdge(topo, v, w) == around)
    {
      ends.push_back(w);
    }
  }
  if (ends.size() != 2)
  {
    return {}; // an end or a branch of curves: a corner
  }
  return { CurveSegment{ topo.Point(ends[0]), topo.Point(v) },
    CurveSegment{ topo.Point(v), topo.Point(ends[1]) } };
}

Vec3 ClosestPointOnCurve(const std::vector<CurveSegment>& curve, const Vec3& p)
{
  Vec3 best = p;
  double bestDistance = std::numeric_limits<double>::infinity();
  for (const CurveSegment& s : curve)
  {
    const Vec3 d = Sub(s[1], s[0]);
    const double l = Dot(d, d);
    const double u = l > 0 ? std::clamp(Dot(Sub(p, s[0]), d) / l, 0.0, 1.0) : 0.0;
    // The ends exactly: a vertex that slides back to its start lands on it.
    const Vec3 q = u <= 0 ? s[0] : u >= 1 ? s[1] : Axpy(u, d, s[0]);
    if (SquaredDistance(q, p) < bestDistance)
    {
      bestDistance = SquaredDistance(q, p);
      best = q;
    }
  }
  return best;
}

std::vector<InterfaceNormal> InterfaceNormals(const TetTopology& topo, int v)
{
  std::vector<InterfaceNormal> normals;
  ForSurfaceFaces(topo,
    v,
    [&](int t, int f)
    {
      InterfaceNormal n;
      const Vec3 m = OrientedFaceNormal(topo, t, f, v, topo.Point(v), n.Low, n.High);
      auto it = std::find_if(normals.begin(),
        normals.end(),
        [&](const InterfaceNormal& o) { return o.Low == n.Low && o.High == n.High; });
      if (it == normals.end())
      {
        normals.push_back(n);
        it = normals.end() - 1;
      }
      it->Normal = Axpy(1.0, m, it->Normal);
    });
  for (InterfaceNormal& n : normals)
  {
    n.Normal = Normalized(n.Normal);
  }
  ForSurfaceFaces(topo,
    v,
    [&](int t, int f)
    {
      std::int32_t low, high;
      const Vec3 m = OrientedFaceNormal(topo, t, f, v, topo.Point(v), low, high);
      for (InterfaceNormal& n : normals)
      {
        if (n.Low == low && n.High == high && Norm(m) > 0)
        {
          n.Spread = std::min(n.Spread, Dot(m, n.Normal) / Norm(m));
        }
      }
    });
  std::sort(normals.begin(),
    normals.end(),
    [](const InterfaceNormal& a, const InterfaceNormal& b)
    { return a.Low != b.Low ? a.Low < b.Low : a.High < b.High; });
  return normals;
}

namespace
{
/// How far a patch vertex's surface may move from its anchor (KeepsAnchor): this fraction of
/// the mean length of its surface edges (from the vertex) at the capture, and only for a
/// patch whose |sum of area vectors| / area is below SharpRatio (a tip or a ridge: a cone of
/// half-angle 44 degrees gives 0.7, a flat patch 1; 13 of the 3841 boundary vertices of the
/// armadillo's dual, at its ear and tail tips), and for the domain-boundary vertices that share
/// a tet with such a vertex (Capture). Measured on every sharp patch vertex, before
/// the exemption of bad stars (Algorithm.md section 5, tips kept): the
/// armadillo's tips and the skull's share on its iso-surface at (0.8, 1/10) 3.06 voxels and
/// 95.4 %, (0.8, 1/20) 2.43 and 95.4 %, (0.7, 1/10) 3.03 and 95.8 %, (0.7, 1/20) 2.50 and
/// 96.5 %, (0.5, 1/10) 5.06 and 96.7 %, none 5.44 and 96.7 %.
constexpr double AnchorFraction = 0.05, SharpRatio = 0.7;

/// AnchorFraction of the mean length of the patch's edges from x; with sharpOnly, 0 unless the
/// patch is a tip or a ridge (SharpRatio).
double AnchorReach(const std::vector<SurfaceTriangle>& patch, const Vec3& x, bool sharpOnly)
{
  double sum = 0, area = 0;
  int count = 0;
  Vec3 n{ 0, 0, 0 };
  for (const SurfaceTriangle& tri : patch)
  {
    const Vec3 m = Cross(Sub(tri[1], tri[0]), Sub(tri[2], tri[0]));
    n = Axpy(1.0, m, n);
    area += Norm(m);
    for (const Vec3& corner : tri)
      if (!(corner == x))
      {
        sum += Distance(corner, x);
        ++count;
      }
  }
  return count > 0 && (!sharpOnly || Norm(n) < SharpRatio * area) ? AnchorFraction * sum / count
                                                                  : 0.0;
}

/// A curved-patch vertex slides on its captured patch if it has one (else stays fixed).
VertexConstraint SlidingConstraint(const VertexSurroundings* around)
{
  VertexConstraint c;
  if (!around || around->Patch.empty())
  {
    return c;
  }
  Vec3 n{ 0, 0, 0 };
  for (const SurfaceTriangle& tri : around->Patch)
  {
    n = Axpy(1.0, Cross(Sub(tri[1], tri[0]), Sub(tri[2], tri[0])), n); // area-weighted
  }
  const double l = Norm(n);
  if (!(l > 0))
  {
    return c;
  }
  c.Normal = { n[0] / l, n[1] / l, n[2] / l };
  c.Around = around;
  c.Mobility = VertexConstraint::Surface;
  return c;
}

/// A junction-curve vertex slides along its captured curve if it has one and is still on it
/// (else stays fixed).
VertexConstraint CurveConstraint(const TetTopology& topo, int v, const VertexSurroundings* around)
{
  VertexConstraint c;
  if (!around || around->Curve.size() != 2 || MaterialsAround(topo, v) != around->Materials)
  {
    return c;
  }
  const Vec3 d = Sub(around->Curve[1][1], around->Curve[0][0]); // from one end to the other
  if (!(Norm(d) > 0))
  {
    return c;
  }
  c.Tangent = Normalized(d);
  c.Around = around;
  c.Mobility = VertexConstraint::Curve;
  return c;
}

/// A patch vertex: in its plane if its surface faces are exactly coplanar, else sliding.
VertexConstraint PatchConstraint(const TetTopology& topo, int v, const VertexSurroundings* around)
{
  VertexConstraint c;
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
      return SlidingConstraint(around); // curved: only the captured surface may carry v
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
} // namespace

VertexConstraint ComputeConstraint(const TetTopology& topo,
  int v,
  std::uint8_t vertexClass,
  const VertexSurroundings* around)
{
  if (vertexClass == 0)
  {
    VertexConstraint c;
    c.Mobility = VertexConstraint::Free;
    return c;
  }
  if (vertexClass == 1)
  {
    return PatchConstraint(topo, v, around);
  }
  // A curve vertex (three materials; JunctionCurve finds no curve at a corner) slides along
  // its curve; a corner stays.
  return vertexClass == 2 ? CurveConstraint(topo, v, around) : VertexConstraint{};
}

Vec3 ProjectOntoConstraint(const VertexConstraint& c, const Vec3& p)
{
  switch (c.Mobility)
  {
    case VertexConstraint::Surface:
      return ClosestPointOnPatch(c.Around->Patch, p);
    case VertexConstraint::Curve:
      return ClosestPointOnCurve(c.Around->Curve, p);
    default:
      return p;
  }
}

bool KeepsSurfaceNormals(const TetTopology& topo,
  int v,
  const Vec3& p,
  const VertexConstraint& c,
  double cosine)
{
  if (!c.Around || c.Around->Normals.empty())
  {
    return true;
  }
  bool keeps = true;
  ForSurfaceFaces(topo,
    v,
    [&](int t, int f)
    {
      std::int32_t low, high;
      const Vec3 now = OrientedFaceNormal(topo, t, f, v, topo.Point(v), low, high);
      const InterfaceNormal* reference = FindInterface(c.Around->Normals, low, high);
      if (!keeps || !reference)
      {
        return;
      }
      const Vec3 moved = OrientedFaceNormal(topo, t, f, v, p, low, high);
      const double l = Norm(moved), l0 = Norm(now);
      const double before = l0 > 0 ? Dot(now, reference->Normal) / l0 : -1.0;
      keeps = l > 0 &&
              Dot(moved, reference->Normal) / l >= std::min({ cosine, reference->Spread, before });
    });
  return keeps;
}

bool KeepsAnchor(const TetTopology& topo, int v, const Vec3& p, const VertexConstraint& c)
{
  if (!c.Around || !(c.Around->Reach > 0))
  {
    return true;
  }
  const Vec3& anchor = c.Around->Anchor;
  double before = std::numeric_limits<double>::infinity(), after = before;
  ForSurfaceFaces(topo,
    v,
    [&](int t, int f)
    {
      const auto& tet = topo.Tet(t);
      const Vec3* q[3];
      for (int i = 0; i < 3; ++i)
      {
        q[i] = &topo.Point(tet[TetFaces[f][i]]);
      }
      before = std::min(before, Distance(anchor, ClosestOnTriangle(anchor, *q[0], *q[1], *q[2])));
      for (int i = 0; i < 3; ++i)
      {
        q[i] = tet[TetFaces[f][i]] == v ? &p : q[i];
      }
      after = std::min(after, Distance(anchor, ClosestOnTriangle(anchor, *q[0], *q[1], *q[2])));
    });
  return after <= std::max(before, c.Around->Reach);
}

void ConstraintModel::Capture(const TetTopology& topo,
  bool slidePatches,
  bool slideCurves,
  int threads,
  StopFlag* stop)
{
  this->SlidePatches = slidePatches;
  this->SlideCurves = slideCurves;
  this->Around.assign(slidePatches || slideCurves ? topo.NumberOfPoints() : 0, {});
  ParallelFor(0,
    static_cast<std::int64_t>(this->Around.size()),
    256,
    threads,
    stop,
    [&](std::int64_t lo, std::int64_t hi, int)
    {
      for (int v = int(lo); v < int(hi); ++v)
      {
        this->Update(topo, v, true);
      }
    });
  // The vertices around a tip keep their anchors too: the tip's cap is curved beyond its own
  // sharp vertex, and its neighbours slid down the rod (the armadillo's right ear, 4.5 voxels
  // across: one of them 1.8 voxels in 4 slides, each raising its star, the end then one
  // triangle from the tip vertex to the ring 3 voxels back).
  std::vector<char> tip(this->Around.size(), 0);
  for (std::size_t v = 0; v < this->Around.size(); ++v)
  {
    tip[v] = this->Around[v].Reach > 0;
  }
  for (std::size_t v = 0; v < this->Around.size(); ++v)
  {
    VertexSurroundings& a = this->Around[v];
    if (tip[v] || a.Patch.empty() || a.Materials.empty() || a.Materials.front() != Outside)
    {
      continue; // a tip already, or not on the domain boundary (no anchor)
    }
    bool nearTip = false;
    for (int t : topo.VertexTets(static_cast<int>(v)))
    {
      for (int w : topo.Tet(t))
      {
        nearTip = nearTip || tip[w];
      }
    }
    if (nearTip)
    {
      a.Reach = AnchorReach(a.Patch, a.Anchor, false);
    }
  }
}

void ConstraintModel::DropSharpPatches(double maxAngle)
{
  for (VertexSurroundings& a : this->Around)
  {
    if (!IsSmoothPatch(a.Patch, maxAngle))
    {
      a.Patch.clear();
      a.Sharp = true;
    }
  }
  this->SharpAngle = maxAngle;
}

void ConstraintModel::Refresh(const TetTopology& topo, int v)
{
  if (v < static_cast<int>(this->Around.size()))
  {
    this->Update(topo, v, false);
  }
}

void ConstraintModel::Recapture(const TetTopology& topo, int v)
{
  if (v < static_cast<int>(this->Around.size()))
  {
    this->Around[v] = {};
    this->Update(topo, v, true);
  }
}

void ConstraintModel::Update(const TetTopology& topo, int v, bool first)
{
  // A vertex that reached a patch or a curve later (the enhancement, a peel, a relabel) slides
  // on it from then on, as the mesh has it (Algorithm.md section 5, the constraint model); a
  // sharp patch dropped stays dropped.
  VertexSurroundings& a = this->Around[v];
  std::vector<std::int32_t> materials = MaterialsAround(topo, v);
  if (this->SlidePatches && materials.size() == 2 && !a.Sharp)
  {
    const bool late = !first && a.Patch.empty();
    a.Patch = SurfacePatch(topo, v);
    if (first && materials.front() == Outside)
    {
      // The domain boundary only: on the atlases' interfaces the bound cost volume
      // (HarvardOxford 2 mm N 3000 median volume error 3.16 -> 4.33 %).
      a.Anchor = topo.Point(v);
      a.Reach = AnchorReach(a.Patch, a.Anchor, true);
    }
    if (late && this->SharpAngle > 0 && !IsSmoothPatch(a.Patch, this->SharpAngle))
    {
      a.Patch.clear();
      a.Sharp = true;
    }
  }
  if (this->SlideCurves && materials.size() >= 3)
  {
    a.Curve = JunctionCurve(topo, v);
  }
  if (!a.Patch.empty() || !a.Curve.empty())
  {
    a.Normals = InterfaceNormals(topo, v);
    a.Materials = std::move(materials);
  }
}
} // namespace voxeltet
