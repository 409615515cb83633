#include "Adapters/ImageAdapter.h"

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

/// grid.SetFromLabels(values), or false for a label that long long cannot hold.
template<typename T>
bool SetLabels(const T* values,
  std::size_t n,
  long long background,
  const char* name,
  LabelGrid& grid,
  std::string& error)
{
  if (!FitsLongLong(values, n))
  {
    error = std::string("label array '") + (name ? name : "") + "': " + TooLargeLabel;
    return false;
  }
  grid.SetFromLabels(values, background);
  return true;
}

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
  if (cells)
  {
    // Cell centres sit half a voxel inside the point grid, along each image axis.
    Vec3 half;
    for (int a = 0; a < 3; ++a)
    {
      half[a] = dims[a] > 1 ? 0.5 * spacing[a] : 0.0;
    }
    g.Origin = g.ToWorld(half);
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
  grid.Geometry = VoxelGeometry(image, association);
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
    grid.SetFromLabels(binary.data(), 0);
    return true;
  }
  // Through the array's own type: every label exactly (a 64-bit label above 2^53 too).
  const std::size_t n = grid.Geometry.NumberOfVoxels();
  switch (type)
  {
    vtkTemplateMacro(return SetLabels(static_cast<const VTK_TT*>(labels->GetVoidPointer(0)),
      n,
      conversion.BackgroundLabel,
      labels->GetName(),
      grid,
      error));
    default:
      error = "label array has an unsupported data type";
      return false;
  }
  return true;
}

bool ToDensity(vtkDataArray* density,
  std::size_t numberOfVoxels,
  std::vector<float>& out,
  std::string& error)
{
  const std::string name = density->GetName() ? density->GetName() : "";
  if (density->GetNumberOfComponents() != 1 ||
      static_cast<std::size_t>(density->GetNumberOfTuples()) != numberOfVoxels)
  {
    error = "density array '" + name + "' must have 1 component per voxel";
    return false;
  }
  out.resize(numberOfVoxels);
  for (std::size_t p = 0; p < numberOfVoxels; ++p)
  {
    const double v = density->GetComponent(static_cast<vtkIdType>(p), 0);
    if (!std::isfinite(v) || v < 0)
    {
      std::ostringstream s;
      s << "density array '" << name << "' has an invalid value " << v << " at voxel " << p
        << " (densities must be finite and >= 0)";
      error = s.str();
      return false;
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
