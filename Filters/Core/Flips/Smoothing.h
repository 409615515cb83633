// Optimisation-based vertex smoothing (beyond the paper, Documentation/Algorithm.md section 5): a
// vertex moves only if the worst quality of its tets strictly rises and every tet stays exactly
// positive. Interface vertices move inside their plane (exactly coplanar) or, on a curved surface,
// slide on the original piecewise-linear surface around them (tangent step, then projection back on
// the input's surface triangles); curve and corner vertices never move.
#pragma once

#include "Common/TetQuality.h"
#include "Flips/TetTopology.h"

#include <cstdint>
#include <vector>

namespace voxeltet
{
class StopFlag;
/// A triangle of the input's surface (domain boundary or interface), by its corners.
using SurfaceTriangle = std::array<Vec3, 3>;

/// The surface triangles of the input mesh around v (its star on the surface), seen from the
/// tets of the lowest material at v so that they are consistently oriented. Empty for an
/// interior vertex.
std::vector<SurfaceTriangle> SurfacePatch(const TetTopology& topo, int v);

/// The point of the patch closest to p (p itself for an empty patch).
Vec3 ClosestPointOnPatch(const std::vector<SurfaceTriangle>& patch, const Vec3& p);

/// True when every triangle of the patch is within maxAngle degrees of its area-weighted
/// normal: no sharp edge or corner of the surface passes through the patch.
bool IsSmoothPatch(const std::vector<SurfaceTriangle>& patch, double maxAngle);

/// How a vertex may move.
struct VertexConstraint
{
  enum Kind : std::uint8_t
  {
    Free,    // interior vertex
    Planar,  // interface vertex whose surface faces are exactly coplanar: moves in that plane
    Surface, // interface vertex on a curved surface: slides on its original surface patch
    Fixed    // curve, corner (or a curved interface when sliding is off)
  };
  Kind Mobility = Fixed;
  Vec3 Normal{ 0, 0, 0 };    // unit normal of the plane (Planar), area-weighted (Surface)
  std::array<Vec3, 3> Plane; // three points spanning the plane (Planar), for the exact test
  /// Surface: the input's surface triangles around the vertex (owned by the caller).
  const std::vector<SurfaceTriangle>* Patch = nullptr;
};

/// Per vertex: max(given class, class derived from the mesh), the number of distinct labels
/// around the vertex (domain outside included) minus one, capped at 3. threads: at least 1
/// (the result does not depend on it); stop (optional, Common/Parallel.h): polled by the
/// workers, the classes are incomplete once it is set.
std::vector<std::uint8_t> DeriveVertexClasses(const TetTopology& topo,
  const std::vector<std::uint8_t>* given,
  int threads = 1,
  StopFlag* stop = nullptr);

/// The constraint of vertex v from its class and its surface faces. patch: v's original
/// surface patch (SurfacePatch of the input), or null to keep curved-interface vertices fixed.
VertexConstraint ComputeConstraint(const TetTopology& topo,
  int v,
  std::uint8_t vertexClass,
  const std::vector<SurfaceTriangle>* patch = nullptr);

class VertexSmoother
{
public:
  /// quality: per tet slot, kept up to date on every accepted move.
  VertexSmoother(TetTopology& topo, QualityMeasure measure, std::vector<double>& quality)
    : Topo(topo)
    , Measure(measure)
    , Quality(quality)
  {
  }
  /// The rank (FastQuality.h) the optimiser aims at: moves must close part of the gap to it.
  void SetTarget(double rank) { this->Target = rank; }
  /// Tries to raise the worst quality of v's tets; true if v moved. A vertex whose star did
  /// not change since its last failure is not tried again (the same trials would fail).
  bool Improve(int v, const VertexConstraint& constraint);
  /// The star of v changed (its tets were replaced or its constraint changed): try it again.
  void Touch(int v)
  {
    if (v < static_cast<int>(this->Version.size()))
    {
      ++this->Version[v];
    }
  }

private:
  bool TryMove(int v, const VertexConstraint& constraint, const Vec3& step, double current);
  Vec3 IdealApexDirection(int v) const;
  Vec3 WorstTetGradient(int v, int worst) const;
  double TetQuality(int t, int v, const Vec3& p) const;

  TetTopology& Topo;
  QualityMeasure Measure;
  std::vector<double>& Quality;
  double Target = 1.0;
  std::size_t FirstCheck = 0;          // index in v's tets where the next trial starts
  std::vector<unsigned> Version;       // per vertex: changes of its star
  std::vector<unsigned> FailedVersion; // per vertex: Version + 1 at its last failure, 0: none
  std::vector<double> Trial;           // scratch: qualities of v's tets at a trial position
};
} // namespace voxeltet
