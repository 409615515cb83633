// The K-Lipschitz sizing field of the density (Documentation/Algorithm.md section 2):
// h(x) = min over boundary voxels y of lfs(y) + K |x - y| (Alliez et al. 2005), by propagating
// sites along the grid lines.
#pragma once

#include "Common/LabelGrid.h"
#include "Common/Parallel.h"

#include <cstdint>
#include <vector>

namespace voxeltet
{
struct DistanceWorkspace;

/// At most this many rounds (a sweep of every axis each) of the propagation.
constexpr int MaximumSizingRounds = 50;

/// Seeds each domain voxel with the voxel of its nearest boundary face (feature, whose storage
/// the sites then take over) weighted by its local feature size, then propagates the sites
/// along the grid lines until nothing changes: then h(p) <= h(q) + K |p - q| for all
/// 6-neighbours. size: h on the domain (unclamped; other voxels unspecified); workspace.G ends
/// up holding the weights (dead: the caller may reuse it). Without keepFeatureSize the local
/// feature size is freed once the seeds have read it (before size is made and the sweeps'
/// per-voxel flags).
/// Returns the number of rounds.
/// Deterministic whatever the thread count (a sweep's chunks touch disjoint lines); stop is
/// polled before each chunk, and once set the field is incomplete.
int PropagateSizes(const LabelGrid& grid,
  double gradation,
  std::vector<float>& localFeatureSize,
  bool keepFeatureSize,
  std::vector<std::uint32_t>& feature,
  DistanceWorkspace& workspace,
  std::vector<float>& size,
  int threads,
  StopFlag& stop);
} // namespace voxeltet
