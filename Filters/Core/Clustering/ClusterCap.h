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
/// least along a thin part (clusters of 1-4 voxels cannot be centroidal on the grid), 4 near a
/// thin part's end (EndMinimumCluster).
constexpr int LargestMinimumCluster = 24;
constexpr int SmallestMinimumCluster = 8;
/// The floor within EndReach voxels of the end of a thin part (RodEnds): 8 left the blunt end of
/// a rod 5 voxels across (the armadillo's ears) 6 clusters within 5 voxels of its apex, their
/// vertices 2-4 voxels back and none on the end's rim; 4 along the whole part drew the sites off
/// the rest (the armadillo's armpits) and thinned the rods to one tet across (BENCHMARKS.md
/// sessions 19, 20).
constexpr int EndMinimumCluster = 4;
/// The code of a voxel in a component where labels meet: the cap there is LargestMinimumCluster
/// or, at a coarse budget, a fraction of the mean cluster (PointDensity, CoarseToFine.cxx).
constexpr int JunctionMinimumCluster = LargestMinimumCluster + 1;
/// Codes above JunctionMinimumCluster: the junctions' cap graded down near a thin label
/// (GradeJunctionCaps), LargestMinimumCluster at the first up to just under the full cap.
constexpr int FirstGradedJunctionCode = JunctionMinimumCluster + 1;
constexpr int LastGradedJunctionCode = 255;
/// How fast the graded cap's cluster edge grows away from a thin label, per unit length: the
/// density's default `Gradation` (its sizing field h grows by at most this, section 2).
constexpr double JunctionCapGradation = 0.5;

/// The smallest cluster for a part t voxels thick: about a quarter of t across, m = (t / 4)^3,
/// clamped to [EndMinimumCluster, LargestMinimumCluster] (4 up to t = 6, 8 at t = 8, 24 from
/// t = 12); MinimumClusterSizes raises it to SmallestMinimumCluster away from a thin part's end.
int ClusterForThickness(int t);

/// Per voxel of the grid (0 outside the domain): the smallest expected cluster in voxels. In a
/// component of one label (SingleLabelComponents) ClusterForThickness(t), at least
/// SmallestMinimumCluster except near the end of a thin part (RodEnds), elsewhere
/// JunctionMinimumCluster (a code: LargestMinimumCluster or the budget's cap). t: over the balls
/// that hold the voxel and no centre of a voxel outside the domain (the image's frame counts as
/// outside), centred on a voxel, the longest of the shortest runs of domain voxels along the three
/// grid axes through their centres. At the voxel itself a layer tangent to a grid plane has short
/// runs in a thick part (the torus's tube, 25 voxels across: 6376 of its 87376 voxels had runs
/// under 12, which drew its sites into those layers). Deterministic and independent of the thread
/// count.
std::vector<std::uint8_t> MinimumClusterSizes(const LabelGrid& grid, int threads);

/// The cap in voxels of a junction code (JunctionMinimumCluster or a graded code) when the full
/// junctions' cap is junction voxels.
double JunctionCap(int code, double junction);

/// Where labels meet the budget's cap (junction voxels, over LargestMinimumCluster) spreads the
/// sites evenly; a part of a label thinner than such a cluster's edge e_J = (junction voxels)^(1/3)
/// (no ball of diameter e_J inside its label holds the voxel: a vessel or a wall in a thick
/// label) then keeps no cluster of its own. Near such parts the junction codes of code are
/// graded: the cap's cluster edge is that of LargestMinimumCluster at the thin voxels and grows
/// by JunctionCapGradation per unit length away from them (lengths in units of the finest
/// spacing, cluster volumes in voxels), up to the full cap. Interleaved labels as thick as the
/// cap's clusters (the atlases at a coarse N) keep the full cap. Deterministic and independent of
/// the thread count.
void GradeJunctionCaps(const LabelGrid& grid,
  double junction,
  int threads,
  std::vector<std::uint8_t>& code);
} // namespace cvd
} // namespace voxeltet
