// A mutable tetrahedral mesh with tet-tet adjacency and vertex-tet incidence, so that every flip
// is a local cavity replacement (no global rebuild). Documentation/Algorithm.md section 5.
#pragma once

#include "Common/TetMesh.h"

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <utility>
#include <vector>

namespace voxeltet
{
/// A tet proposed by a flip: vertices (positively oriented) and material index.
struct NewTet
{
  std::array<int, 4> V;
  std::int32_t Material;
};

/// How a replacement may change the cavity's outer surface.
enum class SurfaceChange
{
  None,           // interior flip: the new tets have exactly the old cavity's outer faces
  DomainBoundary, // boundary 2-2: domain-boundary faces may be re-triangulated (same count)
  Peel            // boundary peel: one tet removed, its faces become domain boundary
};

class StopFlag;
class SurfaceGuard;

class TetTopology
{
public:
  /// threads: for the adjacency (the same for any count). stop (optional, Common/Parallel.h):
  /// polled by the adjacency's workers; once it is set the adjacency is incomplete.
  explicit TetTopology(const TetMesh& mesh, int threads = 1, StopFlag* stop = nullptr);
  ~TetTopology();
  TetTopology(const TetTopology&) = delete;
  TetTopology& operator=(const TetTopology&) = delete;

  /// Keeps an index of the domain-boundary faces (SurfaceGuard.h) from now on: SetPoint and
  /// Replace update it, SurfaceStaysEmbedded and IsValidReplacement (domain-boundary changes)
  /// then refuse what would make the surface pass through itself, i.e. make tets overlap.
  void EnableSurfaceGuard();
  const SurfaceGuard* Guard() const { return this->Surface.get(); }
  /// Whether moving v to p keeps the domain boundary free of self-intersections (always true
  /// without the guard). Call it once the tets of v are known to stay positive at p.
  bool SurfaceStaysEmbedded(int v, const Vec3& p) const;

  /// The alive tets, compacted, in slot order (deterministic).
  TetMesh ToMesh() const;

  int NumberOfSlots() const { return static_cast<int>(this->Tets.size()); }
  int NumberOfPoints() const { return static_cast<int>(this->Points.size()); }
  bool Alive(int t) const { return this->AliveFlag[t] != 0; }
  const std::array<int, 4>& Tet(int t) const { return this->Tets[t]; }
  std::int32_t Material(int t) const { return this->Materials[t]; }
  /// The tet across face f (opposite vertex f) of tet t, -1 on the domain boundary.
  int Neighbor(int t, int f) const { return this->Neighbors[t][f]; }
  const Vec3& Point(int v) const { return this->Points[v]; }
  void SetPoint(int v, const Vec3& p);
  const std::vector<int>& VertexTets(int v) const { return this->Incident[v]; }

  /// True when face f of t lies on the domain boundary or between two materials.
  bool IsSurfaceFace(int t, int f) const;
  /// The (unsigned) volume of tet t.
  double Volume(int t) const;
  /// Position (0..3) of vertex v in tet t, -1 if absent (inline: the flips, the smoother and
  /// the fit ask it millions of times).
  int IndexOf(int t, int v) const
  {
    const auto& tet = this->Tets[t];
    return tet[0] == v ? 0 : tet[1] == v ? 1 : tet[2] == v ? 2 : tet[3] == v ? 3 : -1;
  }

  /// Tets around edge (a,b) in rotational order, with ring vertices such that tet i is
  /// (a, b, ring[i], ring[i+1]) positively oriented. Returns true when the ring is closed
  /// (interior edge); for an open ring, ring has one more vertex than tets. start: a tet
  /// holding the edge, if known. Empty lists when the edge is absent or non-manifold.
  bool EdgeRing(int a, int b, std::vector<int>& tets, std::vector<int>& ring, int start = -1) const;

