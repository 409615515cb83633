// The clustering's density and its coarse-to-fine chain of grids (Documentation/Algorithm.md
// section 3):
//   PointDensity   expected sites per voxel from the input density: rho / max, ^(3/5), capped
//                  where a cluster would be under the voxel's minimum (MinimumClusterSizes,
//                  ClusterCap.h: 24, down to 8 where the domain is thin; water filling)
//   Coarsen        the next coarser grid: 2x2x2 blocks, majority label, mass-preserving density
//   BuildLevels    level 0 (the input grid with rho') and the coarser levels while their typical
//                  clusters (the 20 % quantile of the expected sizes) keep MinVoxelsPerCluster
//                  voxels, each with its density floor and the shift of its voxel centres
// Internal to the Clustering stage.
#pragma once

#include "Common/LabelGrid.h"

#include <memory>
#include <vector>

namespace voxeltet
{
namespace cvd
{
struct LevelChain
{
  const LabelGrid* Input = nullptr;               // level 0
  std::vector<std::unique_ptr<LabelGrid>> Coarse; // level l >= 1 is Coarse[l - 1]
  std::vector<std::vector<float>> Densities;      // per level, per domain voxel (empty: uniform)
  std::vector<float> Floors;                      // per level: the density floor
  std::vector<Vec3> Shifts;                       // per level: gamma of voxel (0,0,0), in units

  int NumberOfLevels() const { return static_cast<int>(Coarse.size()) + 1; }
  const LabelGrid& Grid(int level) const { return level == 0 ? *Input : *Coarse[level - 1]; }
  /// The level's density, or nullptr for a uniform one.
  const float* Density(int level) const
  {
    return Densities[level].empty() ? nullptr : Densities[level].data();
  }
};

/// grid: the domain to cluster; density: the input density (empty: uniform; level 0's density is
/// computed in its storage and kept for the domain voxels only, in voxel order, from before the
/// caps' passes on, as each coarser level's: CVDLevel reads it at DomainIndex::Slot) and its
/// maximum over the domain; n clusters over
/// domainVoxels voxels; junctionFraction: ClusteringParameters::JunctionClusterFraction; unit: the
/// length unit of the sums.
LevelChain BuildLevels(const LabelGrid& grid,
  std::vector<float> density,
  float maximum,
  std::size_t domainVoxels,
  int n,
  double junctionFraction,
  double unit,
  int threads);
} // namespace cvd
} // namespace voxeltet
