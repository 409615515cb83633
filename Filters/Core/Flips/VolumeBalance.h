// The material volume balance (Documentation/Algorithm.md section 5.2): after the last surface
// fit, the boundary and interface vertices move by the least displacement that gives every
// material the volume of its voxels (within the band Tolerance), to first order. Why: the dual and
// the fit shrink thin and small materials (the Gaussian target of a tract two voxels thick lies
// inside its voxels; a cluster's dual tets cut its corners) and their large neighbours grow by as
// much; on the JHU 2 mm atlas at 5000 vertices the median per-label volume error was 7 %.
//
// The model: moving surface vertex v by d changes material m's volume by G_v^m . d, G_v^m the
// gradient of m's volume with respect to v's position (the sum of the volume gradients of v's
// tets of material m). The displacement of least sum of squares that changes the volumes by D
// is d_v = sum_m phi_m G_v^m with M phi = D, M_mn = sum_v G_v^m . G_v^n (a sparse,
// positive semi-definite matrix over the materials; the background is free). Each round solves
// it (conjugate gradients), clamps every vertex within MaximumOffset of where the balance found
// it, and moves the vertices one by one with the surface fit's guard (SurfaceFitting.h,
// MoveSurfaceVertex: the star positive, the domain boundary embedded, no tet below
// min(the star's worst, Floor), step halving); the next round starts from what was accepted.
#pragma once

#include "Common/LabelGrid.h"
#include "Common/TetQuality.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace voxeltet
{
class TetTopology;

struct VolumeBalanceParameters
{
  QualityMeasure Measure = QualityMeasure::MinDihedral;
  /// A move may lower a star's worst quality to min(its worst, Floor), in the measure's units.
  double Floor = 22.5;
  /// How far a vertex may end from where the balance found it (world units); must be positive.
  double MaximumOffset = 1.0;
  /// Rounds of (solve, moves). Default 4.
  int Rounds = 4;
  /// The band around each target, as a fraction of it: a material within it keeps its volume,
  /// one outside is brought to the band's nearer edge (aal N 20000: a band of 0, 0.5 and 1 %
  /// gave 5.47, 5.30 and 5.19 % of the voxels misclassified, 5.11 % without the balance;
  /// Documentation/Algorithm.md section 5.2). Default 0.005.
  double Tolerance = 0.005;
};

struct VolumeBalanceResult
{
  /// Median |volume - target| / target over the balanced materials, before and after.
  double ErrorBefore = 0, ErrorAfter = 0;
  int Rounds = 0;
  /// The vertices that moved, and those whose star changed (sorted, unique).
  std::vector<int> Moved, Touched;
};

/// Moves the surface vertices of topo toward the volumes `targets` (per material index; a
/// material with a target <= 0 or no tet is not balanced, and a vertex that only touches such
/// materials stays). classes (per vertex, as the mesher's VertexClass): the interior vertices
/// (0) stay; the corners (3) move too, by at most MaximumOffset like the others (where many
/// labels meet at a low N most surface vertices are corners).
VolumeBalanceResult BalanceMaterialVolumes(TetTopology& topo,
  const std::vector<double>& targets,
  const std::vector<std::uint8_t>& classes,
  const VolumeBalanceParameters& parameters);
} // namespace voxeltet
