// The flip kinds of Documentation/Algorithm.md section 5 as small types that propose cavity
// re-triangulations around one tet; the single priority-queue loop of FlipOptimizer evaluates and
// applies them. A proposal only lists old tets and new vertex quadruples:
// TetTopology::IsValidReplacement decides (exact orientation + equal cavity boundary), so no kind
// needs its own validity code.
#pragma once

#include "Common/TetQuality.h"
#include "Flips/TetTopology.h"

#include <array>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

namespace voxeltet
{
enum class FlipKind
{
  Flip23 = 0,       // face removal: 2 tets -> 3 around the new edge
  Flip32,           // edge removal, edge of degree 3
  Flip44,           // edge of degree 4 (or two sandwiched faces) -> the other diagonal
  EdgeRemoval,      // edge of degree m >= 5 -> 2(m-2) tets (Shewchuk 2002)
  MultiFace,        // k >= 3 faces sandwiched between two vertices -> k+2 tets
  Flip54,           // the paper's sliver removal: sliver + 4 neighbours (an octahedron) -> 4
  Boundary22,       // two coplanar domain-boundary faces: 2 tets -> 2
  Boundary44,       // two coplanar interface faces: 2 + 2 tets -> 2 + 2
  BoundaryPeel,     // a flat tet on the domain boundary removed (surface turns by < PeelCosine)
  LensPeel,         // a connected set of flat all-surface-vertex tets removed together
  InterfaceRelabel, // a flat tet between materials given to a neighbouring one
  EdgeContraction,  // an edge of a flat tet contracted, its vertex put back elsewhere (N kept)
  Count
};
constexpr int NumberOfFlipKinds = static_cast<int>(FlipKind::Count);
const char* ToString(FlipKind kind);

struct FlipCandidate
{
  FlipKind Kind = FlipKind::Flip23;
  std::vector<int> Old;
  std::vector<NewTet> New;
  SurfaceChange Change = SurfaceChange::None;
  /// Interface flips on faces coplanar within the tolerance: the volume the flip moves from
  /// one material to the other; a peel exposing interface faces: the volume its material
  /// loses; 0 otherwise.
  double VolumeChange = 0.0;
};

/// The volume the interface flips on faces coplanar within a tolerance may move, per material
/// (Documentation/Algorithm.md section 5): the sum of |dV| over the run at most TotalFraction
/// of the material's volume in the mesh the budget was made from (the dual), and one flip's
/// |dV| at most PerFlipFraction of the volume of its old tets of that material.
class MaterialVolumeBudget
{
public:
  static constexpr double TotalFraction = 0.005;
  static constexpr double PerFlipFraction = 0.25;
  explicit MaterialVolumeBudget(const TetTopology& topology);
  /// Whether material m may still move dv (>= 0), with local the volume of its old tets.
  bool Allows(std::int32_t m, double dv, double local) const;
  void Charge(std::int32_t m, double dv);
  /// Volume of m at the start and the sum of |dV| charged to it so far (0 for an unknown m).
  double Volume(std::int32_t m) const;
  double Spent(std::int32_t m) const;

private:
  int Index(std::int32_t m) const;
  std::vector<std::int32_t> Labels; // sorted
  std::vector<double> Volumes, Used;
};

/// The interface area the peels may turn into domain boundary (a peel of a tet with interface
/// faces, BoundaryPeel), per pair of materials: over the run at most
/// MaterialVolumeBudget::TotalFraction of the pair's area in the mesh the budget was made from
/// (the dual), so that the peels keep every interface and its junction curves.
class InterfaceAreaBudget
{
public:
  explicit InterfaceAreaBudget(const TetTopology& topology);
  /// Whether the interface faces of tet t fit their pairs' budgets (true without any).
  bool AllowsPeel(const TetTopology& topology, int t) const;
  /// Charges the interface faces of tet t (call it before t is removed).
  void ChargePeel(const TetTopology& topology, int t);

private:
  using Pair = std::pair<std::int32_t, std::int32_t>; // (lower, higher) label
  /// The interface faces of t: their pairs and areas.
  static std::vector<std::pair<Pair, double>> Faces(const TetTopology& topology, int t);
  std::map<Pair, std::array<double, 2>> Areas; // per pair: area at the start, spent
};

/// What the kinds need to know: the mesh, the measure, the limits.
struct FlipContext
{
  const TetTopology& Topology;
  QualityMeasure Measure = QualityMeasure::MinDihedral;
  int MaximumRingSize = 7;      // edge removal up to this degree
  int MaximumFaces = 8;         // multi-face removal up to this many faces
  double CoplanarCosine = 1.0;  // interface flips: cos of the allowed angle; 1 = exactly coplanar
  double PeelCosine = 2.0;      // boundary peel: cos of the largest surface turn; > 1: never
  bool AcrossMaterials = false; // boundary enhancement: cavities may span materials
  /// Edge removal proposes only a ring triangulation beating the ring's worst tet (the loop
  /// would reject the others); false lists the best one anyway (tests of the transformation).
  bool ImprovingOnly = true;
  /// Boundary 2-2: cos of the allowed angle between the two faces; 1 = exactly coplanar. Below
  /// 1 only where the caller judges the flips by the image (Session::TryBoundaryFlip).
  double BoundaryCosine = 1.0;
  /// Per slot, the current quality of every alive tet (kept by the caller), or null.
  const std::vector<double>* Cached = nullptr;
  /// With CoplanarCosine < 1: the per-material volume the surface flips may still move; a
  /// null budget allows no inexact surface flip.
  const MaterialVolumeBudget* Budget = nullptr;
  /// The interface area the peels may expose; null: a peel exposes no interface face.
  const InterfaceAreaBudget* Areas = nullptr;
  /// Boundary peel of a tet the image does not support (no voxel centre of its material,
  /// Session::TryPeel): a flat one's interface faces and volume are not bounded by Budget and
  /// Areas.
  bool Unsupported = false;
  /// Per vertex, its class (0 interior, Smoothing.h), or null: the surface flips then try only
  /// the edges of the tet's surface faces.
  const std::vector<std::uint8_t>* Classes = nullptr;

