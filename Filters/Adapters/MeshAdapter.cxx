#include "Adapters/MeshAdapter.h"

#include "Adapters/ImageAdapter.h"
#include "Common/ArrayNames.h"
#include "Common/TetQuality.h"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDataArray.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkFloatArray.h>
#include <vtkIdTypeArray.h>
#include <vtkIntArray.h>
#include <vtkLongLongArray.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace voxeltet
{
namespace
{
/// The label value of every tet, written through the array's own type (int when every label
/// fits, else 64-bit): exact, never through double.
template<typename ArrayT>
vtkSmartPointer<vtkDataArray> LabelsOfTets(const TetMesh& mesh,
  const std::vector<long long>& labelValues)
{
  using T = typename ArrayT::ValueType;
  auto material = vtkSmartPointer<ArrayT>::New();
  const vtkIdType nt = static_cast<vtkIdType>(mesh.Tets.size());
  material->SetNumberOfValues(nt);
  for (vtkIdType t = 0; t < nt; ++t)
  {
    const std::int32_t m = mesh.Material.empty() ? 0 : mesh.Material[t];
    material->SetValue(t, static_cast<T>(labelValues.empty() ? m : labelValues[m]));
  }
  return material;
}

vtkSmartPointer<vtkDataArray> MaterialArray(const TetMesh& mesh,
  const std::vector<long long>& labelValues)
{
  const bool fitsInt = std::all_of(labelValues.begin(),
    labelValues.end(),
    [](long long v)
    { return v >= std::numeric_limits<int>::min() && v <= std::numeric_limits<int>::max(); });
  vtkSmartPointer<vtkDataArray> material = fitsInt
                                             ? LabelsOfTets<vtkIntArray>(mesh, labelValues)
                                             : LabelsOfTets<vtkLongLongArray>(mesh, labelValues);
  material->SetName(ArrayNames::MaterialId);
  return material;
}
/// Q1..Q4 of every tet as one 4-component float array (TetQuality.h's measures).
vtkSmartPointer<vtkFloatArray> QualityArray(const TetMesh& mesh)
{
  auto quality = vtkSmartPointer<vtkFloatArray>::New();
  quality->SetName(ArrayNames::TetQuality);
  quality->SetNumberOfComponents(4);
  const char* names[4] = { "MinDihedral", "MaxDihedral", "RadiusRatio", "MeanRatio" };
  for (int c = 0; c < 4; ++c)
  {
    quality->SetComponentName(c, names[c]);
  }
  const vtkIdType nt = static_cast<vtkIdType>(mesh.Tets.size());
  quality->SetNumberOfTuples(nt);
  for (vtkIdType t = 0; t < nt; ++t)
  {
    const auto& tet = mesh.Tets[t];
    const TetQualities q = ComputeQualities(
      mesh.Points[tet[0]], mesh.Points[tet[1]], mesh.Points[tet[2]], mesh.Points[tet[3]]);
    const float values[4] = { static_cast<float>(q.MinDihedral),
      static_cast<float>(q.MaxDihedral),
      static_cast<float>(q.RadiusRatio),
      static_cast<float>(q.MeanRatio) };
    quality->SetTypedTuple(t, values);
  }
  return quality;
}
} // namespace

void ToUnstructuredGrid(const TetMesh& mesh,
  const std::vector<long long>& labelValues,
  vtkUnstructuredGrid* grid)
{
  grid->Initialize();
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(mesh.Points.size()));
  for (std::size_t i = 0; i < mesh.Points.size(); ++i)
  {
    points->SetPoint(static_cast<vtkIdType>(i), mesh.Points[i].data());
  }
  grid->SetPoints(points);

  const vtkIdType nt = static_cast<vtkIdType>(mesh.Tets.size());
  vtkNew<vtkIdTypeArray> offsets, connectivity;
  offsets->SetNumberOfValues(nt + 1);
  connectivity->SetNumberOfValues(4 * nt);
  for (vtkIdType t = 0; t < nt; ++t)
  {
    offsets->SetValue(t, 4 * t);
    for (int v = 0; v < 4; ++v)
    {
      connectivity->SetValue(4 * t + v, mesh.Tets[t][v]);
    }
  }
  offsets->SetValue(nt, 4 * nt);
  vtkNew<vtkCellArray> cells;
  cells->SetData(offsets, connectivity);
  grid->SetCells(VTK_TETRA, cells);

  grid->GetCellData()->AddArray(MaterialArray(mesh, labelValues));
  grid->GetCellData()->AddArray(QualityArray(mesh));
  grid->GetCellData()->SetActiveScalars(ArrayNames::MaterialId);
}

