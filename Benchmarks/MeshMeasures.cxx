#include "MeshMeasures.h"

#include <algorithm>
#include <cmath>

namespace voxeltet
{
std::vector<double> MaterialVolumes(const TetMesh& mesh, int numberOfMaterials)
{
  std::vector<double> volumes(std::max(0, numberOfMaterials), 0.0);
  for (std::size_t t = 0; t < mesh.Tets.size(); ++t)
  {
    const int m = t < mesh.Material.size() ? mesh.Material[t] : 0;
    if (m >= 0 && m < numberOfMaterials)
    {
      const auto& T = mesh.Tets[t];
      const auto& P = mesh.Points;
      volumes[m] += SignedVolume(P[T[0]], P[T[1]], P[T[2]], P[T[3]]);
    }
  }
  return volumes;
}

MeshMeasurements MeasureMesh(const TetMesh& mesh,
  const LabelGrid& grid,
  double sphereRadius,
  const Vec3& sphereCentre)
{
  MeshMeasurements m;
  m.Vertices = mesh.Points.size();
  m.Tets = mesh.Tets.size();
  m.Quality = SummarizeQuality(mesh);
  m.Validity = CheckTetMesh(mesh);
  const int materials = grid.NumberOfMaterials();
  std::vector<double> voxels(materials, 0.0);
  for (const std::int32_t v : grid.Material)
    if (v >= 0)
    {
      voxels[v] += grid.Geometry.VoxelVolume();
    }
  const std::vector<double> volumes = MaterialVolumes(mesh, materials);
  for (int k = 0; k < materials; ++k)
  {
    const double e = voxels[k] > 0 ? 100.0 * (volumes[k] - voxels[k]) / voxels[k] : 0.0;
    m.VolumeErrorPercent.push_back(e);
    m.MaxAbsVolumeErrorPercent = std::max(m.MaxAbsVolumeErrorPercent, std::abs(e));
    m.MaterialsOffByOver1Percent += std::abs(e) > 1.0 ? 1 : 0;
  }
  if (sphereRadius > 0)
  {
    m.HasSphere = true;
    // 0.25 mm for R = 100 (2 million samples): a bias of at most 0.04 % of the diagonal.
    const double spacing = 0.0025 * sphereRadius;
    m.Distance = HausdorffToSphere(mesh, sphereCentre, sphereRadius, spacing);
    const double diagonal = 2.0 * sphereRadius * std::sqrt(3.0);
    m.HausdorffPercent = 100.0 * m.Distance.Hausdorff / diagonal;
  }
  return m;
}
} // namespace voxeltet
