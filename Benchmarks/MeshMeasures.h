// The benchmark's measures of a tet mesh, whatever produced it: size, the paper's quality
// summary (SummarizeQuality), validity (CheckTetMesh), the Hausdorff distance between the mesh
// boundary and an exact sphere, and the per-material volume error against the voxels.
#pragma once

#include "Common/LabelGrid.h"
#include "Common/MeshValidity.h"
#include "Common/TetMesh.h"
#include "Common/TetQuality.h"

#include <array>
#include <cstddef>
#include <vector>

namespace voxeltet
{
/// The faces that belong to one tet only (the domain boundary), oriented outward.
std::vector<std::array<int, 3>> DomainBoundaryFaces(const TetMesh& mesh);

struct SphereHausdorff
{
  double MeshToSphere = 0; // max over the boundary of the distance to the sphere (mm)
  double SphereToMesh = 0; // max over the sphere samples of the distance to the boundary (mm)
  double Hausdorff = 0;    // the larger one (mm)
  std::size_t SphereSamples = 0;
};

/// Mesh -> sphere is exact: over a triangle, |p - c| is largest at a vertex and smallest at
/// the point of the triangle closest to c. Sphere -> mesh samples the sphere (Fibonacci
/// points) and measures the distance to the boundary triangles with a CGAL AABB tree; the
/// sampling misses at most the samples' covering radius, about 0.6 x sampleSpacing.
SphereHausdorff HausdorffToSphere(const TetMesh& mesh,
  const Vec3& centre,
  double radius,
  double sampleSpacing);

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
};

/// All the measures. sphereRadius > 0: the volume is the sphere of that radius centred on
/// sphereCentre (world), and the Hausdorff distance is measured.
MeshMeasurements MeasureMesh(const TetMesh& mesh,
  const LabelGrid& grid,
  double sphereRadius,
  const Vec3& sphereCentre);
} // namespace voxeltet
