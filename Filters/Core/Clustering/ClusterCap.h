// The smallest cluster the clustering's density may ask for, per voxel (Documentation/Algorithm.md
// section 3, the cap): 24 voxels, but fewer where the domain is thin against the outside, so
// that a rod a few voxels across gets the clusters that resolve it.
//   MinimumClusterSizes  per voxel: 24, or ClusterForThickness of the shortest of the three
//                        axis runs of domain voxels through it; 24 within FaceReach voxels of a
//                        face between two labels
// Internal to the Clustering stage (PointDensity, CoarseToFine.cxx).
#pragma once

#include "Common/LabelGrid.h"

#include <cstdint>
#include <vector>

namespace voxeltet
{
namespace cvd
{
/// The cap's bounds in voxels: 24 where the domain is thick or near a face between two labels
/// (smaller clusters there scramble the dual of interleaved labels, Algorithm.md section 3), 8
/// at the least (clusters of 1-4 voxels cannot be centroidal on the grid).
constexpr int LargestMinimumCluster = 24;
constexpr int SmallestMinimumCluster = 8;

/// The smallest cluster that resolves a part t voxels across: 4 clusters per cross-section of
/// a rod of diameter t (pi t^2 / 4 voxels; a cluster of m voxels is about m^(1/3) long along the
/// rod, so it takes m^(2/3) of the cross-section): m = (pi t^2 / 16)^(3/2), clamped to
/// [SmallestMinimumCluster, LargestMinimumCluster] (8 up to t = 4, 24 from t = 7).
int ClusterForThickness(int t);

/// Per voxel of the grid (0 outside the domain): the smallest expected cluster in voxels,
/// ClusterForThickness(t) with t the shortest of the runs of domain voxels (any label) through
/// the voxel along the three grid axes, and LargestMinimumCluster within 2 voxels (Chebyshev) of
/// a face between two labels. Deterministic and independent of the thread count.
std::vector<std::uint8_t> MinimumClusterSizes(const LabelGrid& grid, int threads);
} // namespace cvd
} // namespace voxeltet
