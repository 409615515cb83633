// The chord compensation of the surface fit (SurfaceFitting.h, CompensateChords; Documentation/
// Algorithm.md section 5.1), for all the surface vertices of a sweep at once: each surface
// triangle and each of its corners is projected once, however many of its vertices move.
#pragma once

#include "Flips/SurfaceFitting.h"

#include <cstdint>
#include <vector>

namespace voxeltet
{
/// offsets[i]: 3/4 of the area-weighted mean gap (projection - centroid) over the surface
/// triangles of vertex vertices[i] (a patch or curve vertex), each triangle taken on
/// its own patch (the materials of its two sides) and with
/// its corners on the target (their projections): the gap of the inscribed triangle, whatever
/// offset the corners carry now (measured on the current corners, the gap shrinks by their own
/// compensation and the sweeps oscillate about 3/7 of it). At most `largest` long; zero if
/// none is found. The same offsets as one vertex at a time, bit for bit: every projection is
/// a pure function of its query. Projections go through memo when given (ProjectionMemo,
/// prepared for `threads`), in parallel.
void ChordCompensations(const TetTopology& topo,
  const SurfaceTarget& target,
  double radius,
  double largest,
  int threads,
  ProjectionMemo* memo,
  const std::vector<int>& vertices,
  std::vector<Vec3>& offsets);
} // namespace voxeltet
