// Discrete centroidal Voronoi clustering of the domain voxels with boundary-constrained sites
// (paper section 4.1, Documentation/Algorithm.md section 3).
//
// Elements are the domain voxels (Material != Outside) with weight m_p = density_p * voxel
// volume; the voxel graph and the cluster connectivity are 6-connectivity (face neighbours):
// every output cluster is non-empty and 6-connected. Steps (DiscreteCVD.cxx names them; the
// files are mapped in CVDLevel.h): Classify, Seed (density-weighted, one seeded engine), Grow
// (simultaneous BFS), SwapPass (ACVD edge moves over a queue of cluster-boundary voxels, O(1) per
// move from per-cluster sums; moves that would empty or disconnect a cluster are refused),
// RepairConnectivity. A stop request is polled by the workers of the passes: Run then returns
// StopReason::Aborted, whichever step it came in.
// Constrained site (ConstrainBoundarySites): the mass-weighted mean of beta_p over the cluster's
// voxels of the highest class present that share one label set, the heaviest one (eq. 11
// refined: a cluster touching two separate interfaces of one class keeps its site on one of
// them, not between them), on one side of it across a thin part (ClusterEnergy.cxx); Materials
// is that label set. After the passes every resolvable label component gets sites that span it
// (LabelSites.cxx).
// The density: only its shape matters. It is divided by its maximum (a constant factor of it,
// e.g. the density filter's NumberOfVertices, changes nothing) and capped where it would ask
// for clusters under 24 voxels (smaller clusters cannot be centroidal on the grid and scramble
// the dual's labels, see PointDensity in the .cxx). The sums are in units of the finest
// spacing: the result does not depend on the scale of the image.
// Components: a 6-connected component of the domain with fewer voxels than a mean cluster
// (domain voxels / N) is left out and named in Message (KeepAllComponents keeps it); every kept
// component gets at least min(4, its voxels / mean cluster) clusters.
// Seeds: drawn with probability rho^(3/5), the point density of a CVD of density rho in 3D.
// Coarse to fine: the clustering first runs on 2x2x2-downsampled grids while their typical
// clusters (the 20 % quantile of the expected sizes, from rho^(3/5)) keep >= 8 voxels and their
// mean cluster >= 8; each level's
// result is projected onto the next finer grid and refined there. A level's passes end when a pass
// moves nothing, when the energy decreased by at most EnergyTolerance (relative) over the last 5
// passes, when the sites moved by at most SiteTolerance of their clusters' size per pass over
// those passes, or after MaximumNumberOfPasses. EnergyPerPass and NumberOfPasses are those of the
// input grid's level; Levels reports each level's passes. Threads (Common/Parallel.h):
// classification, projection and downsampling, and the two parallel phases of each pass (slabs
// of z layers moving voxels between the clusters they own) run in parallel; the slabs depend on
// the grid only, so the result does not depend on NumberOfThreads.
#pragma once

