// Surface fitting (Documentation/Algorithm.md section 5.1): the boundary and interface vertices
// of a tet mesh move onto a SurfaceTarget, patch vertices onto their patch, curve vertices onto
// their curve, corners stay. Every move is guarded as the smoother's are: all tets of the star
// exactly positive, the domain boundary still embedded (TetTopology::SurfaceStaysEmbedded), no
// tet below min(the star's current worst quality, a floor); a refused move is retried at half
// the step, then a quarter, ...
#pragma once

#include "Common/TetQuality.h"
#include "Flips/SurfaceTarget.h"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace voxeltet
{
class TetTopology;

struct SurfaceFittingParameters
{
  QualityMeasure Measure = QualityMeasure::MinDihedral;
  /// A move may lower the worst quality of a star down to min(its current worst, Floor), in
  /// the measure's units (degrees for MinDihedral), never further: a star below the floor may
  /// not get worse. (Letting a star drop to the mesh's worst tet, or to a quarter, half or
  /// three quarters of the floor, for the flips and smoothing that follow to raise, left JHU
  /// 2 mm at N 5000 with a lower mean Q4, 0.64 to 0.75 against 0.76 without the fit: see
  /// Documentation/Algorithm.md section 5.1.) Default 40.
  double Floor = 40.0;
  /// How far from a vertex its projection is looked for (world units); must be positive.
  double Radius = 1.0;
  /// Sweeps over the surface vertices (each from the positions the last one left). Default 4.
  int Sweeps = 4;
  /// Step halvings after a refused full step. Default 4 (down to 1/16 of the step).
  int Halvings = 4;
  /// Patch vertices go beyond the target by 3/4 of the mean gap between their surface
  /// triangles' centroids and the target (the gap of a chord triangle averages 3/4 of its
  /// centroid's): the faces then straddle the target and the enclosed volume is kept, instead
  /// of the polyhedron being inscribed in the surface. At most MaximumOffset. Default on.
  bool CompensateChords = true;
  /// The largest chord compensation (world units); <= 0: Radius / 16.
  double MaximumOffset = 0;
  /// Threads for the projections (the result does not depend on it); 0 = all cores.
  int NumberOfThreads = 1;
};

struct SurfaceFittingResult
{
  /// Over all sweeps: moves all the way onto the target, part of the way, refused (every step);
  /// in the first sweep: surface vertices whose target was not found within the radius.
  std::size_t Reached = 0, Partial = 0, Refused = 0, NotFound = 0;
  /// The vertices that moved, and those whose star changed: the moved ones and their
  /// neighbours (sorted, unique).
  std::vector<int> Moved, Touched;
};

/// Moves the surface vertices of topo toward their projection on target. classes (optional,
/// per vertex, as the mesher's VertexClass: 3 = corner) keeps corners fixed; without it, a
/// vertex is a corner when four or more materials meet there. onTarget (optional, per vertex,
/// kept by the caller between calls) remembers where a vertex was last found on the target, so
/// that a later call skips the vertices nothing has moved since.
SurfaceFittingResult FitSurfaceVertices(TetTopology& topo,
  const SurfaceTarget& target,
  const std::vector<std::uint8_t>* classes,
  const SurfaceFittingParameters& parameters,
  std::vector<Vec3>* onTarget = nullptr);

class SmoothLabelSurface;

/// The optimizer's surface fit (FlipOptimizer.h, FitSurface): its target, the given one or else
/// the smooth surface of the labels (SmoothLabelSurface, sigma = scale voxels), projections
/// looked for within two of the largest voxel spacings, and the vertices found on the target
/// so far (FitSurfaceVertices' onTarget). Without a target or a grid it fits nothing.
class SurfaceFit
{
public:
  SurfaceFit(const SurfaceTarget* given, const LabelGrid* labels, double scale);
  ~SurfaceFit();
  bool Active() const { return this->Target != nullptr && this->Radius > 0; }
  /// One FitSurfaceVertices call with these settings (an empty result when not Active).
  SurfaceFittingResult Fit(TetTopology& topo,
    const std::vector<std::uint8_t>* classes,
    QualityMeasure measure,
    double floor,
    int threads);

private:
  std::unique_ptr<SmoothLabelSurface> Own;
  const SurfaceTarget* Target = nullptr;
  double Radius = 0, Offset = 0; // projection radius, largest chord compensation
  std::vector<Vec3> OnTarget;
};
} // namespace voxeltet
