// The density map of paper section 4.1 (Fig. 2c), Documentation/Algorithm.md section 2: boundary
// distance, medial axis, local feature size, the K-Lipschitz sizing field h and rho = h^-5.
#pragma once

#include "Common/LabelGrid.h"
#include "Common/Progress.h"

#include <cstdint>
#include <string>
#include <vector>

namespace voxeltet
{
class StopFlag;      // Common/Parallel.h
class ProgressRange; // Common/Parallel.h
struct DistanceWorkspace;
struct DistanceField;

struct MedialAxisDensityParameters
{
  /// K > 0: h grows at most by K per unit length away from the boundary (Alliez et al. 2005).
  double Gradation = 0.5;
  /// Lower clamp of h (physical units); 0: automatic, the largest voxel spacing (a CVD cell
  /// cannot be smaller than a voxel, and this bounds the effect of 1-voxel noise).
  double MinimumSize = 0.0;
  /// Upper clamp of h (physical units); 0: automatic, no upper clamp.
  double MaximumSize = 0.0;
  /// Uniform: h is the constant (domain volume / NumberOfVertices)^(1/3); the medial axis is
  /// still computed (for display) but not used.
  bool Uniform = false;
  /// Minimum angle (degrees, 0..180) between the feature vectors of two neighbours for them
  /// to make a medial voxel (see ComputeMedialAxis). 0 keeps every branch.
  double MedialAxisPruning = 80.0;
  /// The vertex budget N that the density predicts: the sum of rho^(3/5) over the domain voxels
  /// (the integral with volumes in voxels). It scales the Density array only: the clustering
  /// does not depend on a constant factor of the density.
  int NumberOfVertices = 1000;
  int NumberOfThreads = 0; // 0: all cores; the result does not depend on it
  /// false: Distance, MedialAxis, LocalFeatureSize and Size are freed as soon as the next step
  /// has what it needs and come back empty (the filter without OutputFeatureArrays: up to 5
  /// bytes per voxel less at the stage's peak).
  bool KeepFeatureArrays = true;
};

struct MedialAxisDensityResult
{
  // Per voxel of the grid (i fastest):
  std::vector<float> Distance;             // to the nearest boundary-face midpoint; -1: no boundary
  std::vector<std::uint8_t> MedialAxis;    // 1 on the medial axis of any region (background too)
  std::vector<float> LocalFeatureSize;     // on domain voxels with a boundary face, 0 elsewhere
  std::vector<float> Size;                 // h(x) on the domain, 0 outside
  std::vector<float> Density;              // rho on the domain (per voxel volume), 0 outside
  double MinimumSize = 0, MaximumSize = 0; // the clamps used (MaximumSize inf: none)
  std::size_t NumberOfBoundaryFaces = 0;
  std::size_t NumberOfMedialVoxels = 0;
  int NumberOfSizingRounds = 0; // propagation rounds of h until nothing changed
  StopReason Reason = StopReason::Converged;
  std::string Message; // the error, or a warning (no boundary, empty medial axis)
};

class MedialAxisDensity
{
public:
  explicit MedialAxisDensity(const MedialAxisDensityParameters& parameters);
  /// userDensity: empty, or one finite value >= 0 per voxel that multiplies rho (the paper's
  /// painted density).
  MedialAxisDensityResult Run(const LabelGrid& grid,
    const std::vector<float>& userDensity,
    Progress& progress) const;
  /// The same on a grid the caller gives away: an anisotropic spacing is rescaled in place
  /// instead of on a copy of the materials (4 bytes per voxel less at the peak).
  MedialAxisDensityResult Run(LabelGrid&& grid,
    const std::vector<float>& userDensity,
    Progress& progress) const;

private:
  std::string Validate(const LabelGrid& grid, const std::vector<float>& userDensity) const;
  MedialAxisDensityResult RunInFinestUnits(LabelGrid&& grid,
    const std::vector<float>& userDensity,
    double finest,
    Progress& progress) const;
  MedialAxisDensityResult RunAtUnitSpacing(const LabelGrid& grid,
    const std::vector<float>& userDensity,
    Progress& progress) const;
  bool MedialAxisAndFeatureSize(const LabelGrid& grid,
    const ProgressRange& range,
    StopFlag& stop,
    DistanceField& distance,
    DistanceWorkspace& workspace,
    MedialAxisDensityResult& result) const;
  void LocalFeatureSize(const LabelGrid& grid,
    float deepest,
    DistanceWorkspace& workspace,
    StopFlag& stop,
    MedialAxisDensityResult& result) const;
  int SizingField(const LabelGrid& grid,
    std::vector<std::uint32_t>& feature,
    DistanceWorkspace& workspace,
    StopFlag& stop,
    MedialAxisDensityResult& result) const;
  void UniformSize(const LabelGrid& grid, MedialAxisDensityResult& result) const;
  void ClampSizes(const LabelGrid& grid, MedialAxisDensityResult& result) const;
  std::string Normalise(const LabelGrid& grid,
    const std::vector<float>& userDensity,
    MedialAxisDensityResult& result) const;

  MedialAxisDensityParameters Parameters;
};
} // namespace voxeltet
