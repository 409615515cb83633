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

/// The bounding box of n points (exact: min and max do not round).
SurfaceGuard::Box BoxOf(const Vec3* points, std::size_t n)
{
  SurfaceGuard::Box b{ points[0], points[0] };
  for (std::size_t i = 1; i < n; ++i)
  {
    for (int k = 0; k < 3; ++k)
    {
      b.Lo[k] = std::min(b.Lo[k], points[i][k]);
      b.Hi[k] = std::max(b.Hi[k], points[i][k]);
    }
  }
  return b;
}

bool Meet(const SurfaceGuard::Box& a, const SurfaceGuard::Box& b)
{
  return a.Lo[0] <= b.Hi[0] && b.Lo[0] <= a.Hi[0] && a.Lo[1] <= b.Hi[1] && b.Lo[1] <= a.Hi[1] &&
         a.Lo[2] <= b.Hi[2] && b.Lo[2] <= a.Hi[2];
}

bool Contains(const SurfaceGuard::Box& b, const Vec3& x)
{
  return b.Lo[0] <= x[0] && x[0] <= b.Hi[0] && b.Lo[1] <= x[1] && x[1] <= b.Hi[1] &&
         b.Lo[2] <= x[2] && x[2] <= b.Hi[2];
}

/// The next query stamp of a dedupe array (SurfaceGuard::EntrySeen): all stamps reset when the
/// counter wraps.
unsigned NextQuery(unsigned& query, std::vector<unsigned>& a, std::vector<unsigned>& b)
{
  if (++query == 0)
  {
    std::fill(a.begin(), a.end(), 0u);
    std::fill(b.begin(), b.end(), 0u);
    query = 1;
  }
  return query;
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
  this->VertexSeen.assign(topo.NumberOfPoints(), 0u);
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
  for (int id : faces)
  {
    this->Insert(id, FacePoints(topo, FaceIds(topo, id / 4, id % 4)));
  }
}

SurfaceGuard::CellRange SurfaceGuard::RangeOf(const Box& box) const
{
  CellRange r;
  for (int k = 0; k < 3; ++k)
  {
    // Monotone in the coordinate, clamped: overlapping boxes always share a cell.
    auto cellOf = [&](double x)
    {
      const double c = std::floor((x - this->Origin[k]) * this->InverseCell);
      return static_cast<int>(std::clamp(c, 0.0, static_cast<double>(this->Dims[k] - 1)));
    };
    r.Lo[k] = cellOf(box.Lo[k]);
    r.Hi[k] = cellOf(box.Hi[k]);
  }
  return r;
}

void SurfaceGuard::Insert(int face, const std::array<Vec3, 3>& tri)
{
  if (face >= static_cast<int>(this->EntryIds.size()))
  {
    this->EntryIds.resize(face + 1, -1);
  }
  int id = this->EntryIds[face];
  if (id < 0 && !this->FreeEntries.empty())
  {
    id = this->FreeEntries.back();
    this->FreeEntries.pop_back();
  }
  else if (id < 0)
  {
    id = static_cast<int>(this->Entries.size());
    this->Entries.emplace_back();
    this->EntrySeen.push_back(0u);
  }
  this->EntryIds[face] = id;
  Entry& entry = this->Entries[id];
  entry.Bounds = BoxOf(tri.data(), 3);
  entry.Range = this->RangeOf(entry.Bounds);
  ++this->Indexed;
  const CellRange& r = entry.Range;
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
}

void SurfaceGuard::Erase(int face)
{
  const int id = this->EntryOf(face);
  if (id < 0)
  {
    return;
  }
  const CellRange r = this->Entries[id].Range;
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
  this->EntryIds[face] = -1;
  this->FreeEntries.push_back(id);
  --this->Indexed;
}

