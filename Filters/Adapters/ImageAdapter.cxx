#include "Adapters/ImageAdapter.h"

#include "Adapters/HeldVectors.h"

#include <vtkArrayDispatch.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkDataArrayRange.h>
#include <vtkDataObject.h>
#include <vtkImageData.h>
#include <vtkMatrix3x3.h>
#include <vtkPointData.h>
#include <vtkType.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <type_traits>

namespace voxeltet
{
namespace
{
/// True when every value of an integer type converts to long long exactly (only unsigned 64-bit
/// values above 2^63 - 1 do not).
template<typename T>
bool FitsLongLong(const T* values, std::size_t n)
{
  if constexpr (std::is_unsigned_v<T> && sizeof(T) >= sizeof(long long))
  {
    constexpr T largest = static_cast<T>(std::numeric_limits<long long>::max());
    return std::all_of(values, values + n, [](T v) { return v <= largest; });
  }
  else
  {
    (void)values;
    (void)n;
    return true;
  }
}

constexpr const char* TooLargeLabel = "a label is above 2^63 - 1 (labels are signed 64-bit)";

/// vtkArrayDispatch worker: copies the values of an integer array of any storage.
struct CopyIntegers
{
  std::vector<long long>* Values = nullptr;
  bool Fits = true;
  template<typename ArrayT>
  void operator()(ArrayT* array)
  {
    using T = vtk::GetAPIType<ArrayT>;
    const auto range = vtk::DataArrayValueRange(array);
    this->Values->resize(static_cast<std::size_t>(range.size()));
    for (vtkIdType i = 0; i < range.size(); ++i)
    {
      const T v = range[i];
      if constexpr (std::is_unsigned_v<T> && sizeof(T) >= sizeof(long long))
      {
        this->Fits = this->Fits && v <= static_cast<T>(std::numeric_limits<long long>::max());
      }
      (*this->Values)[static_cast<std::size_t>(i)] = static_cast<long long>(v);
    }
  }
};
// grid.Material from the labels of the whole image (full geometry), of the domain's box only
// when cropping. `inside`: the domain test of a voxel of the whole image.
template<typename T, typename Inside>
void ConvertLabels(const T* labels,
  long long background,
  bool crop,
  Inside inside,
  const GridGeometry& full,
  LabelGrid& grid)
{
  grid.Crop = GridCrop();
  grid.Geometry = full;
  if (crop)
  {
    const VoxelBox box = DomainBox(full.Dims, inside, CropMargin, CropAlignment);
    if (!box.Empty() && box.NumberOfVoxels() < full.NumberOfVoxels())
    {
      std::vector<T> part(box.NumberOfVoxels());
      CropVoxels(labels, full.Dims, box, part.data());
      grid.Geometry = CropGeometry(full, box);
      grid.Crop.FullDims = full.Dims;
      grid.Crop.Box = box;
      grid.SetFromLabels(part.data(), background);
      return;
    }
  }
  grid.SetFromLabels(labels, background);
}

template<typename T>
void ConvertTyped(const T* labels,
  const LabelConversion& conversion,
  const GridGeometry& full,
  LabelGrid& grid)
{
  const long long background = conversion.BackgroundLabel;
  ConvertLabels(
    labels,
    background,
    conversion.Crop,
    [labels, background](std::size_t p) { return static_cast<long long>(labels[p]) != background; },
    full,
    grid);
}

/// ConvertTyped, or false for a label that long long cannot hold.
template<typename T>
bool ConvertChecked(const T* labels,
  const LabelConversion& conversion,
  const GridGeometry& full,
  const char* name,
  LabelGrid& grid,
  std::string& error)
{
  if (!FitsLongLong(labels, full.NumberOfVoxels()))
  {
    error = std::string("label array '") + (name ? name : "") + "': " + TooLargeLabel;
    return false;
  }
  ConvertTyped(labels, conversion, full, grid);
  return true;
}
} // namespace

bool ReadIntegers(vtkDataArray* array, std::vector<long long>& values, std::string& error)
{
  CopyIntegers copy;
  copy.Values = &values;
  if (!vtkArrayDispatch::DispatchByValueType<vtkArrayDispatch::Integrals>::Execute(array, copy))
  {
    error = std::string("array '") + (array->GetName() ? array->GetName() : "") +
            "' is not an integer array";
    return false;
  }
  if (!copy.Fits)
  {
    error =
      std::string("array '") + (array->GetName() ? array->GetName() : "") + "': " + TooLargeLabel;
    return false;
  }
  return true;
}

GridGeometry VoxelGeometry(vtkImageData* image, int association)
{
  GridGeometry g;
  int dims[3];
  image->GetDimensions(dims);
  double spacing[3], origin[3];
  image->GetSpacing(spacing);
  image->GetOrigin(origin);
  const bool cells = association == vtkDataObject::FIELD_ASSOCIATION_CELLS;
  vtkMatrix3x3* d = image->GetDirectionMatrix();
  for (int r = 0; r < 3; ++r)
  {
    for (int c = 0; c < 3; ++c)
    {
      g.Direction[3 * r + c] = d->GetElement(r, c);
    }
  }
  for (int a = 0; a < 3; ++a)
  {
    g.Dims[a] = cells ? std::max(1, dims[a] - 1) : dims[a];
    g.Spacing[a] = std::abs(spacing[a]);
  }
  g.Origin = { origin[0], origin[1], origin[2] };
  // The first voxel is the point at the extent's lower corner (the origin is that of index 0:
  // an extract of an image keeps its origin), cell centres half a voxel further inside.
  int extent[6];
  image->GetExtent(extent);
  Vec3 first;
  for (int a = 0; a < 3; ++a)
  {
    first[a] = extent[2 * a] * spacing[a] + (cells && dims[a] > 1 ? 0.5 * spacing[a] : 0.0);
  }
  if (first[0] != 0 || first[1] != 0 || first[2] != 0)
  {
    g.Origin = g.ToWorld(first);
  }
  return g;
}

bool ToLabelGrid(vtkImageData* image,
  vtkDataArray* labels,
  int association,
  const LabelConversion& conversion,
  LabelGrid& grid,
  std::string& error)
{
  if (!labels)
  {
    error = "no label array: select an integer point or cell array of the image";
    return false;
  }
  if (labels->GetNumberOfComponents() != 1)
  {
    error = std::string("label array '") + (labels->GetName() ? labels->GetName() : "") + "' has " +
            std::to_string(labels->GetNumberOfComponents()) + " components, not 1";
    return false;
  }
  const GridGeometry full = VoxelGeometry(image, association);
  grid.Geometry = full;
  for (double s : grid.Geometry.Spacing)
  {
    if (!(s > 0) || !std::isfinite(s))
    {
      error = "image spacing must be positive and finite";
      return false;
    }
  }
  if (static_cast<vtkIdType>(grid.Geometry.NumberOfVoxels()) != labels->GetNumberOfTuples())
  {
    error = "label array size does not match the image dimensions";
    return false;
  }
  const int type = labels->GetDataType();
  const bool isFloat = type == VTK_FLOAT || type == VTK_DOUBLE;
  if (isFloat && !conversion.UseIsoValue)
  {
    error =
      std::string("label array '") + (labels->GetName() ? labels->GetName() : "") +
      "' is floating point: give an iso-value (UseIsoValue) to make it binary, or an integer array";
    return false;
  }
  if (conversion.UseIsoValue)
  {
    const vtkIdType n = labels->GetNumberOfTuples();
    std::vector<unsigned char> binary(static_cast<std::size_t>(n));
    for (vtkIdType p = 0; p < n; ++p)
    {
      binary[p] = labels->GetComponent(p, 0) >= conversion.IsoValue ? 1 : 0;
    }
    ConvertLabels(
      binary.data(),
      0,
      conversion.Crop,
      [&binary](std::size_t p) { return binary[p] != 0; },
      full,
      grid);
    return true;
  }
  // Through the array's own type: every label exactly (a 64-bit label above 2^53 too).
  switch (type)
  {
    vtkTemplateMacro(return ConvertChecked(static_cast<const VTK_TT*>(labels->GetVoidPointer(0)),
      conversion,
      full,
      labels->GetName(),
      grid,
      error));
    default:
      error = "label array has an unsupported data type";
      return false;
  }
  return true;
}

namespace
{
/// The image voxel of the grid's voxel p (the same unless the grid is a crop).
vtkIdType ImageVoxel(const LabelGrid& grid, std::size_t p)
{
  if (!grid.Crop.IsCrop())
  {
    return static_cast<vtkIdType>(p);
  }
  const auto& box = grid.Crop.Box;
  const auto& fullDims = grid.Crop.FullDims;
  int i, j, k;
  grid.Geometry.IJK(p, i, j, k);
  return ((static_cast<vtkIdType>(k) + box.Lower[2]) * fullDims[1] + j + box.Lower[1]) *
           fullDims[0] +
         i + box.Lower[0];
}

bool DensityError(const std::string& name, vtkIdType at, double v, std::string& error)
{
  std::ostringstream s;
  s << "density array '" << name << "' has an invalid value " << v << " at voxel " << at
    << " (densities must be finite and >= 0)";
  error = s.str();
  return false;
}
} // namespace

bool ToDensity(vtkDataArray* density,
  const LabelGrid& grid,
  std::vector<float>& out,
  std::string& error)
{
  bool taken = false;
  return TakeOrCopyDensity(density, grid, false, out, taken, error);
}

bool TakeOrCopyDensity(vtkDataArray* density,
  const LabelGrid& grid,
  bool consume,
  std::vector<float>& out,
  bool& taken,
  std::string& error)
{
  taken = false;
  const std::string name = density->GetName() ? density->GetName() : "";
  const std::size_t imageVoxels =
    grid.Crop.IsCrop() ? grid.Crop.FullNumberOfVoxels() : grid.Geometry.NumberOfVoxels();
  if (density->GetNumberOfComponents() != 1 ||
      static_cast<std::size_t>(density->GetNumberOfTuples()) != imageVoxels)
  {
    error = "density array '" + name + "' must have 1 component per voxel";
    return false;
  }
  const std::size_t numberOfVoxels = grid.Geometry.NumberOfVoxels();
  if (consume && HeldVectors::Take(density, out))
  {
    // In place: a crop's voxel p is at or after p in the image (the reads stay ahead).
    taken = true;
    if (grid.Crop.IsCrop())
    {
      CropVoxels(out.data(), grid.Crop.FullDims, grid.Crop.Box, out.data());
      out.resize(numberOfVoxels);
      // The image's storage is released for the crop's (aal: 28.4 -> 21.4 MB through the
      // clustering), before the clustering makes its own arrays.
      out.shrink_to_fit();
    }
    for (std::size_t p = 0; p < numberOfVoxels; ++p)
    {
      if (!std::isfinite(out[p]) || out[p] < 0)
      {
        return DensityError(name, ImageVoxel(grid, p), out[p], error);
      }
    }
    return true;
  }
  out.resize(numberOfVoxels);
  for (std::size_t p = 0; p < numberOfVoxels; ++p)
  {
    const vtkIdType at = ImageVoxel(grid, p);
    const double v = density->GetComponent(at, 0);
    if (!std::isfinite(v) || v < 0)
    {
      return DensityError(name, at, v, error);
    }
    out[p] = static_cast<float>(v);
  }
  return true;
}

vtkDataArray* FindVoxelArray(vtkImageData* image, const char* name, int& association)
{
  if (!name || !*name)
  {
    return nullptr;
  }
  if (vtkDataArray* a = image->GetPointData()->GetArray(name))
  {
    association = vtkDataObject::FIELD_ASSOCIATION_POINTS;
    return a;
  }
  if (vtkDataArray* a = image->GetCellData()->GetArray(name))
  {
    association = vtkDataObject::FIELD_ASSOCIATION_CELLS;
    return a;
  }
  return nullptr;
}
} // namespace voxeltet

namespace voxeltet
{
vtkDataArray* DefaultLabelArray(vtkImageData* image, int& association)
{
  if (vtkDataArray* a = image->GetPointData()->GetScalars())
  {
    association = vtkDataObject::FIELD_ASSOCIATION_POINTS;
    return a;
  }
  if (vtkDataArray* a = image->GetCellData()->GetScalars())
  {
    association = vtkDataObject::FIELD_ASSOCIATION_CELLS;
    return a;
  }
  vtkPointData* pd = image->GetPointData();
  for (int i = 0; i < pd->GetNumberOfArrays(); ++i)
  {
    vtkDataArray* a = pd->GetArray(i);
    if (a && a->GetNumberOfComponents() == 1 && a->GetDataType() != VTK_FLOAT &&
        a->GetDataType() != VTK_DOUBLE)
    {
      association = vtkDataObject::FIELD_ASSOCIATION_POINTS;
      return a;
    }
  }
  return nullptr;
}
} // namespace voxeltet
