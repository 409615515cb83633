// ChordCompensations (SurfaceFittingChords.h): the surface triangles of the sweep's patch
// vertices and their corners, each projected once (SurfaceTriangles, ProjectOnce), then summed
// per vertex in the order of its star.
#include "Flips/SurfaceFittingChords.h"

#include "Common/Parallel.h"
#include "Flips/SurfaceTarget.h"
#include "Flips/TetTopology.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <utility>

namespace voxeltet
{
namespace
{
/// A surface triangle (face f of tet t, seen from its only tet or its lower material's side) on
/// the patch `Materials`, and what its chord misses of it.
struct Triangle
{
  int Tet = -1, Face = -1;
  std::vector<std::int32_t> Pair;                       // the materials on its two sides
  const std::vector<std::int32_t>* Materials = nullptr; // &Pair, once the list is complete
  bool Found = false;
  double Weight = 0; // twice the area of the triangle of its corners' projections
  Vec3 Gap{ 0, 0, 0 };
};

/// A point to project onto a patch, and the answer.
struct Query
{
  int Vertex = -1;
  const std::vector<std::int32_t>* Materials = nullptr;
  bool Found = false;
  Vec3 Point{ 0, 0, 0 };
};

/// The surface faces of v's star, in the order ChordCompensations sums them, as t * 4 + f.
template<typename Visit>
void ForSurfaceFaces(const TetTopology& topo, int v, Visit visit)
{
  for (int t : topo.VertexTets(v))
  {
    const int own = topo.IndexOf(t, v);
    for (int f = 0; f < 4; ++f)
    {
      const int n = topo.Neighbor(t, f);
      // Each surface face once: from its only tet, or from the lower material's side.
      if (f != own && (n < 0 || topo.Material(t) < topo.Material(n)))
      {
        visit(t * 4 + f);
      }
    }
  }
}

/// The distinct surface triangles of the vertices (sorted by face key), each on its own patch:
/// the materials of its two sides (Outside for the domain's outside). A patch vertex's faces
/// are all on its patch; a curve vertex's lie on the patches that meet there.
std::vector<Triangle> SurfaceTriangles(const TetTopology& topo, const std::vector<int>& vertices)
{
  std::vector<long long> keys;
  for (int v : vertices)
  {
    ForSurfaceFaces(topo, v, [&](long long key) { keys.push_back(key); });
  }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  std::vector<Triangle> triangles(keys.size());
  for (std::size_t k = 0; k < keys.size(); ++k)
  {
    Triangle& t = triangles[k];
    t.Tet = static_cast<int>(keys[k] / 4);
    t.Face = static_cast<int>(keys[k] % 4);
    const int n = topo.Neighbor(t.Tet, t.Face);
    // ForSurfaceFaces takes a face from its lower material's side: the pair is sorted.
    t.Pair = { n < 0 ? Outside : topo.Material(t.Tet),
      n < 0 ? topo.Material(t.Tet) : topo.Material(n) };
    t.Materials = &t.Pair;
  }
  return triangles;
}

/// The target's answers to the queries, in parallel (looked up in the memo, if any, not filed:
/// each corner is asked once in a sweep, and a centroid is no other query's point).
template<typename Point>
void ProjectOnce(const SurfaceTarget& target,
  double radius,
  int threads,
  ProjectionMemo* memo,
  std::vector<Query>& queries,
  Point point)
{
  // The memo was prepared for this sweep's threads (ProjectCandidates); Merge leaves it so.
  const std::vector<std::uint32_t> order = SpatialOrder(queries.size(), radius / 2, point);
  ParallelFor(0,
    static_cast<std::int64_t>(queries.size()),
    64,
    threads,
    nullptr,
    [&](std::int64_t lo, std::int64_t hi, int thread)
    {
      for (std::int64_t k = lo; k < hi; ++k)
      {
        const std::uint32_t i = order[k];
        Query& q = queries[i];
        const std::vector<std::int32_t>& m = *q.Materials;
        const Vec3 x = point(i);
        q.Found = memo ? memo->Project(target, thread, m, x, radius, q.Point, false)
                       : target.ProjectOntoPatch(m[0], m[1], x, radius, q.Point);
      }
    });
  if (memo)
  {
    memo->Merge();
  }
}

/// The triangles' corners as queries, each (vertex, patch) once, sorted by vertex, then by the
/// patch's materials. They are sorted and made distinct as (vertex, triangle) pairs, 8 bytes
/// each, and only the distinct ones become queries (48 bytes): the queries of every corner were
/// the surface fit's largest array (aal N 20000).
std::vector<Query> DistinctCorners(const TetTopology& topo, const std::vector<Triangle>& triangles)
{
  std::vector<std::pair<int, int>> keys;
  keys.reserve(3 * triangles.size());
  for (std::size_t k = 0; k < triangles.size(); ++k)
    for (int i = 0; i < 4; ++i)
      if (i != triangles[k].Face)
        keys.push_back({ topo.Tet(triangles[k].Tet)[i], static_cast<int>(k) });
  std::sort(keys.begin(),
    keys.end(),
    [&](const std::pair<int, int>& a, const std::pair<int, int>& b)
    {
      return a.first != b.first ? a.first < b.first
                                : *triangles[a.second].Materials < *triangles[b.second].Materials;
    });
  keys.erase(std::unique(keys.begin(),
               keys.end(),
               [&](const std::pair<int, int>& a, const std::pair<int, int>& b) {
                 return a.first == b.first &&
                        *triangles[a.second].Materials == *triangles[b.second].Materials;
               }),
    keys.end());
  std::vector<Query> corners;
  corners.reserve(keys.size());
  for (const auto& [vertex, k] : keys)
    corners.push_back({ vertex, triangles[k].Materials });
  return corners;
}

/// Each triangle's gap and weight: its corners, each (vertex, patch) once, projected, then the
/// centroids of the triangles of projected corners.
void TriangleGaps(const TetTopology& topo,
  const SurfaceTarget& target,
  double radius,
  int threads,
  ProjectionMemo* memo,
  std::vector<Triangle>& triangles)
{
  std::vector<Query> corners = DistinctCorners(topo, triangles);
  const auto less = [](const Query& a, const Query& b)
  { return a.Vertex != b.Vertex ? a.Vertex < b.Vertex : *a.Materials < *b.Materials; };
  ProjectOnce(target,
    radius,
    threads,
    memo,
    corners,
    [&](std::int64_t i) { return topo.Point(corners[i].Vertex); });
  // The triangles of projected corners (looked up in parallel: each triangle writes its own),
  // then the projections of their centroids.
  std::vector<std::array<Vec3, 3>> projected(triangles.size());
  ParallelFor(0,
    static_cast<std::int64_t>(triangles.size()),
    256,
    threads,
    nullptr,
    [&](std::int64_t lo, std::int64_t hi, int)
    {
      for (std::int64_t k = lo; k < hi; ++k)
      {
        Triangle& t = triangles[k];
        t.Found = true;
        for (int i = 0, n = 0; i < 4 && t.Found; ++i)
        {
          if (i != t.Face)
          {
            const Query key{ topo.Tet(t.Tet)[i], t.Materials };
            const Query& q = *std::lower_bound(corners.begin(), corners.end(), key, less);
            t.Found = q.Found;
            projected[k][n++] = q.Point;
          }
        }
      }
    });
  std::vector<Query>().swap(corners);
  const std::size_t found = static_cast<std::size_t>(
    std::count_if(triangles.begin(), triangles.end(), [](const Triangle& t) { return t.Found; }));
  std::vector<Query> centroids;
  std::vector<std::size_t> which;
  std::vector<Vec3> at;
  centroids.reserve(found);
  which.reserve(found);
  at.reserve(found);
  for (std::size_t k = 0; k < triangles.size(); ++k)
  {
    if (triangles[k].Found)
    {
      Vec3 c{ 0, 0, 0 };
      for (const Vec3& x : projected[k])
        c = Axpy(1.0 / 3.0, x, c);
      centroids.push_back({ -1, triangles[k].Materials });
      which.push_back(k);
      at.push_back(c);
    }
  }
  ProjectOnce(target, radius, threads, memo, centroids, [&](std::int64_t i) { return at[i]; });
  for (std::size_t a = 0; a < centroids.size(); ++a)
  {
    Triangle& t = triangles[which[a]];
    const auto& corner = projected[which[a]];
    t.Found = centroids[a].Found;
    t.Gap = Sub(centroids[a].Point, at[a]);
    t.Weight = Norm(Cross(Sub(corner[1], corner[0]), Sub(corner[2], corner[0])));
  }
}

/// Vertex v's offset: 3/4 of the area-weighted mean gap of its surface triangles (in its star's
/// order), at most `largest` long.
Vec3 Compensation(const TetTopology& topo,
  const std::vector<Triangle>& triangles,
  int v,
  double largest)
{
  Vec3 sum{ 0, 0, 0 };
  double area = 0;
  ForSurfaceFaces(topo,
    v,
    [&](long long key)
    {
      const auto it = std::lower_bound(triangles.begin(),
        triangles.end(),
        key,
        [](const Triangle& t, long long k) { return t.Tet * 4LL + t.Face < k; });
      if (it->Found)
      {
        sum = Axpy(it->Weight, it->Gap, sum);
        area += it->Weight;
      }
    });
  const double scale = area > 0 ? 0.75 / area : 0.0;
  const Vec3 d{ scale * sum[0], scale * sum[1], scale * sum[2] };
  // At most `largest` (half the finest voxel in the optimizer): where the triangles are coarse
  // for the curvature, the vertices stay near the surface rather than the volume exact.
  const double length = Norm(d);
  const double shrink = length > largest ? largest / length : 1.0;
  return { shrink * d[0], shrink * d[1], shrink * d[2] };
}
} // namespace

void ChordCompensations(const TetTopology& topo,
  const SurfaceTarget& target,
  double radius,
  double largest,
  int threads,
  ProjectionMemo* memo,
  const std::vector<int>& vertices,
  std::vector<Vec3>& offsets)
{
  std::vector<Triangle> triangles = SurfaceTriangles(topo, vertices);
  TriangleGaps(topo, target, radius, threads, memo, triangles);
  offsets.assign(vertices.size(), Vec3{ 0, 0, 0 });
  // Per vertex, in parallel (each writes its own offset; the sums in its star's order).
  ParallelFor(0,
    static_cast<std::int64_t>(vertices.size()),
    256,
    threads,
    nullptr,
    [&](std::int64_t lo, std::int64_t hi, int)
    {
      for (std::int64_t i = lo; i < hi; ++i)
        offsets[i] = Compensation(topo, triangles, vertices[i], largest);
    });
}
} // namespace voxeltet