  /// True when, around vertex v, the boundary faces of every material form one fan (one
  /// cycle of link edges): the material regions are 2-manifolds at v.
  /// excluded: a tet treated as absent (to test a removal before applying it).
  bool MaterialsManifoldAt(int v, int excluded = -1) const;
  /// The same with a set of tets treated as absent (sorted slot ids).
  bool MaterialsManifoldAt(int v, const std::vector<int>& excluded) const;
  /// The same with tet t of the given material instead of its own (a relabel before it).
  bool MaterialsManifoldAfterRelabel(int v, int t, std::int32_t material) const;

  /// Checks that replacing oldTets by newTets is a valid re-triangulation of the cavity:
  /// every new tet exactly positive and the oriented outer faces of the new tets equal those
  /// of the old cavity (surface change: only domain-boundary faces, as many as removed). With
  /// all tets positive, equal boundaries mean the new tets tile the same region. With the
  /// guard, new domain-boundary faces must not meet the rest of the surface improperly.
  bool IsValidReplacement(const std::vector<int>& oldTets,
    const std::vector<NewTet>& newTets,
    SurfaceChange change) const;

  /// IsValidReplacement for an edge contraction (TetTopologyContraction.cxx, EdgeContraction.h):
  /// oldTets the star of the removed vertex, which the new tets no longer use, and the
  /// domain-boundary faces through it become as many fewer faces through the kept one. Every
  /// new tet exactly positive, every old outer face with a tet across it matched with its
  /// orientation, the new faces paired with opposite orientations, and the new domain-boundary
  /// faces neither an existing face nor meeting the rest of the surface improperly (with the
  /// guard).
  bool IsValidContraction(const std::vector<int>& oldTets,
    const std::vector<NewTet>& newTets) const;

  /// Applies a replacement checked by IsValidReplacement; returns the new slots.
  std::vector<int> Replace(const std::vector<int>& oldTets, const std::vector<NewTet>& newTets);

private:
  static constexpr std::int32_t Absent = INT32_MIN; // ManifoldWith: a tet treated as absent
  /// MaterialsManifoldAt with materialOf(t) the material of each tet (Absent: none).
  bool ManifoldWith(int v, const std::function<std::int32_t(int)>& materialOf) const;
  struct OuterFace
  {
    std::array<int, 3> Key; // sorted vertex ids
    bool Even;              // orientation parity (outward) relative to Key
    int Outside;            // tet across, -1 on the domain boundary
  };
  std::vector<OuterFace> CavityFaces(const std::vector<int>& oldTets) const;
  /// Replace's first half: unlinks the outside tets from the cavity (returns, per outer face,
  /// the outside tet and its face, or -1) and kills the old tets.
  std::vector<std::pair<int, int>> DetachCavity(const std::vector<int>& oldTets,
    const std::vector<OuterFace>& outer);
  /// New slots for the tets, unlinked; returns them.
  std::vector<int> AppendTets(const std::vector<NewTet>& newTets);
  void BuildAdjacency(int threads, StopFlag* stop);
  void FindNeighbors(int t); // the four entries of Neighbors[t]
  /// The other two vertices of tet t, ordered so that (a, b, c, d) is positive.
  void EdgeLink(int t, int a, int b, int& c, int& d) const;

  std::vector<Vec3> Points;
  std::vector<std::array<int, 4>> Tets;
  std::vector<std::int32_t> Materials;
  std::vector<std::array<int, 4>> Neighbors;
  std::vector<std::uint8_t> AliveFlag;
  std::vector<std::vector<int>> Incident;
  std::unique_ptr<SurfaceGuard> Surface; // null unless EnableSurfaceGuard
};

/// Sorted key and parity of an oriented triangle (a,b,c).
void OrientedFaceKey(int a, int b, int c, std::array<int, 3>& key, bool& even);
/// Orders (a,b,c,d) into a positive tet if the exact orientation is non-zero; false if flat.
bool OrientPositive(const TetTopology& topo, std::array<int, 4>& v);
/// Whether every tet of v's star stays positive (exact orientation) with v at p.
bool StarStaysPositive(const TetTopology& topo, int v, const Vec3& p);
/// The outward unit normal of face f (opposite vertex f) of tet t; zero for a zero-area face.
Vec3 OutwardUnitNormal(const TetTopology& topo, int t, int f);
} // namespace voxeltet
