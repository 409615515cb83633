// The smallest cluster the clustering's density may ask for, per voxel (Documentation/Algorithm.md
// section 3, the cap): 24 voxels, but fewer where a component of one label is thin, so that a
// rod a few voxels across gets the clusters that resolve it.
//   MinimumClusterSizes  per voxel: ClusterForThickness of the part's thickness there (the
//                        shortest axis run through the centre of an inscribed ball holding it)
//                        in a component of one label, else 24
// Internal to the Clustering stage (PointDensity, CoarseToFine.cxx).
#pragma once

#include "Common/LabelGrid.h"

#include <cstdint>
#include <vector>

namespace voxeltet
{
namespace cvd
{
/// The cap's bounds in voxels: 24 where the domain is thick or where labels meet (smaller
/// clusters there scramble the dual of interleaved labels, Algorithm.md section 3), 8 at the
/// least (clusters of 1-4 voxels cannot be centroidal on the grid).
constexpr int LargestMinimumCluster = 24;
constexpr int SmallestMinimumCluster = 8;
/// The code of a voxel in a component where labels meet: the cap there is LargestMinimumCluster
/// or, at a coarse budget, a fraction of the mean cluster (PointDensity, CoarseToFine.cxx).
constexpr int JunctionMinimumCluster = LargestMinimumCluster + 1;

/// The smallest cluster for a part t voxels thick: about a quarter of t across, m = (t / 4)^3,
/// clamped to [SmallestMinimumCluster, LargestMinimumCluster] (8 up to t = 8, 24 from t = 12).
int ClusterForThickness(int t);

/// Per voxel of the grid (0 outside the domain): the smallest expected cluster in voxels. In a
/// component of one label (SingleLabelComponents) ClusterForThickness(t), elsewhere
/// JunctionMinimumCluster (a code: LargestMinimumCluster or the budget's cap). t: over the balls
/// that hold the voxel and no centre of a voxel outside the domain (the image's frame counts as
/// outside), centred on a voxel, the longest of the shortest runs of domain voxels along the three
/// grid axes through their centres. At the voxel itself a layer tangent to a grid plane has short
/// runs in a thick part (the torus's tube, 25 voxels across: 6376 of its 87376 voxels had runs
/// under 12, which drew its sites into those layers). Deterministic and independent of the thread
/// count.
std::vector<std::uint8_t> MinimumClusterSizes(const LabelGrid& grid, int threads);
} // namespace cvd
} // namespace voxeltet
