// How well a labelled tet mesh matches a label image (issue 11): which voxel centres lie in a
// tet of their own label, of another label or in none, and the volume of each label in the
// mesh against its voxels. One rasteriser of tets over voxel centres for every stage that needs
// it (the dual's label vote, this measure).
#pragma once

#include "Common/LabelGrid.h"
#include "Common/TetMesh.h"

#include <array>
#include <cstddef>
#include <vector>

namespace voxeltet
{
class StopFlag; // Common/Parallel.h
/// Voxel centres I0..I1 (inclusive) of row (J, K) of the grid.
struct VoxelRow
{
  int J, K, I0, I1;
};

/// Rasterises tets over the voxel centres of a grid, scan lines along i. A centre on a face
/// shared by two tets is counted in exactly one of them: both evaluate the face's plane from its
/// vertex ids in ascending order (bit-identical coefficients up to an exact negation) and break
/// ties by the fixed symbolic perturbation p + (e, e^2, e^3). So in a conforming mesh each voxel
/// centre is inside at most one tet (exactly one inside the mesh's closed region).
class TetRasterizer
{
public:
  /// worldPoints: the mesh vertices (world coordinates); tets positively oriented in world.
  TetRasterizer(const GridGeometry& geometry, const std::vector<Vec3>& worldPoints);
  /// The vertices in grid coordinates (GridGeometry::ToGrid).
  const std::vector<Vec3>& GridPoints() const { return Grid; }
  /// Slices k of the grid that the tet's bounding box spans; empty when kFirst > kLast.
  void SliceRange(const std::array<int, 4>& tet, int& kFirst, int& kLast) const;
  /// Appends the rows of voxel centres inside the tet, for slices kFirst..kLast only.
  void AppendRows(const std::array<int, 4>& tet,
    int kFirst,
    int kLast,
    std::vector<VoxelRow>& rows) const;
  /// All rows of the tet.
  void AppendRows(const std::array<int, 4>& tet, std::vector<VoxelRow>& rows) const;

private:
  const GridGeometry& Geometry;
  std::vector<Vec3> Grid;
  bool Flip; // a reflecting Direction turns the world's positive orientation negative here
};

/// Agreement of one label (material index) of the grid with the mesh.
struct LabelAgreement
{
  std::size_t Voxels = 0;        // voxel centres of this label
  std::size_t VoxelsRight = 0;   // of them, inside a tet of this label
  std::size_t CoveredVoxels = 0; // voxel centres of any label (background too) in its tets
  double VoxelVolume = 0;        // Voxels x voxel volume
  double MeshVolume = 0;         // volume of the tets of this label
  /// (MeshVolume - VoxelVolume) / VoxelVolume; 0 when both are 0, +inf when only voxels are.
  double VolumeError = 0;
};

struct MeshLabelAgreement
{
  std::size_t ForegroundVoxels = 0;
  /// Foreground voxel centres inside a tet of another label or in no tet.
  std::size_t MisclassifiedVoxels = 0;
  std::size_t UncoveredVoxels = 0;        // foreground centres in no tet (part of the above)
  std::size_t BackgroundVoxelsInTets = 0; // background centres inside a tet
  /// Centres inside more than one tet: 0 for a conforming mesh, else tets overlap there (the
  /// first tet by index is taken for the counts above).
  std::size_t MultiplyCoveredVoxels = 0;
  double Misclassification = 0;  // MisclassifiedVoxels / ForegroundVoxels
  double BackgroundFraction = 0; // BackgroundVoxelsInTets / ForegroundVoxels
  /// Median of |VolumeError| over the labels that have voxels.
  double MedianVolumeError = 0;
  /// Per material index of the grid (size grid.NumberOfMaterials()).
  std::vector<LabelAgreement> Labels;
};

/// Measures the mesh (world coordinates, per-tet Material indices into grid.LabelValues) against
/// the grid. threads: as ResolveThreads; the result does not depend on it. Throws
/// std::invalid_argument when mesh.Material does not have one entry per tet or a tet refers to
/// a missing point. A tet material outside [0, grid.NumberOfMaterials()) is "another label".
/// stop (optional): polled before each slice; once set the counts are incomplete.
MeshLabelAgreement MeasureLabelAgreement(const LabelGrid& grid,
  const TetMesh& mesh,
  int threads,
  StopFlag* stop = nullptr);

/// The figures of MeasureLabelAgreement from centre counts made by the caller with the same
/// TetRasterizer over the same conforming tets (the dual's label vote, VoxelCoverage: its cells
/// are the dual mesh's tets, so no second rasterisation): in `result`, per label VoxelsRight and
/// CoveredVoxels, and BackgroundVoxelsInTets, are set by the caller; coveredForeground is the
/// number of foreground centres in some tet. This adds the labels' voxels, the tets' volumes and
/// the summary (MultiplyCoveredVoxels stays the caller's: 0 for a conforming mesh).
void CompleteLabelAgreement(const LabelGrid& grid,
  const TetMesh& mesh,
  std::size_t coveredForeground,
  int threads,
  MeshLabelAgreement& result);

/// The same for a mesh whose Material indexes meshLabels (label values) rather than the grid's
/// materials: they are matched by value; a label the grid does not have is "another label".
MeshLabelAgreement MeasureLabelAgreement(const LabelGrid& grid,
  const TetMesh& mesh,
  const std::vector<long long>& meshLabels,
  int threads,
  StopFlag* stop = nullptr);
} // namespace voxeltet
