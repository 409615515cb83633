// Dual tetrahedralisation of a discrete centroidal Voronoi clustering (paper section 4.2 and
// 4.2.1, Documentation/Algorithm.md section 4): the sites become the vertices of a valid
// multi-material tetrahedral mesh, each tet labelled by the voxels it covers.
#pragma once

#include "Clustering/DiscreteCVD.h"
#include "Common/LabelGrid.h"
#include "Common/Misclassification.h"
#include "Common/Progress.h"
#include "Common/TetMesh.h"

#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

namespace voxeltet
{
class StopFlag; // Common/Parallel.h
namespace dual
{
struct CellCoverage;
}

/// A label whose mesh volume is above this factor times its voxel volume, or below its inverse,
/// is named in a warning.
constexpr double VolumeWarningFactor = 1.5;

struct DualParameters
{
  /// Local repairs allowed per vertex before its star is settled once at the least voxel cost
  /// (a fill with one of its materials or cells dropped to the background, frozen after); when
  /// no settlement is left, a last resort that only drops cells terminates. Range 1..1000,
  /// default 16.
  int MaximumRepairVisits = 16;
  /// Flat tets on the domain boundary (minimal dihedral angle below this, in degrees, and no
  /// more voxels of their material than of the background) are dropped where the boundary stays
  /// manifold. 0 keeps them. Range 0..60, default 10.
  double BoundarySliverAngle = 10.0;
  /// Measure how many tets are discrete-dual quadruples (one pass over the grid vertices).
  bool ComputeDualAgreement = true;
  /// OpenMP threads, 0: all cores. The result does not depend on it.
  int NumberOfThreads = 0;
};

/// Figures of one run; "voxel" counts are voxel centres.
struct DualStatistics
{
  std::size_t DelaunayTets = 0;          // finite tets of the Delaunay triangulation of the sites
  std::size_t LabelledTets = 0;          // tets given a material before the repair
  std::size_t RelabelledTets = 0;        // label changes made by the manifold repair
  std::size_t LocalRepairs = 0;          // pinched vertex stars fixed by a least-cost relabelling
  std::size_t FallbackRepairs = 0;       // pinched stars fixed by the fallback (should be 0)
  std::size_t SettledStars = 0;          // of them: settled at the least voxel cost
  std::size_t ClearedStars = 0;          // of them: cleared to the background (last resort)
  std::size_t RescuedSites = 0;          // sites whose tets were all background, given one tet
  std::size_t PeeledSlivers = 0;         // flat boundary tets dropped (BoundarySliverAngle)
  std::size_t FilledPits = 0;            // background cells filled around deep sites (pits)
  std::size_t PushedSites = 0;           // boundary sites moved out to their background faces
  std::size_t MovedDuplicateSites = 0;   // sites equal to an earlier one, nudged to stay a vertex
  std::size_t DualQuadruples = 0;        // distinct quadruples of clusters meeting at grid vertices
  std::size_t AmbiguousGridVertices = 0; // grid vertices where more than 4 clusters meet
  std::size_t TetsInDual = 0;            // output tets whose 4 clusters form a dual quadruple
  double DualAgreement = 0;              // TetsInDual / output tets
  double DualCoverage = 0;               // dual quadruples present as output tets / DualQuadruples
  /// The output against the image (Common/Misclassification: one measure for every stage).
  MeshLabelAgreement Agreement;
  std::size_t DomainVoxels = 0;       // Agreement.ForegroundVoxels
  std::size_t MisplacedVoxels = 0;    // domain voxels in no tet or a tet of another material, plus
                                      // background voxels inside a tet (from Agreement)
  double MisplacedVoxelFraction = 0;  // MisplacedVoxels / DomainVoxels
  std::vector<double> MaterialVolume; // per material: volume of its tets (world units)
  std::vector<double> VoxelVolume;    // per material: number of voxels x voxel volume
  std::size_t DroppedSites = 0;       // sites left out of the mesh (no tet could hold them)
  std::vector<std::int32_t> VanishedMaterials; // materials with sites but no tet in the mesh
  // Wall-clock seconds of the steps (for the benchmark): Delaunay, label vote, repair, figures.
  double TriangulationSeconds = 0, LabellingSeconds = 0, RepairSeconds = 0, MeasureSeconds = 0;
};

struct DualResult
{
  /// Vertex i is site SiteOfVertex[i]; every site is a vertex unless the manifold repair's last
  /// resort had to leave some out (Statistics.DroppedSites, with a warning).
  TetMesh Mesh;
  std::vector<VertexClass> VertexClasses; // per vertex, from the site
  /// Per vertex: its site (cluster). The identity unless sites were left out (DroppedSites).
  std::vector<int> SiteOfVertex;
  DualStatistics Statistics;
  StopReason Reason = StopReason::Converged;
  /// The error, or warnings: moved sites, fallback repairs, sites left out, labels with sites but
  /// no tet, labels whose mesh volume is off their voxel volume by more than VolumeWarningFactor.
  std::string Message;
};

class DualTetrahedralizer
{
public:
  explicit DualTetrahedralizer(const DualParameters& parameters);
  /// clusterId: per voxel of grid, the cluster in [0, sites.size()) or -1 outside the domain.
  /// sites: one per cluster, world coordinates.
  DualResult Run(const LabelGrid& grid,
    const std::vector<std::int32_t>& clusterId,
    const std::vector<ClusterSite>& sites,
    Progress& progress) const;

private:
  bool Validate(const LabelGrid& grid,
    const std::vector<std::int32_t>& clusterId,
    const std::vector<ClusterSite>& sites,
    std::string& error) const;
  /// Step 4's figures of the mesh: the voxel agreement and volumes (MeasureVoxels), the
  /// warnings (Warn), the agreement with the discrete dual (MeasureDual). False when stopped.
  /// coverage, cellLabels: step 2's coverage and the cells' final labels (the mesh's tets are
  /// the cells of label >= 0, in cell order).
  bool Measure(const LabelGrid& grid,
    const std::vector<std::int32_t>& clusterId,
    const std::vector<std::int32_t>& siteMaterial,
    const dual::CellCoverage& coverage,
    const std::vector<std::int32_t>& cellLabels,
    DualResult& result,
    StopFlag& stop,
    std::ostringstream& warnings) const;
  void MeasureVoxels(const LabelGrid& grid,
    const dual::CellCoverage& coverage,
    const std::vector<std::int32_t>& cellLabels,
    DualResult& result) const;
  void Warn(const LabelGrid& grid,
    const std::vector<std::int32_t>& siteMaterial,
    DualResult& result,
    std::ostringstream& warnings) const;
  void MeasureDual(const LabelGrid& grid,
    const std::vector<std::int32_t>& clusterId,
    DualResult& result,
    StopFlag* stop) const;

  DualParameters Parameters;
};
} // namespace voxeltet
