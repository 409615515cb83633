// The discrete medial axis of every region (each label and the background) from the feature
// transform of the boundary distance (Documentation/Algorithm.md section 2; Hesselink & Roerdink
// 2008's integer medial axis, with an angle criterion against boundary noise).
#pragma once

#include "Common/LabelGrid.h"
#include "Density/DistanceTransform.h"

#include <cstdint>
#include <vector>

namespace voxeltet
{
/// A pair of 6-neighbours p, q of the same material with nearest faces f_p != f_q marks the
/// one of them nearer to the bisector of f_p and f_q when
///  - the angle between the feature vectors f_p - p and f_q - q is >= pruningAngle (degrees):
///    two sides of a thin part look opposite ways (180), a box edge at 90; the branch grown
///    by a 1-voxel bump sees both sides of the bump under a small angle and is pruned;
///  - |f_p - f_q| >= MinimumFeatureSeparation |p - q|: on a flat or staircase boundary the
///    features of neighbours are translates (ratio 1) or one step apart (ratio 1.58), the two
///    sides of a 2-voxel plate are 2 steps apart.
/// A voxel with boundary faces on two opposite sides and at least two neighbours of its own
/// material (a 1-voxel-thick plate or rod; not the tip of a 1-voxel bump) is medial too, and
/// so is a voxel on the axis of a rod along a grid axis (IsRodAxis) in a component of the domain
/// that holds one label (SingleLabelComponents) or, when the domain holds one label, in the
/// background.
/// Last, groups of fewer than 8 (26-connected) medial voxels all within ShallowDepth voxels of
/// the boundary are removed: the staircase of a voxelised curved surface makes them. Where the
/// rod rule acts such a group stays when it lies on a ridge of the boundary distance (no
/// 26-neighbour of its material rises from it faster than RidgeSlope per unit length): the
/// pieces of a thin rod's axis towards its tapering end, broken where the axis crosses the grid.
/// Returns 1 for medial voxels, 0 elsewhere. Deterministic, independent of threads. stop
/// (optional): polled before each slab; once set the result is incomplete.
std::vector<std::uint8_t> ComputeMedialAxis(const LabelGrid& grid,
  const DistanceField& distance,
  double pruningAngle,
  int threads,
  StopFlag* stop = nullptr);

constexpr double MinimumFeatureSeparation = 1.95;
/// Within ShallowDepth voxels of the boundary a pair needs an angle >= ShallowAngle degrees.
constexpr double ShallowDepth = 2.5;
constexpr double ShallowAngle = 120.0;
/// A staircase speck climbs towards the deeper part behind it at 0.62-1 per unit length (most
/// at 0.71, a diagonal neighbour a voxel deeper); the armadillo's ears' and tail's axis pieces
/// at 0-0.49 (their radius falls by at most half a voxel a step).
constexpr double RidgeSlope = 0.55;
} // namespace voxeltet