void SurfaceGuard::FacesNear(const Box& box, std::vector<int>& found) const
{
  found.clear();
  if (this->Entries.empty())
  {
    return;
  }
  const unsigned query = NextQuery(this->Query, this->EntrySeen, this->VertexSeen);
  const CellRange r = this->RangeOf(box);
  for (int k = r.Lo[2]; k <= r.Hi[2]; ++k)
  {
    for (int j = r.Lo[1]; j <= r.Hi[1]; ++j)
    {
      for (int i = r.Lo[0]; i <= r.Hi[0]; ++i)
      {
        for (int g :
          this->Buckets[(static_cast<std::size_t>(k) * this->Dims[1] + j) * this->Dims[0] + i])
        {
          const int id = this->EntryIds[g];
          if (this->EntrySeen[id] != query)
          {
            this->EntrySeen[id] = query;
            if (Meet(this->Entries[id].Bounds, box))
            {
              found.push_back(g);
            }
          }
        }
      }
    }
  }
}

template<typename Skip>
void SurfaceGuard::GatherNear(const Box& region, Skip skip)
{
  this->FacesNear(region, this->Near);
  this->Near.erase(std::remove_if(this->Near.begin(), this->Near.end(), skip), this->Near.end());
}

bool SurfaceGuard::MeetsNear(const TetTopology& topo,
  const std::array<int, 3>& ids,
  const std::array<Vec3, 3>& tri)
{
  // Only faces whose boxes meet the triangle's can meet it (the boxes are exact); no face of
  // Near holds the moved vertex (all its boundary faces are its fan), so their points are the
  // current ones.
  const Box box = BoxOf(tri.data(), 3);
  for (int g : this->Near)
  {
    if (!Meet(this->Entries[this->EntryIds[g]].Bounds, box))
    {
      continue;
    }
    const std::array<int, 3> other = FaceIds(topo, g / 4, g % 4);
    ++this->PairTests;
    if (TrianglesIntersectImproperly(ids, tri, other, FacePoints(topo, other)))
    {
      return true;
    }
  }
  return false;
}

bool SurfaceGuard::MoveKeepsSurfaceEmbedded(const TetTopology& topo, int v, const Vec3& p)
{
  // v's boundary faces: moved together, so they are tested against one another explicitly
  // (their indexed boxes are those of the old position). Scratch members: no allocation.
  std::vector<int>& fan = this->Fan;
  fan.clear();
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
  // The fan's faces with v at p, once.
  this->FanIds.resize(fan.size());
  this->FanPoints.resize(fan.size());
  std::vector<Vec3>& corners = this->Corners;
  corners.assign({ topo.Point(v), p });
  for (std::size_t i = 0; i < fan.size(); ++i)
  {
    this->FanIds[i] = FaceIds(topo, fan[i] / 4, fan[i] % 4);
    this->FanPoints[i] = FacePoints(topo, this->FanIds[i], v, &p);
    corners.insert(corners.end(), this->FanPoints[i].begin(), this->FanPoints[i].end());
  }
  // Every test below (the fan at p, the sides and tets it sweeps) lies in the box of v's two
  // positions and the fan's corners.
  this->GatherNear(BoxOf(corners.data(), corners.size()),
    [&fan](int g) { return std::binary_search(fan.begin(), fan.end(), g); });
  for (std::size_t i = 0; i < fan.size(); ++i)
  {
    const std::array<int, 3>& ids = this->FanIds[i];
    const std::array<Vec3, 3>& tri = this->FanPoints[i];
    if (this->MeetsNear(topo, ids, tri))
    {
      ++this->Refused;
      return false;
    }
    for (std::size_t j = i + 1; j < fan.size(); ++j)
    {
      ++this->PairTests;
      if (TrianglesIntersectImproperly(ids, tri, this->FanIds[j], this->FanPoints[j]))
      {
        ++this->Refused;
        return false;
      }
    }
  }
  return this->SweepKeepsSurfaceEmbedded(topo, v, p);
}