bool FromUnstructuredGrid(vtkUnstructuredGrid* grid,
  TetMesh& mesh,
  std::vector<long long>& labelValues,
  std::string& error)
{
  mesh = TetMesh();
  labelValues.clear();
  const vtkIdType np = grid->GetNumberOfPoints();
  const vtkIdType nc = grid->GetNumberOfCells();
  mesh.Points.resize(static_cast<std::size_t>(np));
  for (vtkIdType i = 0; i < np; ++i)
  {
    grid->GetPoint(i, mesh.Points[i].data());
  }
  vtkDataArray* material = grid->GetCellData()->GetArray(ArrayNames::MaterialId);
  if (material && (material->GetNumberOfComponents() != 1 || material->GetDataType() == VTK_FLOAT ||
                    material->GetDataType() == VTK_DOUBLE))
  {
    error = "MaterialId must be a 1-component integer cell array";
    return false;
  }
  std::vector<long long> raw(static_cast<std::size_t>(nc), 0);
  if (material && !ReadIntegers(material, raw, error))
  {
    return false;
  }
  if (material && raw.size() != static_cast<std::size_t>(nc))
  {
    error = "MaterialId must have one value per cell";
    return false;
  }
  mesh.Tets.resize(static_cast<std::size_t>(nc));
  for (vtkIdType c = 0; c < nc; ++c)
  {
    if (grid->GetCellType(c) != VTK_TETRA)
    {
      error = "cell " + std::to_string(c) + " is not a linear tetrahedron";
      return false;
    }
    vtkIdType npts;
    const vtkIdType* pts;
    grid->GetCellPoints(c, npts, pts);
    auto& t = mesh.Tets[c];
    for (int v = 0; v < 4; ++v)
    {
      t[v] = static_cast<int>(pts[v]);
    }
    if (SignedVolume(mesh.Points[t[0]], mesh.Points[t[1]], mesh.Points[t[2]], mesh.Points[t[3]]) <
        0)
    {
      std::swap(t[2], t[3]);
    }
  }
  labelValues = raw;
  std::sort(labelValues.begin(), labelValues.end());
  labelValues.erase(std::unique(labelValues.begin(), labelValues.end()), labelValues.end());
  mesh.Material.resize(static_cast<std::size_t>(nc));
  for (vtkIdType c = 0; c < nc; ++c)
  {
    mesh.Material[c] = static_cast<std::int32_t>(
      std::lower_bound(labelValues.begin(), labelValues.end(), raw[c]) - labelValues.begin());
  }
  return true;
}

namespace
{
const char* const AgreementFigures[3] = { ArrayNames::Misclassification,
  ArrayNames::BackgroundFraction,
  ArrayNames::MedianVolumeError };
const char* const AgreementPerLabel[4] = { ArrayNames::LabelVoxelVolume,
  ArrayNames::LabelMeshVolume,
  ArrayNames::LabelVolumeError,
  ArrayNames::LabelVoxelsRight };
} // namespace

void WriteLabelAgreement(const MeshLabelAgreement& a,
  const std::vector<long long>& gridLabels,
  vtkFieldData* field)
{
  RemoveLabelAgreement(field);
  const double figures[3] = { a.Misclassification, a.BackgroundFraction, a.MedianVolumeError };
  for (int i = 0; i < 3; ++i)
  {
    vtkNew<vtkDoubleArray> array;
    array->SetName(AgreementFigures[i]);
    array->InsertNextValue(figures[i]);
    field->AddArray(array);
  }
  const vtkIdType n = static_cast<vtkIdType>(a.Labels.size());
  vtkNew<vtkLongLongArray> value;
  value->SetName(ArrayNames::LabelValue);
  value->SetNumberOfValues(n);
  vtkNew<vtkDoubleArray> perLabel[4];
  for (int i = 0; i < 4; ++i)
  {
    perLabel[i]->SetName(AgreementPerLabel[i]);
    perLabel[i]->SetNumberOfValues(n);
  }
  for (vtkIdType m = 0; m < n; ++m)
  {
    const LabelAgreement& l = a.Labels[static_cast<std::size_t>(m)];
    value->SetValue(m, gridLabels[static_cast<std::size_t>(m)]);
    perLabel[0]->SetValue(m, l.VoxelVolume);
    perLabel[1]->SetValue(m, l.MeshVolume);
    perLabel[2]->SetValue(m, l.VolumeError);
    perLabel[3]->SetValue(m, l.Voxels > 0 ? static_cast<double>(l.VoxelsRight) / l.Voxels : 0.0);
  }
  field->AddArray(value);
  for (auto& array : perLabel)
  {
    field->AddArray(array);
  }
  const std::pair<const char*, std::size_t> counts[2] = { { ArrayNames::ForegroundVoxels,
                                                            a.ForegroundVoxels },
    { ArrayNames::UncoveredVoxels, a.UncoveredVoxels } };
  for (const auto& [name, count] : counts)
  {
    vtkNew<vtkLongLongArray> array;
    array->SetName(name);
    array->InsertNextValue(static_cast<long long>(count));
    field->AddArray(array);
  }
  vtkNew<vtkLongLongArray> voxels;
  voxels->SetName(ArrayNames::LabelVoxels);
  voxels->SetNumberOfValues(n);
  for (vtkIdType m = 0; m < n; ++m)
  {
    voxels->SetValue(m, static_cast<long long>(a.Labels[static_cast<std::size_t>(m)].Voxels));
  }
  field->AddArray(voxels);
}

