// The one vertex-constraint model of the optimizer (Documentation/Algorithm.md section 5): every
// vertex is classified once from the materials around it (MaterialsAround, SurfaceTarget.h) as
// interior, on one patch (the domain boundary or one interface between two labels), on a junction
// curve (three labels, or the boundary and an interface) or a corner, and the class says how it
// may move: freely, inside its plane, sliding on its patch, sliding along its curve, or not at
// all. The patches and curves are the input's piecewise-linear ones (the dual's faces and edges
// at the start of the optimizer; after a surface fit, the fitted ones around the moved vertex),
// so that a constrained vertex stays on them exactly (up to rounding) whatever it does.
#pragma once

#include "Common/TetQuality.h"
#include "Flips/TetTopology.h"

#include <array>
#include <cstdint>
#include <vector>

namespace voxeltet
{
class StopFlag;
/// A triangle of the input's surface (domain boundary or interface), by its corners.
using SurfaceTriangle = std::array<Vec3, 3>;
/// A segment of a junction curve, by its ends.
using CurveSegment = std::array<Vec3, 2>;

/// The surface triangles of the mesh around v (its star on the surface), seen from the tets of
/// the lowest material at v so that they are consistently oriented. Empty for an interior
/// vertex.
std::vector<SurfaceTriangle> SurfacePatch(const TetTopology& topo, int v);

/// The point of the patch closest to p (p itself for an empty patch).
Vec3 ClosestPointOnPatch(const std::vector<SurfaceTriangle>& patch, const Vec3& p);

/// True when every triangle of the patch is within maxAngle degrees of its area-weighted
/// normal: no sharp edge or corner of the surface passes through the patch.
bool IsSmoothPatch(const std::vector<SurfaceTriangle>& patch, double maxAngle);

/// The junction curve through v: the mesh edges (v, w) whose surrounding materials (those of
/// the tets around the edge, and Outside on the domain boundary) are v's and at least three.
/// The two segments (w1, v), (v, w2) if there are exactly two such edges, else empty (v is not
/// on a curve, or is where curves end or branch: a corner).
std::vector<CurveSegment> JunctionCurve(const TetTopology& topo, int v);

/// The point of the segments closest to p (p itself for none).
Vec3 ClosestPointOnCurve(const std::vector<CurveSegment>& curve, const Vec3& p);

/// The area-weighted unit normal of one interface (materials Low < High, Low may be Outside)
/// around a vertex, pointing from Low into High, and the least cosine between it and the
/// normal of one of the interface's faces there (how far the surface itself turns: on a
/// voxel staircase up to 55 degrees).
struct InterfaceNormal
{
  std::int32_t Low = 0, High = 0;
  Vec3 Normal{ 0, 0, 0 };
  double Spread = 1.0;
};

/// The interfaces around v and their normals (sorted by (Low, High)); empty for an interior
/// vertex.
std::vector<InterfaceNormal> InterfaceNormals(const TetTopology& topo, int v);

/// What a constrained vertex keeps to: the surface around it in the input (or in the fitted
/// mesh after a surface fit moved it), captured once.
struct VertexSurroundings
{
  std::vector<SurfaceTriangle> Patch;   // its surface triangles (SurfacePatch)
  std::vector<CurveSegment> Curve;      // its junction-curve segments (JunctionCurve)
  std::vector<InterfaceNormal> Normals; // per interface around it (InterfaceNormals)
  std::vector<std::int32_t> Materials;  // around it then (MaterialsAround)
  /// Where a domain-boundary patch vertex was at the first capture, and how far from it its
  /// star's surface may move (KeepsAnchor; a fraction of its surface edges' mean length then
  /// at a tip or a ridge, 0: no bound).
  Vec3 Anchor{ 0, 0, 0 };
  double Reach = 0;
  bool Sharp = false; // DropSharpPatches dropped its patch: it stays fixed
};

/// How a vertex may move.
struct VertexConstraint
{
  enum Kind : std::uint8_t
  {
    Free,    // interior vertex
    Planar,  // patch vertex whose surface faces are exactly coplanar: moves in that plane
    Surface, // patch vertex on a curved surface: slides on its patch (Around->Patch)
    Curve,   // junction-curve vertex: slides along its curve (Around->Curve)
    Fixed    // corner, or a patch or curve vertex whose sliding is off or impossible
  };
  Kind Mobility = Fixed;
  Vec3 Normal{ 0, 0, 0 };    // unit normal of the plane (Planar), area-weighted (Surface)
  Vec3 Tangent{ 0, 0, 0 };   // unit direction of the curve at the vertex (Curve)
  std::array<Vec3, 3> Plane; // three points spanning the plane (Planar), for the exact test
  /// Surface and Curve: what the vertex is projected onto (owned by the ConstraintModel).
  const VertexSurroundings* Around = nullptr;
};

/// Per vertex: max(given class, class derived from the mesh), the number of distinct labels
/// around the vertex (domain outside included) minus one, capped at 3. threads: at least 1
/// (the result does not depend on it); stop (optional, Common/Parallel.h): polled by the
/// workers, the classes are incomplete once it is set.
std::vector<std::uint8_t> DeriveVertexClasses(const TetTopology& topo,
  const std::vector<std::uint8_t>* given,
  int threads = 1,
  StopFlag* stop = nullptr);

/// The class of v derived from the mesh alone (no given class): after a relabel, the change of
/// this value is the change of v's class.
std::uint8_t DeriveVertexClass(const TetTopology& topo, int v);

/// The constraint of vertex v from its class and its surface faces. around: v's captured
/// surroundings, or null to keep curved-patch and curve vertices fixed; a curve vertex whose
/// materials are no longer those of its captured curve (the boundary enhancement relabelled a
/// tet) stays fixed.
VertexConstraint ComputeConstraint(const TetTopology& topo,
  int v,
  std::uint8_t vertexClass,
  const VertexSurroundings* around = nullptr);

/// The projection of a trial position p of v onto its constraint (p itself for Free and
/// Planar; the patch or curve point nearest to p for Surface and Curve).
Vec3 ProjectOntoConstraint(const VertexConstraint& c, const Vec3& p);

/// Whether moving v to p keeps every surface face around v within the deviation bound of its
/// interface's normal (VertexSurroundings::Normals): the angle between a face's normal and
/// its interface's may end above both maxAngle degrees (cosine: its cosine) and the spread of
/// the captured faces only if it does not grow. So the mesh's surface never turns further from
/// the captured one than that surface itself turns around v, or maxAngle. Faces of an
/// interface v did not have are not bounded.
bool KeepsSurfaceNormals(const TetTopology& topo,
  int v,
  const Vec3& p,
  const VertexConstraint& c,
  double cosine);

/// Whether moving patch vertex v to p keeps its anchor (VertexSurroundings::Anchor) within
/// max(its distance now, Reach) of v's surface faces: a slide never takes the surface away from
/// where the vertex was captured, as it would at the tip of a thin part, taking the vertex down
/// its cone (Documentation/Algorithm.md section 5, tips kept). True without an anchor.
bool KeepsAnchor(const TetTopology& topo, int v, const Vec3& p, const VertexConstraint& c);

/// The per-vertex surroundings of the optimizer's constraints: captured from the input, kept
/// for the vertices whose sliding is enabled, refreshed where a surface fit moved the surface.
class ConstraintModel
{
public:
  /// Captures the surroundings of every patch vertex (slidePatches) and curve vertex
  /// (slideCurves) of topo; the others stay fixed. threads, stop: as DeriveVertexClasses.
  void Capture(const TetTopology& topo,
    bool slidePatches,
    bool slideCurves,
    int threads,
    StopFlag* stop);
  /// Without the mesher's classes the curves of the surface are unknown (the derived class
  /// sees only labels): the vertices of sharp patches (turning by more than maxAngle degrees),
  /// such as a cube's edges, stay fixed.
  void DropSharpPatches(double maxAngle);
  /// The surface around v moved (a surface fit), or v reached a patch or a curve (the
  /// enhancement, a peel): v slides on the mesh's one from now on (if it slides at all; a
  /// patch DropSharpPatches dropped, or a sharp one captured later, stays dropped).
  void Refresh(const TetTopology& topo, int v);
  /// v is a new vertex (a contraction put it back elsewhere, EdgeContraction.h): its
  /// surroundings are captured again from the current mesh.
  void Recapture(const TetTopology& topo, int v);
  /// The constraint of v of the given class in the current mesh.
  VertexConstraint Compute(const TetTopology& topo, int v, std::uint8_t vertexClass) const
  {
    return ComputeConstraint(
      topo, v, vertexClass, v < static_cast<int>(this->Around.size()) ? &this->Around[v] : nullptr);
  }

private:
  /// v's surroundings from the mesh: all of them (first), or those it had.
  void Update(const TetTopology& topo, int v, bool first);

  std::vector<VertexSurroundings> Around;
  bool SlidePatches = false, SlideCurves = false;
  double SharpAngle = 0; // DropSharpPatches' angle: a patch captured later is held to it too
};
} // namespace voxeltet