bool SurfaceGuard::SweepKeepsSurfaceEmbedded(const TetTopology& topo, int v, const Vec3& p)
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
  std::vector<std::array<int, 2>>& edges = this->FanEdges; // the fan faces' edges opposite v
  std::vector<int>& link = this->Link;
  edges.clear();
  link.clear();
  for (const auto& ids : this->FanIds)
  {
    std::array<int, 2> e{ -1, -1 };
    int k = 0;
    for (int w : ids)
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
    if (CGAL::collinear(p0, p1, ToPoint(side[2])) || this->MeetsNear(topo, { v, -2, a }, side))
    {
      ++this->Refused;
      return false;
    }
  }
  // The vertices of Near, once each: one strictly inside a swept tet lies in the region, so
  // its faces' boxes meet it.
  this->NearVertices.clear();
  const unsigned query = NextQuery(this->Query, this->EntrySeen, this->VertexSeen);
  for (int g : this->Near)
  {
    for (int w : FaceIds(topo, g / 4, g % 4))
    {
      if (this->VertexSeen[w] != query)
      {
        this->VertexSeen[w] = query;
        this->NearVertices.push_back(w);
      }
    }
  }
  for (const auto& e : edges)
  {
    if (this->VertexInSweep(topo, v, p, e))
    {
      ++this->Refused;
      return false;
    }
  }
  return true;
}

bool SurfaceGuard::VertexInSweep(const TetTopology& topo,
  int v,
  const Vec3& p,
  const std::array<int, 2>& e)
{
  const Vec3 corners[4] = { topo.Point(v), p, topo.Point(e[0]), topo.Point(e[1]) };
  const Point q[4] = {
    ToPoint(corners[0]), ToPoint(corners[1]), ToPoint(corners[2]), ToPoint(corners[3])
  };
  const CGAL::Orientation o = CGAL::orientation(q[0], q[1], q[2], q[3]);
  if (o == CGAL::COPLANAR)
  {
    return false; // a flat sweep has no inside; its sides were tested
  }
  const Box box = BoxOf(corners, 4);
  for (int w : this->NearVertices)
  {
    // Outside the tet's box is outside the tet (exact comparisons).
    if (w == e[0] || w == e[1] || !Contains(box, topo.Point(w)))
    {
      continue;
    }
    const Point x = ToPoint(topo.Point(w));
    if (CGAL::orientation(x, q[1], q[2], q[3]) == o &&
        CGAL::orientation(q[0], x, q[2], q[3]) == o &&
        CGAL::orientation(q[0], q[1], x, q[3]) == o && CGAL::orientation(q[0], q[1], q[2], x) == o)
    {
      return true;
    }
  }
  return false;
}

bool SurfaceGuard::FacesKeepSurfaceEmbedded(const TetTopology& topo,
  const std::vector<std::array<int, 3>>& faces,
  const std::vector<int>& ignored)
{
  std::vector<std::array<Vec3, 3>> tris;
  std::vector<Vec3> corners;
  for (const auto& ids : faces)
  {
    tris.push_back(FacePoints(topo, ids));
    corners.insert(corners.end(), tris.back().begin(), tris.back().end());
  }
  if (faces.empty())
  {
    return true;
  }
  this->GatherNear(BoxOf(corners.data(), corners.size()),
    [&ignored](int g)
    { return std::find(ignored.begin(), ignored.end(), g / 4) != ignored.end(); });
  for (std::size_t i = 0; i < faces.size(); ++i)
  {
    if (this->MeetsNear(topo, faces[i], tris[i]))
    {
      ++this->Refused;
      return false;
    }
    for (std::size_t j = i + 1; j < faces.size(); ++j)
    {
      ++this->PairTests;
      if (TrianglesIntersectImproperly(faces[i], tris[i], faces[j], tris[j]))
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
  std::size_t pairs = 0;
  std::vector<int> near;
  for (int id = 0; id < static_cast<int>(this->EntryIds.size()); ++id)
  {
    if (this->EntryIds[id] < 0)
    {
      continue;
    }
    const std::array<int, 3> ids = FaceIds(topo, id / 4, id % 4);
    const std::array<Vec3, 3> tri = FacePoints(topo, ids);
    this->FacesNear(this->Entries[this->EntryIds[id]].Bounds, near);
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
      const bool indexed = this->EntryOf(id) >= 0;
      if (indexed && !boundary)
      {
        this->Erase(id);
      }
      else if (boundary && !indexed)
      {
        this->Insert(id, FacePoints(topo, FaceIds(topo, t, f)));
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
        this->Insert(4 * t + f, FacePoints(topo, FaceIds(topo, t, f)));
      }
    }
  }
}
} // namespace voxeltet
