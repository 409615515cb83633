// SurfaceGuard (SurfaceGuard.h): a grid index of the domain-boundary faces (Insert, Erase,
// Refresh, VertexMoved) and the exact tests of new or moved faces against the indexed ones near
// them (MoveKeepsSurfaceEmbedded, FacesKeepSurfaceEmbedded, TrianglesIntersectImproperly).
#include "Flips/SurfaceGuard.h"

#include "Flips/TetTopology.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace voxeltet
{
namespace
{
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;

Point ToPoint(const Vec3& p)
{
  return Point(p[0], p[1], p[2]);
}

/// Ray s->x lies in the closed sector of the triangle (s, c, d) (all four coplanar).
bool InSector(const Point& s, const Point& c, const Point& d, const Point& x)
{
  return CGAL::coplanar_orientation(s, c, d, x) != CGAL::NEGATIVE &&
         CGAL::coplanar_orientation(s, d, c, x) != CGAL::NEGATIVE;
}

/// The domain-boundary face f of tet t by vertex ids (orientation irrelevant here).
std::array<int, 3> FaceIds(const TetTopology& topo, int t, int f)
{
  const auto& v = topo.Tet(t);
  return { v[TetFaces[f][0]], v[TetFaces[f][1]], v[TetFaces[f][2]] };
}

std::array<Vec3, 3> FacePoints(const TetTopology& topo,
  const std::array<int, 3>& ids,
  int v = -1,
  const Vec3* p = nullptr)
{
  std::array<Vec3, 3> tri;
  for (int k = 0; k < 3; ++k)
  {
    tri[k] = ids[k] == v ? *p : topo.Point(ids[k]);
  }
  return tri;
}
} // namespace

bool TrianglesIntersectImproperly(const std::array<int, 3>& idsA,
  const std::array<Vec3, 3>& a,
  const std::array<int, 3>& idsB,
  const std::array<Vec3, 3>& b)
{
  // Shared vertices by id: ia[k] / ib[k] their positions in A / B.
  int ia[3], ib[3], shared = 0;
  for (int i = 0; i < 3; ++i)
  {
    for (int j = 0; j < 3; ++j)
    {
      if (idsA[i] == idsB[j])
      {
        ia[shared] = i;
        ib[shared] = j;
        ++shared;
      }
    }
  }
  const Point pa[3] = { ToPoint(a[0]), ToPoint(a[1]), ToPoint(a[2]) };
  const Point pb[3] = { ToPoint(b[0]), ToPoint(b[1]), ToPoint(b[2]) };
  if (shared == 3)
  {
    return true;
  }
  if (shared == 0)
  {
    return CGAL::do_intersect(
      Kernel::Triangle_3(pa[0], pa[1], pa[2]), Kernel::Triangle_3(pb[0], pb[1], pb[2]));
  }
  if (shared == 2)
  {
    // Across the shared edge (s, t) the planes meet in its line: only a fold (coplanar, the
    // third vertices on the same side of the edge) overlaps.
    const Point& s = pa[ia[0]];
    const Point& t = pa[ia[1]];
    const Point& x = pa[3 - ia[0] - ia[1]];
    const Point& y = pb[3 - ib[0] - ib[1]];
    return CGAL::orientation(s, t, x, y) == CGAL::COPLANAR &&
           CGAL::coplanar_orientation(s, t, x, y) == CGAL::POSITIVE;
  }
  // One shared vertex s: A = (s, a1, a2), B = (s, b1, b2).
  const Point& s = pa[ia[0]];
  const Point& a1 = pa[(ia[0] + 1) % 3];
  const Point& a2 = pa[(ia[0] + 2) % 3];
  const Point& b1 = pb[(ib[0] + 1) % 3];
  const Point& b2 = pb[(ib[0] + 2) % 3];
  const CGAL::Orientation o1 = CGAL::orientation(s, a1, a2, b1);
  const CGAL::Orientation o2 = CGAL::orientation(s, a1, a2, b2);
  if (o1 == o2 && o1 != CGAL::COPLANAR)
  {
    return false; // B off A's plane but at s: the common case of two faces around a vertex
  }
  const CGAL::Orientation o3 = CGAL::orientation(s, b1, b2, a1);
  if (o3 != CGAL::COPLANAR && o3 == CGAL::orientation(s, b1, b2, a2))
  {
    return false;
  }
  if (o1 == CGAL::COPLANAR && o2 == CGAL::COPLANAR)
  {
    // In one plane: the triangles overlap beyond s exactly when their sectors at s share a
    // ray, i.e. a boundary ray of one lies in the other's closed sector.
    return InSector(s, b1, b2, a1) || InSector(s, b1, b2, a2) || InSector(s, a1, a2, b1) ||
           InSector(s, a1, a2, b2);
  }
  // Different planes: both triangles meet the planes' common line in a segment from s; they
  // overlap beyond s exactly when the far end of one (on the opposite edge) lies in the other.
  return CGAL::do_intersect(Kernel::Segment_3(a1, a2), Kernel::Triangle_3(s, b1, b2)) ||
         CGAL::do_intersect(Kernel::Segment_3(b1, b2), Kernel::Triangle_3(s, a1, a2));
}

SurfaceGuard::SurfaceGuard(const TetTopology& topo)
{
  // The grid spans the points; its cell is the mean boundary edge length (a face then meets a
  // few cells and a cell holds a few faces), coarsened to at most ~4 cells per face.
  Vec3 lo{ std::numeric_limits<double>::infinity(),
    std::numeric_limits<double>::infinity(),
    std::numeric_limits<double>::infinity() };
  Vec3 hi{ -lo[0], -lo[1], -lo[2] };
  for (int v = 0; v < topo.NumberOfPoints(); ++v)
  {
    for (int k = 0; k < 3; ++k)
    {
      lo[k] = std::min(lo[k], topo.Point(v)[k]);
      hi[k] = std::max(hi[k], topo.Point(v)[k]);
    }
  }
  std::vector<int> faces;
  double edges = 0;
  for (int t = 0; t < topo.NumberOfSlots(); ++t)
  {
    for (int f = 0; f < 4 && topo.Alive(t); ++f)
    {
      if (topo.Neighbor(t, f) < 0)
      {
        faces.push_back(4 * t + f);
        const auto tri = FacePoints(topo, FaceIds(topo, t, f));
        for (int e = 0; e < 3; ++e)
        {
          const Vec3& x = tri[e];
          const Vec3& y = tri[(e + 1) % 3];
          edges += std::sqrt((x[0] - y[0]) * (x[0] - y[0]) + (x[1] - y[1]) * (x[1] - y[1]) +
                             (x[2] - y[2]) * (x[2] - y[2]));
        }
      }
    }
  }
  if (faces.empty() || !(hi[0] >= lo[0]))
  {
    this->Buckets.resize(1);
    return;
  }
  double cell = edges / (3.0 * faces.size());
  const double extent = std::max({ hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1e-300 });
  cell = cell > 0 ? cell : extent;
  const double limit = 4.0 * faces.size() + 64.0;
  for (int round = 0; round < 64; ++round)
  {
    double cells = 1;
    for (int k = 0; k < 3; ++k)
    {
      cells *= std::floor((hi[k] - lo[k]) / cell) + 1;
    }
    if (cells <= limit)
    {
      break;
    }
    cell *= std::max(1.01, std::cbrt(cells / limit));
  }
  this->Origin = lo;
  this->InverseCell = 1.0 / cell;
  for (int k = 0; k < 3; ++k)
  {
    this->Dims[k] = static_cast<int>(std::floor((hi[k] - lo[k]) / cell)) + 1;
  }
  this->Buckets.resize(static_cast<std::size_t>(this->Dims[0]) * this->Dims[1] * this->Dims[2]);
  this->Boxes.reserve(faces.size() * 2);
  for (int id : faces)
  {
    this->Insert(id, this->RangeOf(FacePoints(topo, FaceIds(topo, id / 4, id % 4))));
  }
}

SurfaceGuard::CellRange SurfaceGuard::RangeOf(const std::array<Vec3, 3>& tri) const
{
  CellRange r;
  for (int k = 0; k < 3; ++k)
  {
    const double lo = std::min({ tri[0][k], tri[1][k], tri[2][k] });
    const double hi = std::max({ tri[0][k], tri[1][k], tri[2][k] });
    // Monotone in the coordinate, clamped: overlapping boxes always share a cell.
    auto cellOf = [&](double x)
    {
      const double c = std::floor((x - this->Origin[k]) * this->InverseCell);
      return static_cast<int>(std::clamp(c, 0.0, static_cast<double>(this->Dims[k] - 1)));
    };
    r.Lo[k] = cellOf(lo);
    r.Hi[k] = cellOf(hi);
  }
  return r;
}

void SurfaceGuard::Insert(int face, const CellRange& r)
{
  for (int k = r.Lo[2]; k <= r.Hi[2]; ++k)
  {
    for (int j = r.Lo[1]; j <= r.Hi[1]; ++j)
    {
      for (int i = r.Lo[0]; i <= r.Hi[0]; ++i)
      {
        this->Buckets[(static_cast<std::size_t>(k) * this->Dims[1] + j) * this->Dims[0] + i]
          .push_back(face);
      }
    }
  }
  this->Boxes[face] = r;
}

void SurfaceGuard::Erase(int face)
{
  const auto it = this->Boxes.find(face);
  if (it == this->Boxes.end())
  {
    return;
  }
  const CellRange r = it->second;
  for (int k = r.Lo[2]; k <= r.Hi[2]; ++k)
  {
    for (int j = r.Lo[1]; j <= r.Hi[1]; ++j)
    {
      for (int i = r.Lo[0]; i <= r.Hi[0]; ++i)
      {
        auto& bucket =
          this->Buckets[(static_cast<std::size_t>(k) * this->Dims[1] + j) * this->Dims[0] + i];
        const auto at = std::find(bucket.begin(), bucket.end(), face);
        if (at != bucket.end())
        {
          *at = bucket.back();
          bucket.pop_back();
        }
      }
    }
  }
  this->Boxes.erase(it);
}

void SurfaceGuard::Collect(const CellRange& r, std::vector<int>& found) const
{
  found.clear();
  for (int k = r.Lo[2]; k <= r.Hi[2]; ++k)
  {
    for (int j = r.Lo[1]; j <= r.Hi[1]; ++j)
    {
      for (int i = r.Lo[0]; i <= r.Hi[0]; ++i)
      {
        const auto& bucket =
          this->Buckets[(static_cast<std::size_t>(k) * this->Dims[1] + j) * this->Dims[0] + i];
        found.insert(found.end(), bucket.begin(), bucket.end());
      }
    }
  }
  std::sort(found.begin(), found.end());
  found.erase(std::unique(found.begin(), found.end()), found.end());
}

template<typename Skip>
bool SurfaceGuard::MeetsIndexed(const TetTopology& topo,
  const std::array<int, 3>& ids,
  const std::array<Vec3, 3>& tri,
  int v,
  const Vec3& p,
  Skip skip)
{
  this->Collect(this->RangeOf(tri), this->Found);
  for (int g : this->Found)
  {
    if (skip(g))
    {
      continue;
    }
    const std::array<int, 3> other = FaceIds(topo, g / 4, g % 4);
    const std::array<Vec3, 3> otherTri = FacePoints(topo, other, v, &p);
    // Boxes first (cheap, and exact: no rounding in min/max).
    bool apart = false;
    for (int k = 0; k < 3 && !apart; ++k)
    {
      apart = std::max({ tri[0][k], tri[1][k], tri[2][k] }) <
                std::min({ otherTri[0][k], otherTri[1][k], otherTri[2][k] }) ||
              std::max({ otherTri[0][k], otherTri[1][k], otherTri[2][k] }) <
                std::min({ tri[0][k], tri[1][k], tri[2][k] });
    }
    if (apart)
    {
      continue;
    }
    ++this->PairTests;
    if (TrianglesIntersectImproperly(ids, tri, other, otherTri))
    {
      return true;
    }
  }
  return false;
}

bool SurfaceGuard::MoveKeepsSurfaceEmbedded(const TetTopology& topo, int v, const Vec3& p)
{
  // v's boundary faces: moved together, so they are tested against one another explicitly
  // (their indexed boxes are those of the old position).
  std::vector<int> fan;
  for (int t : topo.VertexTets(v))
  {
    for (int f = 0; f < 4; ++f)
    {
      if (topo.Tet(t)[f] != v && topo.Neighbor(t, f) < 0)
      {
        fan.push_back(4 * t + f);
      }
    }
  }
  if (fan.empty())
  {
    return true; // an interior vertex: its positive star is enough
  }
  std::sort(fan.begin(), fan.end());
  auto inFan = [&fan](int g) { return std::binary_search(fan.begin(), fan.end(), g); };
  for (std::size_t i = 0; i < fan.size(); ++i)
  {
    const std::array<int, 3> ids = FaceIds(topo, fan[i] / 4, fan[i] % 4);
    const std::array<Vec3, 3> tri = FacePoints(topo, ids, v, &p);
    if (this->MeetsIndexed(topo, ids, tri, v, p, inFan))
    {
      ++this->Refused;
      return false;
    }
    for (std::size_t j = i + 1; j < fan.size(); ++j)
    {
      const std::array<int, 3> other = FaceIds(topo, fan[j] / 4, fan[j] % 4);
      ++this->PairTests;
      if (TrianglesIntersectImproperly(ids, tri, other, FacePoints(topo, other, v, &p)))
      {
        ++this->Refused;
        return false;
      }
    }
  }
  return this->SweepKeepsSurfaceEmbedded(topo, v, p, fan);
}

bool SurfaceGuard::SweepKeepsSurfaceEmbedded(const TetTopology& topo,
  int v,
  const Vec3& p,
  std::vector<int> fan)
{
  // The end positions alone miss a surface passed through entirely: a small void closed by
  // v's fan and one more face (four faces around a tetrahedral hole) turns inside out when v
  // crosses that face, and its four faces still meet properly (fuzz volume 11/73 with the
  // surface fit). On the straight path the star stays positive (orientation is affine in v),
  // fan face (v, a, b) sweeps the tetrahedron (v, p, a, b); the surface stays embedded all the
  // way when no other face meets the sides (v, p, a) nor has a vertex inside the tetrahedra.
  const Vec3& from = topo.Point(v);
  if (from == p)
  {
    return true;
  }
  std::sort(fan.begin(), fan.end());
  auto inFan = [&fan](int g) { return std::binary_search(fan.begin(), fan.end(), g); };
  std::vector<std::array<int, 2>> edges; // the fan faces' edges opposite v
  std::vector<int> link;
  for (int g : fan)
  {
    std::array<int, 2> e{ -1, -1 };
    int k = 0;
    for (int w : FaceIds(topo, g / 4, g % 4))
    {
      if (w != v && k < 2)
      {
        e[k++] = w;
      }
    }
    edges.push_back(e);
    link.insert(link.end(), e.begin(), e.end());
  }
  std::sort(link.begin(), link.end());
  link.erase(std::unique(link.begin(), link.end()), link.end());
  const Point p0 = ToPoint(from), p1 = ToPoint(p);
  for (int a : link)
  {
    const std::array<Vec3, 3> side{ from, p, topo.Point(a) };
    // A degenerate side (a on the path's line) is refused: the exact tests need a triangle.
    if (CGAL::collinear(p0, p1, ToPoint(side[2])) ||
        this->MeetsIndexed(topo, { v, -2, a }, side, v, p, inFan))
    {
      ++this->Refused;
      return false;
    }
  }
  for (const auto& e : edges)
  {
    if (this->VertexInSweep(topo, v, p, e, inFan))
    {
      ++this->Refused;
      return false;
    }
  }
  return true;
}

template<typename Skip>
bool SurfaceGuard::VertexInSweep(const TetTopology& topo,
  int v,
  const Vec3& p,
  const std::array<int, 2>& e,
  Skip skip)
{
  const Point q[4] = {
    ToPoint(topo.Point(v)), ToPoint(p), ToPoint(topo.Point(e[0])), ToPoint(topo.Point(e[1]))
  };
  const CGAL::Orientation o = CGAL::orientation(q[0], q[1], q[2], q[3]);
  if (o == CGAL::COPLANAR)
  {
    return false; // a flat sweep has no inside; its sides were tested
  }
  CellRange r = this->RangeOf({ topo.Point(v), p, topo.Point(e[0]) });
  const CellRange s = this->RangeOf({ topo.Point(v), p, topo.Point(e[1]) });
  for (int k = 0; k < 3; ++k)
  {
    r.Lo[k] = std::min(r.Lo[k], s.Lo[k]);
    r.Hi[k] = std::max(r.Hi[k], s.Hi[k]);
  }
  this->Collect(r, this->Found);
  for (int g : this->Found)
  {
    for (int w : FaceIds(topo, g / 4, g % 4))
    {
      if (skip(g) || w == e[0] || w == e[1])
      {
        continue;
      }
      const Point x = ToPoint(topo.Point(w));
      if (CGAL::orientation(x, q[1], q[2], q[3]) == o &&
          CGAL::orientation(q[0], x, q[2], q[3]) == o &&
          CGAL::orientation(q[0], q[1], x, q[3]) == o &&
          CGAL::orientation(q[0], q[1], q[2], x) == o)
      {
        return true;
      }
    }
  }
  return false;
}

bool SurfaceGuard::FacesKeepSurfaceEmbedded(const TetTopology& topo,
  const std::vector<std::array<int, 3>>& faces,
  const std::vector<int>& ignored)
{
  auto skip = [&ignored](int g)
  { return std::find(ignored.begin(), ignored.end(), g / 4) != ignored.end(); };
  for (std::size_t i = 0; i < faces.size(); ++i)
  {
    const std::array<Vec3, 3> tri = FacePoints(topo, faces[i]);
    if (this->MeetsIndexed(topo, faces[i], tri, -1, tri[0], skip))
    {
      ++this->Refused;
      return false;
    }
    for (std::size_t j = i + 1; j < faces.size(); ++j)
    {
      ++this->PairTests;
      if (TrianglesIntersectImproperly(faces[i], tri, faces[j], FacePoints(topo, faces[j])))
      {
        ++this->Refused;
        return false;
      }
    }
  }
  return true;
}

std::size_t SurfaceGuard::CountImproperPairs(const TetTopology& topo) const
{
  std::vector<int> faces;
  for (const auto& entry : this->Boxes)
  {
    faces.push_back(entry.first);
  }
  std::sort(faces.begin(), faces.end());
  std::size_t pairs = 0;
  for (int id : faces)
  {
    const std::array<int, 3> ids = FaceIds(topo, id / 4, id % 4);
    const std::array<Vec3, 3> tri = FacePoints(topo, ids);
    std::vector<int> near;
    this->Collect(this->RangeOf(tri), near);
    for (int g : near)
    {
      if (g > id)
      {
        const std::array<int, 3> other = FaceIds(topo, g / 4, g % 4);
        if (TrianglesIntersectImproperly(ids, tri, other, FacePoints(topo, other)))
        {
          ++pairs;
        }
      }
    }
  }
  return pairs;
}

void SurfaceGuard::Refresh(const TetTopology& topo, const std::vector<int>& tets)
{
  for (int t : tets)
  {
    for (int f = 0; f < 4; ++f)
    {
      const int id = 4 * t + f;
      const bool boundary = topo.Alive(t) && topo.Neighbor(t, f) < 0;
      const bool indexed = this->Boxes.count(id) != 0;
      if (indexed && !boundary)
      {
        this->Erase(id);
      }
      else if (boundary && !indexed)
      {
        this->Insert(id, this->RangeOf(FacePoints(topo, FaceIds(topo, t, f))));
      }
    }
  }
}

void SurfaceGuard::VertexMoved(const TetTopology& topo, int v)
{
  for (int t : topo.VertexTets(v))
  {
    for (int f = 0; f < 4; ++f)
    {
      if (topo.Tet(t)[f] != v && topo.Neighbor(t, f) < 0)
      {
        this->Erase(4 * t + f);
        this->Insert(4 * t + f, this->RangeOf(FacePoints(topo, FaceIds(topo, t, f))));
      }
    }
  }
}
} // namespace voxeltet