bool ReadLabelAgreement(vtkFieldData* field,
  MeshLabelAgreement& a,
  std::vector<long long>& gridLabels)
{
  double figures[3];
  for (int i = 0; i < 3; ++i)
  {
    vtkDataArray* array = field->GetArray(AgreementFigures[i]);
    if (!array || array->GetNumberOfTuples() != 1)
    {
      return false;
    }
    figures[i] = array->GetTuple1(0);
  }
  auto* foreground = vtkLongLongArray::SafeDownCast(field->GetArray(ArrayNames::ForegroundVoxels));
  auto* uncovered = vtkLongLongArray::SafeDownCast(field->GetArray(ArrayNames::UncoveredVoxels));
  auto* value = vtkLongLongArray::SafeDownCast(field->GetArray(ArrayNames::LabelValue));
  auto* voxels = vtkLongLongArray::SafeDownCast(field->GetArray(ArrayNames::LabelVoxels));
  if (!foreground || !uncovered || !value || !voxels || foreground->GetNumberOfValues() != 1 ||
      uncovered->GetNumberOfValues() != 1 ||
      voxels->GetNumberOfValues() != value->GetNumberOfValues())
  {
    return false;
  }
  const vtkIdType n = value->GetNumberOfValues();
  vtkDataArray* perLabel[4];
  for (int i = 0; i < 4; ++i)
  {
    perLabel[i] = field->GetArray(AgreementPerLabel[i]);
    if (!perLabel[i] || perLabel[i]->GetNumberOfTuples() != n)
    {
      return false;
    }
  }
  a = MeshLabelAgreement();
  a.Misclassification = figures[0];
  a.BackgroundFraction = figures[1];
  a.MedianVolumeError = figures[2];
  a.ForegroundVoxels = static_cast<std::size_t>(foreground->GetValue(0));
  a.UncoveredVoxels = static_cast<std::size_t>(uncovered->GetValue(0));
  a.Labels.resize(static_cast<std::size_t>(n));
  gridLabels.resize(static_cast<std::size_t>(n));
  for (vtkIdType m = 0; m < n; ++m)
  {
    LabelAgreement& l = a.Labels[static_cast<std::size_t>(m)];
    gridLabels[static_cast<std::size_t>(m)] = value->GetValue(m);
    l.Voxels = static_cast<std::size_t>(voxels->GetValue(m));
    l.VoxelVolume = perLabel[0]->GetTuple1(m);
    l.MeshVolume = perLabel[1]->GetTuple1(m);
    l.VolumeError = perLabel[2]->GetTuple1(m);
    l.VoxelsRight = static_cast<std::size_t>(std::llround(perLabel[3]->GetTuple1(m) * l.Voxels));
  }
  return true;
}

void RemoveLabelAgreement(vtkFieldData* field)
{
  for (const char* name : AgreementFigures)
  {
    field->RemoveArray(name);
  }
  field->RemoveArray(ArrayNames::LabelValue);
  for (const char* name : AgreementPerLabel)
  {
    field->RemoveArray(name);
  }
  for (const char* name :
    { ArrayNames::ForegroundVoxels, ArrayNames::UncoveredVoxels, ArrayNames::LabelVoxels })
  {
    field->RemoveArray(name);
  }
}
} // namespace voxeltet
