// Optimisation-based vertex smoothing (beyond the paper, ALGORITHM.md section 5): a vertex moves
// only if the worst quality of its tets strictly rises and every tet stays exactly positive.
// Interface vertices move only inside their plane (exactly coplanar), curve and corner
// vertices never move.
#pragma once

#include "Common/TetQuality.h"
#include "Flips/TetTopology.h"

#include <cstdint>
#include <vector>

namespace voxeltet
{
/// How a vertex may move.
struct VertexConstraint
{
  enum Kind : std::uint8_t
  {
    Free,   // interior vertex
    Planar, // interface vertex whose surface faces are exactly coplanar: moves in that plane
    Fixed   // non-planar interface, curve, corner
  };
  Kind Mobility = Fixed;
  Vec3 Normal{ 0, 0, 0 };    // unit normal of the plane (Planar)
  std::array<Vec3, 3> Plane; // three points spanning the plane (Planar), for the exact test
};

/// Per vertex: max(given class, class derived from the mesh), the number of distinct labels
/// around the vertex (domain outside included) minus one, capped at 3.
std::vector<std::uint8_t> DeriveVertexClasses(const TetTopology& topo,
  const std::vector<std::uint8_t>* given);

/// The constraint of vertex v from its class and its surface faces.
VertexConstraint ComputeConstraint(const TetTopology& topo, int v, std::uint8_t vertexClass);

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
  /// Tries to raise the worst quality of v's tets; true if v moved.
  bool Improve(int v, const VertexConstraint& constraint);

private:
  bool TryMove(int v, const VertexConstraint& constraint, const Vec3& step, double current);
  Vec3 IdealApexDirection(int v) const;
  Vec3 WorstTetGradient(int v, int worst) const;
  double TetQuality(int t, int v, const Vec3& p) const;

  TetTopology& Topo;
  QualityMeasure Measure;
  std::vector<double>& Quality;
  std::vector<double> Trial; // scratch: qualities of v's tets at a trial position
};
} // namespace voxeltet
