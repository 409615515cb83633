// The benchmark's measures of a tet mesh, whatever produced it: size, the paper's quality
// summary (SummarizeQuality), validity (CheckTetMesh), the Hausdorff distance between the mesh
// boundary and an exact sphere, and the per-material volume error against the voxels.
#pragma once

#include "Common/LabelGrid.h"
#include "Common/MeshValidity.h"
#include "Common/TetMesh.h"
#include "Common/TetQuality.h"

#include "SphereDistance.h" // Testing/Common: DomainBoundaryFaces, HausdorffToSphere

#include <array>
#include <cstddef>
#include <vector>

namespace voxeltet
{
/// Volume of each material of the mesh (mm^3); tets with a material outside [0, count) are
/// ignored.
std::vector<double> MaterialVolumes(const TetMesh& mesh, int numberOfMaterials);

struct MeshMeasurements
{
  std::size_t Vertices = 0, Tets = 0;
  QualitySummary Quality;
  ValidityReport Validity;
  bool HasSphere = false;
  SphereHausdorff Distance;
  double HausdorffPercent = 0; // Hausdorff in % of the sphere's bounding-box diagonal
  /// Per material: 100 (V_mesh - V_voxels) / V_voxels, V_voxels = voxel count x voxel volume.
  std::vector<double> VolumeErrorPercent;
  double MaxAbsVolumeErrorPercent = 0;
  int MaterialsOffByOver1Percent = 0; // materials whose |volume error| exceeds 1 % (issue 12)
};

/// All the measures. sphereRadius > 0: the volume is the sphere of that radius centred on
/// sphereCentre (world), and the Hausdorff distance is measured.
MeshMeasurements MeasureMesh(const TetMesh& mesh,
  const LabelGrid& grid,
  double sphereRadius,
  const Vec3& sphereCentre);
} // namespace voxeltet
