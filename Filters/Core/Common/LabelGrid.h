// A labeled voxel grid as the cores see it: geometry plus one compact material index per voxel.
// No VTK type here; Filters/Adapters converts vtkImageData into this once.
#pragma once

#include "Common/Vec3.h"

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace voxeltet
{
/// Geometry of a grid of voxel centres. "Grid coordinates" are (i*sx, j*sy, k*sz): physical
/// lengths along the image axes; world = Origin + Direction * grid (Documentation/Algorithm.md
/// section 0). The cores compute in grid coordinates (distances are the same) and map to world at
/// the end.
struct GridGeometry
{
  std::array<int, 3> Dims{ 0, 0, 0 }; // number of voxels along i, j, k
  Vec3 Spacing{ 1.0, 1.0, 1.0 };      // physical voxel size (> 0)
  Vec3 Origin{ 0.0, 0.0, 0.0 };       // world position of voxel (0,0,0)'s centre
  std::array<double, 9> Direction{ 1, 0, 0, 0, 1, 0, 0, 0, 1 }; // row-major, orthonormal

  std::size_t NumberOfVoxels() const
  {
    return static_cast<std::size_t>(Dims[0]) * Dims[1] * Dims[2];
  }
  std::size_t Index(int i, int j, int k) const
  {
    return (static_cast<std::size_t>(k) * Dims[1] + j) * Dims[0] + i;
  }
  void IJK(std::size_t index, int& i, int& j, int& k) const
  {
    i = static_cast<int>(index % Dims[0]);
    const std::size_t rest = index / Dims[0];
    j = static_cast<int>(rest % Dims[1]);
    k = static_cast<int>(rest / Dims[1]);
  }
  double VoxelVolume() const { return Spacing[0] * Spacing[1] * Spacing[2]; }
  /// Centre of voxel (i,j,k) in grid coordinates.
  Vec3 Centre(int i, int j, int k) const
  {
    return { i * Spacing[0], j * Spacing[1], k * Spacing[2] };
  }
  Vec3 ToWorld(const Vec3& grid) const;
  Vec3 ToGrid(const Vec3& world) const;
};

/// Material index of a voxel outside the domain Omega (the background label).
constexpr std::int32_t Outside = -1;

struct LabelGrid
{
  GridGeometry Geometry;
  /// Per voxel (i fastest): Outside, or an index into LabelValues.
  std::vector<std::int32_t> Material;
  /// The original label of each material index, sorted ascending.
  std::vector<long long> LabelValues;

  int NumberOfMaterials() const { return static_cast<int>(LabelValues.size()); }
  std::size_t NumberOfDomainVoxels() const;
  /// Builds Material/LabelValues from raw labels of any integer type (Geometry must be set):
  /// background -> Outside, the other labels compacted to 0..L-1 in ascending order.
  template<typename T>
  void SetFromLabels(const T* labels, long long backgroundLabel);
};

template<typename T>
void LabelGrid::SetFromLabels(const T* labels, long long backgroundLabel)
{
  const std::size_t n = Geometry.NumberOfVoxels();
  LabelValues.clear();
  for (std::size_t p = 0; p < n; ++p)
  {
    const long long v = static_cast<long long>(labels[p]);
    if (v != backgroundLabel && (LabelValues.empty() || LabelValues.back() != v))
    {
      LabelValues.push_back(v);
      if (LabelValues.size() > 65536) // amortised: keep the candidate list short
      {
        std::sort(LabelValues.begin(), LabelValues.end());
        LabelValues.erase(std::unique(LabelValues.begin(), LabelValues.end()), LabelValues.end());
      }
    }
  }
  std::sort(LabelValues.begin(), LabelValues.end());
  LabelValues.erase(std::unique(LabelValues.begin(), LabelValues.end()), LabelValues.end());
  Material.resize(n);
  long long lastValue = backgroundLabel;
  std::int32_t lastIndex = Outside;
  for (std::size_t p = 0; p < n; ++p)
  {
    const long long v = static_cast<long long>(labels[p]);
    if (v != lastValue)
    {
      lastValue = v;
      lastIndex =
        v == backgroundLabel
          ? Outside
          : static_cast<std::int32_t>(
              std::lower_bound(LabelValues.begin(), LabelValues.end(), v) - LabelValues.begin());
    }
    Material[p] = lastIndex;
  }
}
} // namespace voxeltet
