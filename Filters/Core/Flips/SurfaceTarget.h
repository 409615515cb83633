// The one vertex-constraint vocabulary of the optimizer (Documentation/Algorithm.md section 5):
// a vertex is identified by the materials around it, and a constrained vertex moves on the
// surface those materials define. The SurfaceTarget is where that surface is: the input's
// piecewise-linear surface (the dual's faces) or the smooth sub-voxel surface of the labels
// (Surface/). Smoothing, flips and surface fitting all ask the same target.
#pragma once

#include "Common/LabelGrid.h"

#include <cstdint>
#include <vector>

namespace voxeltet
{
class TetTopology;

/// The sorted distinct materials around vertex v: the materials of its tets, and Outside
/// (-1, so first) when v lies on the domain boundary. One entry: interior; two: on the patch
/// between them; three or more: on the junction curve where they meet (or a corner, which the
/// constraint model decides from the curves around v).
std::vector<std::int32_t> MaterialsAround(const TetTopology& topo, int v);

/// Where constrained vertices go. A patch is the surface between two materials a < b (a may
/// be Outside: the domain boundary of b); a curve is where three or more materials meet
/// (sorted, Outside first if present). Implementations are read-only and thread-safe.
class SurfaceTarget
{
public:
  virtual ~SurfaceTarget() = default;
  /// The point of patch (a, b) nearest to p, looked for within `radius` of p (world units).
  /// False when the patch does not pass there.
  virtual bool ProjectOntoPatch(std::int32_t a,
    std::int32_t b,
    const Vec3& p,
    double radius,
    Vec3& out) const = 0;
  /// The point of the curve where `materials` meet nearest to p, within `radius`.
  virtual bool ProjectOntoCurve(const std::vector<std::int32_t>& materials,
    const Vec3& p,
    double radius,
    Vec3& out) const = 0;
};
} // namespace voxeltet
