// The global validity guard of the optimizer (issue 11): with every tet positively oriented and
// every interior face shared by two tets with opposite orientations, the number of tets covering
// a point is the winding number of the domain-boundary surface around it, so the mesh is free of
// overlaps exactly when that surface does not pass through itself. A check inside the star of a
// moved vertex cannot see a sliding surface vertex pushed through a nearby part of the surface;
// this guard can: a uniform bucket grid over the domain-boundary faces and their boxes (kept up
// to date on every move and replacement) and exact tests (CGAL Epick predicates) of each moved or
// new boundary face against the boundary faces whose boxes meet it (a check asks the grid once,
// for the region of all its tests). Two faces may only meet in the vertices and the edge
// they share; any other contact (touching included) is refused.
#pragma once

#include "Common/TetMesh.h"

#include <array>
#include <cstddef>
#include <vector>

namespace voxeltet
{
class TetTopology;

/// Whether two triangles, given by vertex ids and positions, meet other than in the vertices
/// they share (and the edge of two shared vertices): exact. Three shared ids count as a meeting
/// (the same triangle twice). The triangles must not be degenerate.
bool TrianglesIntersectImproperly(const std::array<int, 3>& idsA,
  const std::array<Vec3, 3>& a,
  const std::array<int, 3>& idsB,
  const std::array<Vec3, 3>& b);

class SurfaceGuard
{
public:
  /// Indexes the domain-boundary faces (faces without a neighbour) of the alive tets.
  explicit SurfaceGuard(const TetTopology& topo);

  /// True when the domain-boundary faces around v, with v at p, meet no other domain-boundary
  /// face improperly (nor one another), and no other one is crossed on v's straight path to p
  /// (SweepKeepsSurfaceEmbedded). The tets of v must be positive at p (non-degenerate faces).
  bool MoveKeepsSurfaceEmbedded(const TetTopology& topo, int v, const Vec3& p);

  /// True when each triangle (vertex ids, current positions) meets the domain-boundary faces,
  /// except those of the tets in ignored (to be replaced), and the other triangles, only
  /// properly.
  bool FacesKeepSurfaceEmbedded(const TetTopology& topo,
    const std::vector<std::array<int, 3>>& faces,
    const std::vector<int>& ignored);

  /// Brings the index up to date for the faces of these tets (after a replacement: the old
  /// tets, the tets around the cavity and the new ones).
  void Refresh(const TetTopology& topo, const std::vector<int>& tets);
  /// After a move of vertex v: its domain-boundary faces are re-indexed at their new place.
  void VertexMoved(const TetTopology& topo, int v);

  /// Pairs of indexed faces that meet improperly (0 for an embedded surface): a whole check,
  /// for tests and diagnosis.
  std::size_t CountImproperPairs(const TetTopology& topo) const;

  /// An axis-aligned box (closed).
  struct Box
  {
    Vec3 Lo, Hi;
  };
  /// The indexed faces (4 * tet + face) whose bounding boxes meet the box (touching counts),
  /// each once, in no particular order: what every check of a move asks the grid.
  void FacesNear(const Box& box, std::vector<int>& found) const;

  /// Number of indexed faces; exact pair tests run; moves or replacements refused.
  std::size_t NumberOfFaces() const { return this->Indexed; }
  std::size_t Tests() const { return this->PairTests; }
  std::size_t Refusals() const { return this->Refused; }

private:
  struct CellRange
  {
    std::array<int, 3> Lo, Hi;
  };
  /// An indexed face: its cells and its bounding box at its current place.
  struct Entry
  {
    CellRange Range;
    Box Bounds;
  };
  CellRange RangeOf(const Box& box) const;
  void Insert(int face, const std::array<Vec3, 3>& tri);
  void Erase(int face);
  /// The straight path of v to p (MoveKeepsSurfaceEmbedded, after the end positions passed):
  /// no other domain-boundary face crosses what v's fan (FanIds) sweeps. Uses Near.
  bool SweepKeepsSurfaceEmbedded(const TetTopology& topo, int v, const Vec3& p);
  /// True when a vertex of a face of Near, other than e's, lies strictly inside the
  /// tetrahedron (v, p, e[0], e[1]). Uses NearVertices.
  bool VertexInSweep(const TetTopology& topo, int v, const Vec3& p, const std::array<int, 2>& e);
  /// Near = the indexed faces (skip(face) false) whose boxes meet the region: every later
  /// test of the same check lies inside it, so each asks Near instead of the grid.
  template<typename Skip>
  void GatherNear(const Box& region, Skip skip);
  /// True when the triangle meets a face of Near improperly.
  bool MeetsNear(const TetTopology& topo,
    const std::array<int, 3>& ids,
    const std::array<Vec3, 3>& tri);

  Vec3 Origin{ 0, 0, 0 };
  double InverseCell = 1.0;
  std::array<int, 3> Dims{ 1, 1, 1 };
  /// The entry of an indexed face id, -1 for the others (most: the slots grow with the flips
  /// and few faces lie on the domain boundary, so entries live in a pool of their own).
  int EntryOf(int face) const
  {
    return face < static_cast<int>(this->EntryIds.size()) ? this->EntryIds[face] : -1;
  }
  std::vector<std::vector<int>> Buckets; // per cell: face ids (4 * tet + face)
  std::vector<int> EntryIds;             // per face id: its entry in Entries, or -1
  std::vector<Entry> Entries;            // the indexed faces' (and free ones)
  std::vector<int> FreeEntries;          // entries of erased faces, for the next inserts
  std::size_t Indexed = 0;               // faces with an entry
  // Per entry and per vertex: the query that saw it last (dedupe without sorting).
  mutable std::vector<unsigned> EntrySeen, VertexSeen;
  mutable unsigned Query = 0;
  std::vector<int> Near, NearVertices; // scratch of one check
  // Scratch of one MoveKeepsSurfaceEmbedded: v's fan (face ids), its faces with v at p, the
  // corners of the region, the fan's edges opposite v and their vertices.
  std::vector<int> Fan, Link;
  std::vector<std::array<int, 3>> FanIds;
  std::vector<std::array<Vec3, 3>> FanPoints;
  std::vector<Vec3> Corners;
  std::vector<std::array<int, 2>> FanEdges;
  std::size_t PairTests = 0, Refused = 0;
};
} // namespace voxeltet
