// The flip kinds of Documentation/Algorithm.md section 5 as small types that propose cavity
// re-triangulations around one tet; the single priority-queue loop of FlipOptimizer evaluates and
// applies them. A proposal only lists old tets and new vertex quadruples:
// TetTopology::IsValidReplacement decides (exact orientation + equal cavity boundary), so no kind
// needs its own validity code.
#pragma once

#include "Common/TetQuality.h"
#include "Flips/TetTopology.h"

#include <array>
#include <vector>

namespace voxeltet
{
enum class FlipKind
{
  Flip23 = 0,   // face removal: 2 tets -> 3 around the new edge
  Flip32,       // edge removal, edge of degree 3
  Flip44,       // edge of degree 4 (or two sandwiched faces) -> the other diagonal
  EdgeRemoval,  // edge of degree m >= 5 -> 2(m-2) tets (Shewchuk 2002)
  MultiFace,    // k >= 3 faces sandwiched between two vertices -> k+2 tets
  Flip54,       // the paper's sliver removal: sliver + 4 neighbours (an octahedron) -> 4
  Boundary22,   // two coplanar domain-boundary faces: 2 tets -> 2
  Boundary44,   // two coplanar interface faces: 2 + 2 tets -> 2 + 2
  BoundaryPeel, // a flat tet on the domain boundary removed (surface turns by < PeelCosine)
  LensPeel,     // a connected set of flat all-surface-vertex tets removed together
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
};

/// What the kinds need to know: the mesh, the measure, the limits.
struct FlipContext
{
  const TetTopology& Topology;
  QualityMeasure Measure = QualityMeasure::MinDihedral;
  int MaximumRingSize = 7;      // edge removal up to this degree
  int MaximumFaces = 8;         // multi-face removal up to this many faces
  double CoplanarCosine = 1.0;  // boundary flips: cos of the allowed angle; 1 = exactly coplanar
  double PeelCosine = 2.0;      // boundary peel: cos of the largest surface turn; > 1: never
  bool AcrossMaterials = false; // boundary enhancement: cavities may span materials
  /// Edge removal proposes only a ring triangulation beating the ring's worst tet (the loop
  /// would reject the others); false lists the best one anyway (tests of the transformation).
  bool ImprovingOnly = true;
  /// Per slot, the current quality of every alive tet (kept by the caller), or null.
  const std::vector<double>* Cached = nullptr;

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
/// 2-2 on the domain boundary and 4-4 across an interface, only where the two surface faces
/// at an edge are coplanar (within CoplanarCosine).
/// The last resort for a flat tet lying on the domain boundary (all its vertices on the
/// surface, which is curved, so neither flips nor smoothing can reach it): remove it, when each
/// face it exposes is within the PeelCosine angle of a boundary face it removes.
struct BoundaryPeel
{
  static void Propose(const FlipContext& c, int tet, std::vector<FlipCandidate>& out);
};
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

/// All proposals of the selected kinds around one tet.
void ProposeFlips(const FlipContext& c,
  const FlipSelection& s,
  int tet,
  std::vector<FlipCandidate>& out);
} // namespace voxeltet
