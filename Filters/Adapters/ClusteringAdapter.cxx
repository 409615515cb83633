#include "Adapters/ClusteringAdapter.h"

#include "Adapters/HeldVectors.h"
#include "Adapters/ImageAdapter.h"
#include "Common/ArrayNames.h"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDataObject.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkImageData.h>
#include <vtkIntArray.h>
#include <vtkLongLongArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkStringArray.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <array>

namespace voxeltet
{
namespace
{
vtkDataSetAttributes* Attributes(vtkImageData* image, int association)
{
  if (association == vtkDataObject::FIELD_ASSOCIATION_CELLS)
  {
    return image->GetCellData();
  }
  return image->GetPointData();
}

// The per-site arrays, shared by the image's field data and the sites' point data.
struct SiteArrays
{
  vtkNew<vtkDoubleArray> Position;
  vtkNew<vtkUnsignedCharArray> Class;
  vtkNew<vtkLongLongArray> Labels;
  vtkNew<vtkDoubleArray> Energy;

  SiteArrays(const ClusteringResult& result, const LabelGrid& grid, long long background)
  {
    const vtkIdType n = static_cast<vtkIdType>(result.Sites.size());
    Position->SetName(ArrayNames::SitePosition);
    Position->SetNumberOfComponents(3);
    Position->SetNumberOfTuples(n);
    Class->SetName(ArrayNames::SiteClass);
    Class->SetNumberOfTuples(n);
    // The label set around the site; unused slots repeat the last label (a set, read distinct).
    Labels->SetName(ArrayNames::SiteLabels);
    Labels->SetNumberOfComponents(4);
    Labels->SetNumberOfTuples(n);
    Energy->SetName(ArrayNames::SiteEnergy);
    Energy->SetNumberOfTuples(n);
    for (vtkIdType i = 0; i < n; ++i)
    {
      const ClusterSite& s = result.Sites[i];
      Position->SetTypedTuple(i, s.Position.data());
      Class->SetValue(i, static_cast<unsigned char>(s.Class));
      long long last = background;
      for (int c = 0; c < 4; ++c)
      {
        const std::int32_t m = s.Materials[c];
        if (m >= 0)
        {
          last = grid.LabelValues[m];
        }
        else if (m == Outside)
        {
          last = background;
        }
        Labels->SetTypedComponent(i, c, last);
      }
      Energy->SetValue(i, s.Energy);
    }
  }
};
} // namespace

void WriteClustering(ClusteringResult& result,
  const LabelGrid& grid,
  int association,
  const std::string& labelArrayName,
  long long backgroundLabel,
  vtkImageData* image,
  vtkPolyData* sites)
{
  // The result's vectors behind the arrays (a cropped grid's put back into the whole image,
  // outside the domain: -1 and 0), so that the dual may take ClusterId back (ReadClustering).
  vtkDataSetAttributes* attributes = Attributes(image, association);
  AddHeldArray<vtkIntArray>(
    attributes, ArrayNames::ClusterId, result.ClusterId, grid.Crop, std::int32_t{ -1 });
  AddHeldArray<vtkUnsignedCharArray>(
    attributes, ArrayNames::VoxelClass, result.VoxelClass, grid.Crop, std::uint8_t{ 0 });

  SiteArrays arrays(result, grid, backgroundLabel);
  vtkNew<vtkFieldData> field;
  field->AddArray(arrays.Position);
  field->AddArray(arrays.Class);
  field->AddArray(arrays.Labels);
  field->AddArray(arrays.Energy);
  vtkNew<vtkStringArray> name;
  name->SetName(ArrayNames::LabelArrayName);
  name->InsertNextValue(labelArrayName);
  field->AddArray(name);
  vtkNew<vtkLongLongArray> background;
  background->SetName(ArrayNames::BackgroundLabel);
  background->InsertNextValue(backgroundLabel);
  field->AddArray(background);
  image->SetFieldData(field);

  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetData(arrays.Position);
  vtkNew<vtkCellArray> verts;
  for (vtkIdType i = 0; i < points->GetNumberOfPoints(); ++i)
  {
    verts->InsertNextCell(1, &i);
  }
  sites->SetPoints(points);
  sites->SetVerts(verts);
  sites->GetPointData()->AddArray(arrays.Class);
  sites->GetPointData()->AddArray(arrays.Labels);
  sites->GetPointData()->AddArray(arrays.Energy);
  sites->GetPointData()->SetActiveScalars(ArrayNames::SiteClass);
}

namespace
{
/// The label grid of a clustered image: its label array (named in the field data) when it is an
/// integer array of the ClusterId's association; else the domain as the clusters give it (a
/// float image made binary by an iso-value, or labels of another association).
bool ClusteredLabelGrid(vtkImageData* clustered,
  const char* labelName,
  vtkDataArray* ids,
  int association,
  const LabelConversion& conversion,
  LabelGrid& grid,
  std::string& error)
{
  int labelAssociation = association;
  vtkDataArray* labels = FindVoxelArray(clustered, labelName, labelAssociation);
  if (labels && (labels->GetDataType() == VTK_FLOAT || labels->GetDataType() == VTK_DOUBLE))
  {
    labels = nullptr; // made binary by an iso-value: the clusters say where the domain is
  }
  if (labels && labelAssociation == association)
  {
    return ToLabelGrid(clustered, labels, association, conversion, grid, error);
  }
  const GridGeometry full = VoxelGeometry(clustered, association);
  std::vector<unsigned char> inside(static_cast<std::size_t>(ids->GetNumberOfTuples()));
  for (vtkIdType p = 0; p < ids->GetNumberOfTuples(); ++p)
  {
    inside[p] = ids->GetComponent(p, 0) >= 0 ? 1 : 0;
  }
  grid.Geometry = full;
  grid.Crop = GridCrop();
  const VoxelBox box =
    conversion.Crop
      ? DomainBox(
          full.Dims, [&inside](std::size_t p) { return inside[p] != 0; }, CropMargin, CropAlignment)
      : VoxelBox();
  if (!box.Empty() && box.NumberOfVoxels() < full.NumberOfVoxels())
  {
    std::vector<unsigned char> part(box.NumberOfVoxels());
    CropVoxels(inside.data(), full.Dims, box, part.data());
    inside.swap(part);
    grid.Geometry = CropGeometry(full, box);
    grid.Crop.FullDims = full.Dims;
    grid.Crop.Box = box;
  }
  grid.SetFromLabels(inside.data(), 0);
  return true;
}

/// The material index of a label value: Outside for the background or a label the grid lacks.
std::int32_t MaterialOf(const LabelGrid& grid, long long background, long long v)
{
  const auto it = std::lower_bound(grid.LabelValues.begin(), grid.LabelValues.end(), v);
  return v == background ? Outside
         : (it != grid.LabelValues.end() && *it == v)
           ? static_cast<std::int32_t>(it - grid.LabelValues.begin())
           : Outside;
}

/// The sites: position, class and the set of materials around each (from the 4 label values
/// of SiteLabels, read exactly through the array's own type).
bool ReadSites(vtkImageData* clustered,
  vtkPolyData* sites,
  const LabelGrid& grid,
  long long background,
  std::vector<ClusterSite>& siteList,
  std::string& error)
{
  vtkFieldData* field = clustered->GetFieldData();
  vtkFieldData* siteData = sites ? static_cast<vtkFieldData*>(sites->GetPointData()) : field;
  vtkDataArray* position = sites ? sites->GetPoints() ? sites->GetPoints()->GetData() : nullptr
                                 : field->GetArray(ArrayNames::SitePosition);
  vtkDataArray* siteClass = siteData->GetArray(ArrayNames::SiteClass);
  vtkDataArray* siteLabels = siteData->GetArray(ArrayNames::SiteLabels);
  std::vector<long long> labelValues;
  if (!position || !siteClass || !siteLabels || siteLabels->GetNumberOfComponents() != 4 ||
      position->GetNumberOfTuples() != siteClass->GetNumberOfTuples() ||
      siteLabels->GetNumberOfTuples() != position->GetNumberOfTuples())
  {
    error = "the clustering's sites are missing (SitePosition, SiteClass, SiteLabels)";
    return false;
  }
  if (!ReadIntegers(siteLabels, labelValues, error))
  {
    return false;
  }
  const vtkIdType n = position->GetNumberOfTuples();
  siteList.assign(static_cast<std::size_t>(n), ClusterSite());
  for (vtkIdType i = 0; i < n; ++i)
  {
    ClusterSite& s = siteList[i];
    position->GetTuple(i, s.Position.data());
    s.Class = static_cast<VertexClass>(std::clamp(static_cast<int>(siteClass->GetTuple1(i)), 0, 3));
    std::vector<std::int32_t> materials;
    for (int c = 0; c < 4; ++c)
    {
      const std::int32_t m = MaterialOf(grid, background, labelValues[4 * i + c]);
      if (std::find(materials.begin(), materials.end(), m) == materials.end())
      {
        materials.push_back(m);
      }
    }
    std::sort(materials.begin(), materials.end());
    for (std::size_t c = 0; c < materials.size(); ++c)
    {
      s.Materials[c] = materials[c];
    }
  }
  return true;
}
/// The ids of the grid's voxels (of its box only when cropped: no full-size copy), straight from
/// the array's memory when it is the clustering's own int array; with consume, that array's
/// vector itself when it can be taken (HeldVectors::Take), cropped in place.
void ReadClusterIds(vtkDataArray* ids,
  const LabelGrid& grid,
  bool consume,
  std::vector<std::int32_t>& clusterId)
{
  const bool crop = grid.Crop.IsCrop();
  if (consume && HeldVectors::Take(ids, clusterId))
  {
    if (crop) // a crop's voxel p is at or after p in the image: the reads stay ahead
    {
      CropVoxels(clusterId.data(), grid.Crop.FullDims, grid.Crop.Box, clusterId.data());
      clusterId.resize(grid.Geometry.NumberOfVoxels());
      clusterId.shrink_to_fit();
    }
    return;
  }
  clusterId.resize(grid.Geometry.NumberOfVoxels());
  auto* typed = vtkIntArray::SafeDownCast(ids);
  if (typed && typed->GetNumberOfComponents() == 1)
  {
    const int* all = typed->GetPointer(0);
    if (crop)
    {
      CropVoxels(all, grid.Crop.FullDims, grid.Crop.Box, clusterId.data());
    }
    else
    {
      std::copy(all, all + clusterId.size(), clusterId.begin());
    }
    return;
  }
  const std::array<int, 3>& dims = crop ? grid.Crop.FullDims : grid.Geometry.Dims;
  const VoxelBox box = crop ? grid.Crop.Box : VoxelBox{ { 0, 0, 0 }, dims };
  std::size_t out = 0;
  for (int k = box.Lower[2]; k < box.Upper[2]; ++k)
    for (int j = box.Lower[1]; j < box.Upper[1]; ++j)
      for (int i = box.Lower[0]; i < box.Upper[0]; ++i)
      {
        const vtkIdType p =
          i + static_cast<vtkIdType>(dims[0]) * (j + static_cast<vtkIdType>(dims[1]) * k);
        clusterId[out++] = static_cast<std::int32_t>(ids->GetComponent(p, 0));
      }
}
} // namespace

bool ReadClustering(vtkImageData* clustered,
  vtkPolyData* sites,
  LabelGrid& grid,
  std::vector<std::int32_t>& clusterId,
  std::vector<ClusterSite>& siteList,
  std::string& error,
  bool crop,
  bool consume)
{
  vtkFieldData* field = clustered->GetFieldData();
  auto* name = vtkStringArray::SafeDownCast(field->GetAbstractArray(ArrayNames::LabelArrayName));
  auto* background =
    vtkLongLongArray::SafeDownCast(field->GetAbstractArray(ArrayNames::BackgroundLabel));
  int association = vtkDataObject::FIELD_ASSOCIATION_POINTS;
  vtkDataArray* ids = FindVoxelArray(clustered, ArrayNames::ClusterId, association);
  if (!name || name->GetNumberOfValues() != 1 || !background || !ids)
  {
    error = "the input is not a clustered image: it needs the ClusterId array and the site field "
            "data written by vtkDiscreteCVDClustering";
    return false;
  }
  LabelConversion conversion;
  conversion.BackgroundLabel = background->GetValue(0);
  conversion.Crop = crop;
  if (!ClusteredLabelGrid(
        clustered, name->GetValue(0).c_str(), ids, association, conversion, grid, error))
  {
    return false;
  }
  if (static_cast<std::size_t>(ids->GetNumberOfTuples()) !=
      (grid.Crop.IsCrop() ? grid.Crop.FullNumberOfVoxels() : grid.Geometry.NumberOfVoxels()))
  {
    error = "the ClusterId array does not have one value per voxel";
    return false;
  }
  ReadClusterIds(ids, grid, consume, clusterId);
  return ReadSites(clustered, sites, grid, conversion.BackgroundLabel, siteList, error);
}
} // namespace voxeltet
