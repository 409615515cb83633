// The chord compensation of the surface fit (SurfaceFitting.h, CompensateChords; Documentation/
// Algorithm.md section 5.1), for all the surface vertices of a sweep at once: each surface
// triangle and each of its corners is projected once, however many of its vertices move.
#pragma once

#include "Flips/SurfaceFitting.h"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <utility>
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
/// The order in which to project `count` points (point(i), world units): along a Z-order curve
/// of cubes of `cell`, so that consecutive projections read the same voxels (a projection of
/// the smooth surface reads stencils of some 10^3 voxels and waited for memory in the order of
/// vertex ids: aal N 5000's fit projections replayed 15 % faster in this order). Projections
/// are pure functions of their queries: the order changes no answer.
template<typename Point>
std::vector<std::uint32_t> SpatialOrder(std::size_t count, double cell, Point point)
{
  constexpr double infinity = std::numeric_limits<double>::infinity();
  Vec3 low{ infinity, infinity, infinity };
  for (std::size_t i = 0; i < count; ++i)
    for (int a = 0; a < 3; ++a)
      low[a] = std::min(low[a], point(i)[a]);
  // Per point: its cube's Z-order code (21 bits per axis, interleaved), then its index.
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(count);
  for (std::size_t i = 0; i < count; ++i)
  {
    const Vec3 x = point(i);
    std::uint64_t code = 0;
    for (int a = 0; a < 3; ++a)
    {
      const double u = (x[a] - low[a]) / cell;
      const std::uint64_t c = u >= 0 && u < 2097151.0 ? static_cast<std::uint64_t>(u) : 2097151u;
      for (int bit = 0; bit < 21; ++bit)
        code |= ((c >> bit) & 1u) << (3 * bit + a);
    }
    keyed[i] = { code, static_cast<std::uint32_t>(i) };
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<std::uint32_t> order(count);
  for (std::size_t i = 0; i < count; ++i)
    order[i] = keyed[i].second;
  return order;
}

void ChordCompensations(const TetTopology& topo,
  const SurfaceTarget& target,
  double radius,
  double largest,
  int threads,
  ProjectionMemo* memo,
  const std::vector<int>& vertices,
  std::vector<Vec3>& offsets);
} // namespace voxeltet
