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

/// A box of voxels [Lower, Upper) of a grid (per axis, voxel indices).
struct VoxelBox
{
  std::array<int, 3> Lower{ 0, 0, 0 };
  std::array<int, 3> Upper{ 0, 0, 0 };

  std::array<int, 3> Dims() const
  {
    return { Upper[0] - Lower[0], Upper[1] - Lower[1], Upper[2] - Lower[2] };
  }
  bool Empty() const
  {
    return Upper[0] <= Lower[0] || Upper[1] <= Lower[1] || Upper[2] <= Lower[2];
  }
  std::size_t NumberOfVoxels() const
  {
    return Empty() ? 0
                   : static_cast<std::size_t>(Upper[0] - Lower[0]) * (Upper[1] - Lower[1]) *
                       (Upper[2] - Lower[2]);
  }
};

/// Where a grid cut out of a larger image sits in it (Documentation/Algorithm.md section 0,
/// "Crop"): the full image's dimensions and the box of it that the grid holds; the grid's voxel
/// (i,j,k) is the full image's voxel (i,j,k) + Box.Lower. FullDims {0,0,0}: not a crop (the grid
/// is the whole image). A stage that decides something from the image's sides (the clustering's
/// ImageSide labels) must use the full image's sides: a side of the box that is not a side of the
/// image is background (the crop keeps a margin of background voxels around the domain).
struct GridCrop
{
  std::array<int, 3> FullDims{ 0, 0, 0 };
  VoxelBox Box;

  bool IsCrop() const { return FullDims[0] > 0; }
  std::size_t FullNumberOfVoxels() const
  {
    return static_cast<std::size_t>(FullDims[0]) * FullDims[1] * FullDims[2];
  }
};

/// Margin (voxels) of the crop around the domain's bounding box, and the multiple of voxels its
/// lower corner is rounded down to. With 8 voxels of background around the domain every
/// 6-neighbour of a domain voxel is in the crop (a cut side never becomes an ImageSide of the
/// clustering, also on 3 coarse levels, whose voxels are 8 wide), the boundary distances of the
/// domain are exact, and the background's medial axis is kept to 7 voxels out of the domain's
/// box (a boundary point whose nearest medial voxel is a background one further out can get a
/// larger local feature size). The alignment keeps the clustering's 2x2x2 coarse blocks of 3
/// levels where they are in the full image.
constexpr int CropMargin = 8;
constexpr int CropAlignment = 8;

/// The box of the voxels for which inside(p) holds (p: full-image voxel index, i fastest),
/// grown by `margin` voxels per side, its lower corner rounded down to a multiple of `alignment`,
/// clamped to the image. Empty when no voxel is inside.
template<typename Inside>
VoxelBox DomainBox(const std::array<int, 3>& dims, Inside inside, int margin, int alignment);

/// The values of `full` (a per-voxel array of an image of dimensions fullDims) in `box`, i
/// fastest; `out` holds box.NumberOfVoxels() values.
template<typename T, typename U>
void CropVoxels(const T* full, const std::array<int, 3>& fullDims, const VoxelBox& box, U* out);

/// The inverse: writes a per-voxel array of the crop into the full image's array `full`
/// (crop.FullNumberOfVoxels() values), `fill` outside the box.
template<typename T, typename U>
void UncropVoxels(const T* cropped, const GridCrop& crop, U fill, U* full);

struct LabelGrid
{
  GridGeometry Geometry;
  /// Not a crop (default), or where this grid sits in the image it was cut from.
  GridCrop Crop;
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

/// Per material index of grid (0 .. NumberOfMaterials - 1): the volume of its voxels.
std::vector<double> MaterialVoxelVolumes(const LabelGrid& grid);

/// The grid's geometry for the box `box` of an image of geometry `full`: the box's dimensions and
/// the world position of its first voxel; direction and spacing unchanged.
GridGeometry CropGeometry(const GridGeometry& full, const VoxelBox& box);

template<typename Inside>
VoxelBox DomainBox(const std::array<int, 3>& dims, Inside inside, int margin, int alignment)
{
  VoxelBox box;
  box.Lower = dims;
  box.Upper = { 0, 0, 0 };
  std::size_t p = 0;
  for (int k = 0; k < dims[2]; ++k)
  {
    for (int j = 0; j < dims[1]; ++j)
    {
      int first = -1, last = -1;
      for (int i = 0; i < dims[0]; ++i, ++p)
      {
        if (inside(p))
        {
          first = first < 0 ? i : first;
          last = i;
        }
      }
      if (first >= 0)
      {
        box.Lower = {
          std::min(box.Lower[0], first), std::min(box.Lower[1], j), std::min(box.Lower[2], k)
        };
        box.Upper = { std::max(box.Upper[0], last + 1),
          std::max(box.Upper[1], j + 1),
          std::max(box.Upper[2], k + 1) };
      }
    }
  }
  if (box.Empty())
  {
    return VoxelBox();
  }
  for (int a = 0; a < 3; ++a)
  {
    const int lower = std::max(0, box.Lower[a] - margin);
    box.Lower[a] = alignment > 1 ? lower - lower % alignment : lower;
    box.Upper[a] = std::min(dims[a], box.Upper[a] + margin);
  }
  return box;
}

template<typename T, typename U>
void CropVoxels(const T* full, const std::array<int, 3>& fullDims, const VoxelBox& box, U* out)
{
  const std::size_t nx = static_cast<std::size_t>(fullDims[0]);
  const std::size_t nxy = nx * fullDims[1];
  for (int k = box.Lower[2]; k < box.Upper[2]; ++k)
  {
    for (int j = box.Lower[1]; j < box.Upper[1]; ++j)
    {
      const T* row = full + k * nxy + j * nx;
      for (int i = box.Lower[0]; i < box.Upper[0]; ++i)
      {
        *out++ = static_cast<U>(row[i]);
      }
    }
  }
}

template<typename T, typename U>
void UncropVoxels(const T* cropped, const GridCrop& crop, U fill, U* full)
{
  const auto& d = crop.FullDims;
  const VoxelBox& box = crop.Box;
  std::size_t p = 0;
  for (int k = 0; k < d[2]; ++k)
  {
    for (int j = 0; j < d[1]; ++j)
    {
      const bool row =
        k >= box.Lower[2] && k < box.Upper[2] && j >= box.Lower[1] && j < box.Upper[1];
      for (int i = 0; i < d[0]; ++i, ++p)
      {
        full[p] = row && i >= box.Lower[0] && i < box.Upper[0] ? static_cast<U>(*cropped++) : fill;
      }
    }
  }
}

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
