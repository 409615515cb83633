// SurfaceFlip (Flips.h): surface edges inside one patch flipped where their two surface faces
// are coplanar, exactly, or within the tolerance on an interface (or on the domain boundary,
// where the caller judges by the image), and the MaterialVolumeBudget that bounds the volume
// the inexact interface ones move (Documentation/Algorithm.md section 5).
#include "Common/MeshValidity.h"
#include "Common/Vec3.h"
#include "Flips/Flips.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace voxeltet
{
namespace
{
/// Whether the triangles (a,b,c) and (a,b,d) lie in one plane with c, d on opposite sides
/// of ab, within the tolerance (1 = exactly, with exact predicates).
bool Coplanar(const FlipContext& ctx, double cosine, int a, int b, int c, int d)
{
  const TetTopology& t = ctx.Topology;
  if (cosine >= 1.0)
  {
    return ExactOrientation(t.Point(a), t.Point(b), t.Point(c), t.Point(d)) == 0;
  }
  auto normal = [&t](int p, int q, int r)
  { return Normalized(Cross(Sub(t.Point(q), t.Point(p)), Sub(t.Point(r), t.Point(p)))); };
  // Both triangles oriented (a,b,.) then (b,a,.): coplanar means parallel normals.
  return Dot(normal(a, b, c), normal(b, a, d)) >= cosine;
}

bool EdgeExists(const TetTopology& topo, int c, int d)
{
  const bool fewer = topo.VertexTets(c).size() <= topo.VertexTets(d).size();
  const int from = fewer ? c : d, to = fewer ? d : c;
  const auto& star = topo.VertexTets(from);
  return std::any_of(star.begin(),
    star.end(),
    [&](int t)
    {
      const auto& v = topo.Tet(t);
      return std::find(v.begin(), v.end(), to) != v.end();
    });
}

/// Inexact coplanarity: the volume between the old and the new surface, |vol(a,b,c,d)|, must
/// fit the budget of each material it changes (both sides of an interface). Returns it, or a
/// negative value when it does not fit.
double BudgetedVolumeChange(const FlipContext& ctx,
  const std::vector<int>& tets,
  std::size_t first,
  int a,
  int b,
  int c,
  int d)
{
  const TetTopology& t = ctx.Topology;
  if (!ctx.Budget)
  {
    return -1.0;
  }
  const double dv = std::abs(SignedVolume(t.Point(a), t.Point(b), t.Point(c), t.Point(d)));
  // Per sector (tets [0, first), then [first, end)): its material and its volume.
  for (std::size_t lo = 0; lo < tets.size();)
  {
    const std::size_t hi = lo == 0 ? first : tets.size();
    double local = 0.0;
    for (std::size_t i = lo; i < hi; ++i)
    {
      local += t.Volume(tets[i]);
    }
    if (!ctx.Budget->Allows(t.Material(tets[lo]), dv, local))
    {
      return -1.0;
    }
    lo = hi;
  }
  return dv;
}
} // namespace

MaterialVolumeBudget::MaterialVolumeBudget(const TetTopology& topology)
{
  for (int t = 0; t < topology.NumberOfSlots(); ++t)
  {
    if (topology.Alive(t))
    {
      this->Labels.push_back(topology.Material(t));
    }
  }
  std::sort(this->Labels.begin(), this->Labels.end());
  this->Labels.erase(std::unique(this->Labels.begin(), this->Labels.end()), this->Labels.end());
  this->Volumes.assign(this->Labels.size(), 0.0);
  this->Used.assign(this->Labels.size(), 0.0);
  for (int t = 0; t < topology.NumberOfSlots(); ++t)
  {
    if (topology.Alive(t))
    {
      this->Volumes[this->Index(topology.Material(t))] += topology.Volume(t);
    }
  }
}

int MaterialVolumeBudget::Index(std::int32_t m) const
{
  const auto it = std::lower_bound(this->Labels.begin(), this->Labels.end(), m);
  return it != this->Labels.end() && *it == m ? static_cast<int>(it - this->Labels.begin()) : -1;
}

bool MaterialVolumeBudget::Allows(std::int32_t m, double dv, double local) const
{
  const int i = this->Index(m);
  return i >= 0 && dv <= PerFlipFraction * local &&
         this->Used[i] + dv <= TotalFraction * this->Volumes[i];
}

void MaterialVolumeBudget::Charge(std::int32_t m, double dv)
{
  const int i = this->Index(m);
  if (i >= 0)
  {
    this->Used[i] += dv;
  }
}

double MaterialVolumeBudget::Volume(std::int32_t m) const
{
  const int i = this->Index(m);
  return i >= 0 ? this->Volumes[i] : 0.0;
}

double MaterialVolumeBudget::Spent(std::int32_t m) const
{
  const int i = this->Index(m);
  return i >= 0 ? this->Used[i] : 0.0;
}

namespace
{
/// The ring of a surface edge (a,b) as the sectors the flip re-triangulates: an open ring of
/// one material (domain boundary, one sector), or a closed ring of two materials in two
/// contiguous sectors (one interface patch), rotated so that a sector starts at ring[0];
/// returns the tets of the first sector (0 if the edge is neither). ring ends closed.
std::size_t SurfaceSectors(const TetTopology& topo,
  bool closed,
  std::vector<int>& tets,
  std::vector<int>& ring)
{
  const std::size_t n = tets.size();
  if (!closed)
  {
    const bool one = std::all_of(
      tets.begin(), tets.end(), [&](int t) { return topo.Material(t) == topo.Material(tets[0]); });
    return one ? n : 0;
  }
  std::vector<std::size_t> changes; // i where the material differs from tet i-1's
  for (std::size_t i = 0; i < n; ++i)
  {
    if (topo.Material(tets[i]) != topo.Material(tets[(i + n - 1) % n]))
    {
      changes.push_back(i);
    }
  }
  if (changes.size() != 2)
  {
    return 0; // inside one material, or a junction curve of three or more sectors
  }
  std::rotate(tets.begin(), tets.begin() + changes[0], tets.end());
  std::rotate(ring.begin(), ring.begin() + changes[0], ring.end());
  ring.push_back(ring[0]);
  return changes[1] - changes[0];
}

/// The sector's tets (a, b, ring[i], ring[i+1]) for i in [first, last) re-split around the
/// new surface edge (ring[first], ring[last]): the best triangulation of its polygon, beating
/// the bound, apexes a and b (Klincsek, as an edge removal inside the sector).
bool ResplitSector(const FlipContext& c,
  int a,
  int b,
  const std::vector<int>& ring,
  std::size_t first,
  std::size_t last,
  double bound,
  std::int32_t material,
  std::vector<NewTet>& out)
{
  const std::vector<int> polygon(ring.begin() + first, ring.begin() + last + 1);
  std::vector<std::array<int, 3>> triangles;
  if (!BestRingTriangulation(c, a, b, polygon, bound, triangles))
  {
    return false;
  }
  for (const auto& t : triangles)
  {
    out.push_back({ { a, t[0], t[1], t[2] }, material });
    out.push_back({ { b, t[0], t[2], t[1] }, material });
  }
  return true;
}

bool OnSurface(const FlipContext& c, int tet, int a, int b, const int e[2])
{
  if (c.Classes)
  {
    return (*c.Classes)[a] > 0 && (*c.Classes)[b] > 0;
  }
  // Without classes: only a tet with a surface face at the edge (the 2-2 and 4-4 cases).
  for (int f = 0; f < 4; ++f)
  {
    if (f != e[0] && f != e[1] && c.Topology.IsSurfaceFace(tet, f))
    {
      return true;
    }
  }
  return false;
}
} // namespace

void SurfaceFlip::Propose(const FlipContext& c, int tet, std::vector<FlipCandidate>& out)
{
  const TetTopology& topo = c.Topology;
  std::vector<int> tets, ring;
  for (const auto& e : TetEdges)
  {
    const int a = topo.Tet(tet)[e[0]], b = topo.Tet(tet)[e[1]];
    if (!OnSurface(c, tet, a, b, e))
    {
      continue;
    }
    const bool closed = topo.EdgeRing(a, b, tets, ring, tet);
    const std::size_t first = tets.empty() ? 0 : SurfaceSectors(topo, closed, tets, ring);
    const std::size_t n = tets.size(), second = n - first;
    // Each sector keeps at least one triangle (a single tet would be the lens itself).
    const int most = c.MaximumRingSize;
    if (first < 2 || first > std::size_t(most) ||
        (closed && (second < 2 || second > std::size_t(most))))
    {
      continue;
    }
    const int cv = ring[0], dv = ring[first];
    // The tolerance is for interfaces; the domain boundary, which the surface fit and the
    // sliding shape, keeps exact 2-2 flips (with 5 deg there too, a torus's min dihedral fell
    // from 32.1 to 25.6 deg and the fit's accuracy tests failed: Algorithm.md section 5),
    // but for the bad tets the session judges by the image (BoundaryCosine).
    const double cosine = closed ? c.CoplanarCosine : c.BoundaryCosine;
    if (!Coplanar(c, cosine, a, b, cv, dv) || EdgeExists(topo, cv, dv))
    {
      continue;
    }
    const double moved =
      cosine >= 1.0 || !closed ? 0.0 : BudgetedVolumeChange(c, tets, first, a, b, cv, dv);
    if (moved < 0.0)
    {
      continue;
    }
    double bound = c.ImprovingOnly ? std::numeric_limits<double>::infinity()
                                   : -std::numeric_limits<double>::infinity();
    for (int t : tets)
    {
      bound = c.ImprovingOnly ? std::min(bound, c.TetQuality(t)) : bound;
    }
    FlipCandidate cand;
    cand.Kind = closed ? FlipKind::Boundary44 : FlipKind::Boundary22;
    cand.Change = closed ? SurfaceChange::None : SurfaceChange::DomainBoundary;
    cand.VolumeChange = moved;
    if (ResplitSector(c, a, b, ring, 0, first, bound, topo.Material(tets[0]), cand.New) &&
        (!closed ||
          ResplitSector(c, a, b, ring, first, n, bound, topo.Material(tets[first]), cand.New)))
    {
      cand.Old = tets;
      out.push_back(std::move(cand));
    }
  }
}

} // namespace voxeltet