  double Quality(int a, int b, int c, int d) const;
  /// The quality of the existing tet t (from Cached when given).
  double TetQuality(int t) const;
  /// Appends a tet of material m in positive order; false if it is flat.
  bool Add(std::vector<NewTet>& tets, int a, int b, int c, int d, std::int32_t m) const;
};

/// 2-3: the tet and its neighbour across a face, re-split around the edge joining the apexes.
struct FaceFlip23
{
  static void Propose(const FlipContext& c, int tet, std::vector<FlipCandidate>& out);
};
/// 3-2, 4-4, m-(2m-4): remove an interior edge, best triangulation of its ring (Klincsek DP).
struct EdgeRemovalFlip
{
  static void Propose(const FlipContext& c, int tet, std::vector<FlipCandidate>& out);
};
/// Multi-face removal (the inverse of edge removal): faces sandwiched between two apexes.
struct MultiFaceRemovalFlip
{
  static void Propose(const FlipContext& c, int tet, std::vector<FlipCandidate>& out);
};
/// 5-4: a sliver whose four neighbours have only two apexes fills an octahedron; the
/// octahedron is re-split around each of its three diagonals.
struct SliverFlip54
{
  static void Propose(const FlipContext& c, int tet, std::vector<FlipCandidate>& out);
};
/// The last resort for a flat tet lying on the domain boundary (all its vertices on the
/// surface, which is curved, so neither flips nor smoothing can reach it): remove it, when each
/// face it exposes is within the PeelCosine angle of a boundary face it removes. An interface
/// face may be exposed (it becomes domain boundary) only by a tet flatter than that angle whose
/// volume its material's Budget allows (VolumeChange, charged to that material) and whose
/// interface faces the Areas budget allows.
struct BoundaryPeel
{
  static void Propose(const FlipContext& c, int tet, std::vector<FlipCandidate>& out);
};
/// A surface edge (a,b) flipped to (c,d), where its two surface faces (a,b,c) and (a,b,d) are
/// coplanar: exactly, or with normals within CoplanarCosine on an interface (the moved volume
/// |vol(a,b,c,d)| within the Budget) or within BoundaryCosine on the domain boundary (no budget:
/// the caller judges those by the image). The edge is inside one patch: an open ring of one
/// material (domain boundary; two tets: the 2-2) or a closed ring of two materials in two
/// sectors (an interface; two tets each: the 4-4), the same label pair on both faces, never a
/// junction curve. Each sector is re-split around (c,d) by its best polygon triangulation
/// (as an edge removal); the new edge is not in the mesh yet.
struct SurfaceFlip
{
  static void Propose(const FlipContext& c, int tet, std::vector<FlipCandidate>& out);
};

/// Which groups of kinds the loop uses (see FlipOptimizerParameters).
struct FlipSelection
{
  bool Interior = true; // 2-3, edge removal, multi-face, 5-4
  bool Surface = true;  // boundary 2-2 / interface 4-4
};

/// Klincsek's dynamic programme over a ring polygon: the triangulation maximising the worst
/// quality of the tets (a, ri, rj, rk) and (b, ri, rk, rj) (Shewchuk 2002, edge removal), all
/// exactly positive and above bound; false if there is none (or the ring has over 11 vertices).
bool BestRingTriangulation(const FlipContext& c,
  int a,
  int b,
  const std::vector<int>& ring,
  double bound,
  std::vector<std::array<int, 3>>& triangles);

/// All proposals of the selected kinds around one tet.
void ProposeFlips(const FlipContext& c,
  const FlipSelection& s,
  int tet,
  std::vector<FlipCandidate>& out);
} // namespace voxeltet