#include "Common/LabelGrid.h"
#include "Common/Progress.h"
#include "Common/TetMesh.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace voxeltet
{
struct ClusteringParameters
{
  int NumberOfClusters = 1000;     // N, the vertex budget (clamped to the domain voxel count)
  int MaximumNumberOfPasses = 200; // budget of ACVD swap passes (per level)
  /// A level ends when its energy decreased by at most this fraction over the last 5 passes
  /// (0: only a pass without moves ends it, or the budget).
  double EnergyTolerance = 3e-4;
  /// A level ends when its sites moved by at most this fraction of their clusters' size per pass
  /// (the root mean square over the clusters and the last 5 passes; the size: the edge of a cube
  /// of the cluster's volume). 0: only the energy tolerance, a pass without moves or the budget.
  double SiteTolerance = 0.02;
  /// Where labels meet, no cluster is expected smaller than this fraction of the mean cluster
  /// (domain voxels / N): a budget too coarse for the medial axis's sizes spreads its sites
  /// nearly evenly there (the atlases' quality and misclassification). 0: the density's own
  /// sizes down to 24 voxels. Near a part of a label more than four times thinner than such a
  /// cluster (a CT's vessels in the body) the cap is graded down to clusters twice its thickness
  /// across (GradeJunctionCaps, Documentation/Algorithm.md section 3).
  double JunctionClusterFraction = 0.8;
  std::uint32_t Seed = 0;             // the one seed of all randomness
  bool ConstrainBoundarySites = true; // paper eq. 11: sites on the highest voxel class present
  /// Every 6-connected component of the domain gets at least one site, however small (N is
  /// raised when there are more components than N). Off: a component of fewer voxels than a
  /// mean cluster (domain voxels / N) is left out of the clustering and named in the message.
  bool KeepAllComponents = false;
  int NumberOfThreads = 0; // 0: all cores; the result does not depend on it
};

/// A 6-connected component of the domain that the budget N does not resolve (left out).
struct SmallComponent
{
  std::int32_t Material = 0;  // the material index of its first voxel (in voxel order)
  bool Mixed = false;         // it holds more than one material
  std::size_t Voxels = 0;     // its voxel count
  std::size_t FirstVoxel = 0; // its first voxel (in voxel order)
  long long KeptFromN = 0;    // the smallest N that keeps it (domain voxels / its voxels)
};

/// One cluster's site, in world coordinates.
struct ClusterSite
{
  Vec3 Position{ 0, 0, 0 };
  VertexClass Class = VertexClass::Interior;
  /// Material indices around the site, ascending, Outside (-1) for the background; unused = -2.
  std::array<std::int32_t, 4> Materials{ -2, -2, -2, -2 };
  // With m_p = rho'_p * voxel volume (world units), rho' the clustering's density: the input
  // density divided by its maximum (1 for a uniform one), capped where its clusters would be
  // smaller than 8 voxels (see DiscreteCVD.cxx).
  double Energy = 0; // sum of m_p |gamma_p - z_i|^2 over the cluster
  double Mass = 0;   // M_i = sum of m_p
};

/// Why the passes of one level ended.
enum class LevelStop
{
  NoMoves,      // a pass moved nothing
  Tolerance,    // the energy tolerance was met
  SitesSettled, // the site tolerance was met
  PassLimit,    // MaximumNumberOfPasses ran
  Skipped,      // the level's domain has more components than clusters: not clustered
  Aborted
};
const char* ToString(LevelStop stop);

/// The passes of one level of the coarse-to-fine scheme.
struct LevelReport
{
  std::array<int, 3> Dims{ 0, 0, 0 }; // the level's grid
  std::size_t DomainVoxels = 0;
  int Passes = 0;            // including the passes after a final repair (level 0)
  long long FirstMoves = -1; // moves of the first pass (-1: no pass)
  long long LastMoves = -1;  // moves of the last pass
  double Energy = 0;         // after the passes, in the level's length unit (not world units)
  LevelStop Stop = LevelStop::NoMoves;
};

struct ClusteringResult
{
  /// Per voxel: cluster index in [0, N), or -1 outside the domain.
  std::vector<std::int32_t> ClusterId;
  /// Per voxel: 0 outside, else 1 interior, 2 interface, 3 junction curve, 4 junction point.
  std::vector<std::uint8_t> VoxelClass;
  std::vector<ClusterSite> Sites; // exactly N, each from a non-empty connected cluster
  /// The components left out (ClusterId -1, VoxelClass 0 on their voxels), largest first.
  std::vector<SmallComponent> LeftOutComponents;
  std::size_t NumberOfComponents = 0; // 6-connected components of the domain
  std::vector<double> EnergyPerPass;  // total energy after initialisation, then after each pass
  int NumberOfPasses = 0;             // level 0's passes
  std::vector<LevelReport> Levels;    // coarsest first, the input grid's level last
  StopReason Reason = StopReason::Converged;
  std::string Message; // the error, or warnings such as the clamp of N
};

/// result.Levels as text, one line per level, coarsest first ("clustering level 1: 219x177x83
/// grid, ... voxels, 12 passes, moves 1234 first / 56 last, energy tolerance").
std::string LevelReportText(const ClusteringResult& result);

class DiscreteCVD
{
public:
  explicit DiscreteCVD(const ClusteringParameters& parameters);
  /// density: per voxel of the grid (or empty for uniform), finite and >= 0.
  ClusteringResult Run(const LabelGrid& grid,
    const std::vector<float>& density,
    Progress& progress) const;
  /// The same with a density the caller gives away: the clustering's point density takes its
  /// storage (4 bytes per voxel less at the peak).
  ClusteringResult Run(const LabelGrid& grid,
    std::vector<float>&& density,
    Progress& progress) const;
  /// The same with a grid whose materials the caller gives away too: the components left out are
  /// cleared (Outside) in grid.Material itself instead of in a copy of it (4 bytes per voxel
  /// less at the peak when any is left out; HarvardOxford N 5000 leaves out 17). Its geometry,
  /// crop and label values stay as they were.
  ClusteringResult RunInPlace(LabelGrid& grid,
    std::vector<float>&& density,
    Progress& progress) const;

private:
  ClusteringResult Run(const LabelGrid& grid,
    std::vector<float>&& density,
    Progress& progress,
    LabelGrid* inPlace) const;
  ClusteringParameters Parameters;
};
} // namespace voxeltet
