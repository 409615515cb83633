#include "vtkTetFlipOptimizer.h"

#include "Adapters/ImageAdapter.h"
#include "Adapters/MeshAdapter.h"
#include "Adapters/ProgressAdapter.h"
#include "Common/ArrayNames.h"
#include "Flips/FlipOptimizer.h"
#include "Surface/GreyIsoSurface.h"

#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkDataObject.h>
#include <vtkDataSetAttributes.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkIdTypeArray.h>
#include <vtkImageData.h>
#include <vtkInformation.h>
#include <vtkInformationVector.h>
#include <vtkNew.h>
#include <vtkObjectFactory.h>
#include <vtkPointData.h>
#include <vtkSmartPointer.h>
#include <vtkStringArray.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

vtkStandardNewMacro(vtkTetFlipOptimizer);

namespace
{
/// The VertexClass point array as bytes (0..3); false with a message when unusable.
bool ReadVertexClasses(vtkUnstructuredGrid* input,
  std::vector<std::uint8_t>& classes,
  bool& present,
  std::string& error)
{
  vtkDataArray* array = input->GetPointData()->GetArray(voxeltet::ArrayNames::VertexClass);
  present = array != nullptr;
  if (!array)
  {
    return true;
  }
  if (array->GetNumberOfComponents() != 1 ||
      array->GetNumberOfTuples() != input->GetNumberOfPoints())
  {
    error = "VertexClass must be a 1-component point array";
    return false;
  }
  classes.resize(static_cast<std::size_t>(array->GetNumberOfTuples()));
  for (vtkIdType i = 0; i < array->GetNumberOfTuples(); ++i)
  {
    classes[i] = static_cast<std::uint8_t>(std::clamp(array->GetComponent(i, 0), 0.0, 3.0));
  }
  return true;
}

/// The image labels with the mesh's material indices, in place (labels the mesh lacks count as
/// outside), when they differ from the image's own; true when they did.
bool ToMeshMaterials(voxeltet::LabelGrid& grid, const std::vector<long long>& meshLabels)
{
  if (grid.LabelValues == meshLabels)
  {
    return false;
  }
  std::vector<std::int32_t> toMesh(grid.LabelValues.size(), voxeltet::Outside);
  for (std::size_t i = 0; i < grid.LabelValues.size(); ++i)
  {
    const auto it = std::lower_bound(meshLabels.begin(), meshLabels.end(), grid.LabelValues[i]);
    if (it != meshLabels.end() && *it == grid.LabelValues[i])
    {
      toMesh[i] = static_cast<std::int32_t>(it - meshLabels.begin());
    }
  }
  for (auto& m : grid.Material)
  {
    m = m == voxeltet::Outside ? m : toMesh[m];
  }
  grid.LabelValues = meshLabels;
  return true;
}

vtkSmartPointer<vtkDoubleArray> QualityArray(const char* name, const voxeltet::QualitySummary& s)
{
  const double values[] = { static_cast<double>(s.NumberOfTets),
    s.Q1.Min,
    s.Q1.Mean,
    s.Q1.P1,
    s.Q2.Max,
    s.Q3.Min,
    s.Q3.Mean,
    s.Q4.Min,
    s.Q4.Mean,
    static_cast<double>(s.Below6),
    static_cast<double>(s.Below12),
    static_cast<double>(s.Below18) };
  auto array = vtkSmartPointer<vtkDoubleArray>::New();
  array->SetName(name);
  for (double v : values)
  {
    array->InsertNextValue(v);
  }
  return array;
}

void AddCount(vtkFieldData* fd, const char* name, std::initializer_list<std::size_t> values)
{
  vtkNew<vtkIdTypeArray> array;
  array->SetName(name);
  for (std::size_t v : values)
  {
    array->InsertNextValue(static_cast<vtkIdType>(v));
  }
  fd->AddArray(array);
}

void WriteStatistics(const voxeltet::FlipOptimizerResult& r, vtkFieldData* fd)
{
  vtkNew<vtkStringArray> kinds;
  kinds->SetName(voxeltet::ArrayNames::FlipKinds);
  vtkNew<vtkIdTypeArray> counts;
  counts->SetName(voxeltet::ArrayNames::FlipCounts);
  for (int k = 0; k < voxeltet::NumberOfFlipKinds; ++k)
  {
    kinds->InsertNextValue(voxeltet::ToString(static_cast<voxeltet::FlipKind>(k)));
    counts->InsertNextValue(static_cast<vtkIdType>(r.Flips[k]));
  }
  fd->AddArray(kinds);
  fd->AddArray(counts);
  vtkNew<vtkStringArray> names;
  names->SetName(voxeltet::ArrayNames::QualityStatisticNames);
  for (const char* n : { "NumberOfTets",
         "MinDihedralMin",
         "MinDihedralMean",
         "MinDihedralP1",
         "MaxDihedralMax",
         "RadiusRatioMin",
         "RadiusRatioMean",
         "MeanRatioMin",
         "MeanRatioMean",
         "Below6",
         "Below12",
         "Below18" })
  {
    names->InsertNextValue(n);
  }
  fd->AddArray(names);
  fd->AddArray(QualityArray(voxeltet::ArrayNames::QualityBefore, r.Before));
  fd->AddArray(QualityArray(voxeltet::ArrayNames::QualityAfter, r.After));
  AddCount(fd, voxeltet::ArrayNames::VertexMoves, { r.VertexMoves });
  AddCount(fd, voxeltet::ArrayNames::EnhancementFlips, { r.EnhancementFlips });
  AddCount(fd,
    voxeltet::ArrayNames::MisassignedVoxels,
    { r.MisassignedVoxelsBefore, r.MisassignedVoxelsAfter });
  // Queue pops and their budget (WorkPerTet); moves and surface flips refused because the
  // domain boundary would have passed through itself (tets would have overlapped).
  AddCount(fd, "OptimizerQueuePops", { r.QueuePops, r.WorkBudget });
  AddCount(fd, "SurfaceGuardRefusals", { r.SurfaceRefusals });
  // The volume balance (BalanceVolumes): vertices moved; the median relative volume error of
  // the materials against their voxels before and after it.
  AddCount(fd, "VolumeBalanceMoves", { r.BalanceMoves });
  vtkNew<vtkDoubleArray> balance;
  balance->SetName("VolumeBalanceError");
  balance->InsertNextValue(r.VolumeErrorBefore);
  balance->InsertNextValue(r.VolumeErrorAfter);
  fd->AddArray(balance);
  vtkNew<vtkStringArray> reason;
  reason->SetName(voxeltet::ArrayNames::OptimizerStopReason);
  reason->InsertNextValue(voxeltet::ToString(r.Reason));
  fd->AddArray(reason);
}

/// The image's label array: the one named `name` (point data, else cell data) or, without a
/// name, `chosen` (SetInputArrayToProcess) else the shared fallback; null with a message.
vtkDataArray* SelectImageArray(vtkImageData* image,
  const std::string& name,
  vtkDataArray* chosen,
  int& association,
  std::string& error)
{
  if (name.empty())
  {
    return chosen ? chosen : voxeltet::DefaultLabelArray(image, association);
  }
  vtkDataArray* array = voxeltet::FindVoxelArray(image, name.c_str(), association);
  if (!array)
  {
    error = "the image has no array named " + name;
  }
  return array;
}

/// The grey values of `array` (one per voxel, first component) for the iso-surface target;
/// false with a message at a value that is not finite (the target would not be defined there).
bool ReadGreyValues(vtkDataArray* array, std::vector<float>& values, std::string& error)
{
  values.resize(static_cast<std::size_t>(array->GetNumberOfTuples()));
  for (vtkIdType p = 0; p < array->GetNumberOfTuples(); ++p)
  {
    const double g = array->GetComponent(p, 0);
    if (!std::isfinite(g))
    {
      error = "the grey value of voxel " + std::to_string(p) + " is not finite";
      return false;
    }
    values[static_cast<std::size_t>(p)] = static_cast<float>(g);
  }
  return true;
}

/// What port 1 gives: the labels as in the image (for the agreement of the output) and, for a
/// grey image with UseIsoValue and FitSurface, its values (the iso-surface target's).
struct ImageInput
{
  voxeltet::LabelGrid Labels;
  std::vector<float> Grey;
};

bool ReadImage(vtkTetFlipOptimizer* f,
  vtkImageData* image,
  vtkDataArray* chosen,
  int association,
  bool crop,
  ImageInput& in,
  std::string& error,
  bool labelsOnly = false)
{
  if (labelsOnly)
  {
    in.Labels = voxeltet::LabelGrid(); // a grid mapped in place, freed before the new one is read
  }
  const std::string name = f->GetLabelArrayName() ? f->GetLabelArrayName() : "";
  vtkDataArray* array = SelectImageArray(image, name, chosen, association, error);
  if (!error.empty())
  {
    return false;
  }
  voxeltet::LabelConversion conversion;
  conversion.BackgroundLabel = f->GetBackgroundLabel();
  conversion.UseIsoValue = f->GetUseIsoValue();
  conversion.IsoValue = f->GetIsoValue();
  conversion.Crop = crop; // InsideCrop
  if (!voxeltet::ToLabelGrid(image, array, association, conversion, in.Labels, error))
  {
    return false;
  }
  if (labelsOnly || !(f->GetUseIsoValue() && f->GetFitSurface()))
  {
    return true;
  }
  if (!ReadGreyValues(array, in.Grey, error))
  {
    return false;
  }
  if (const voxeltet::GridCrop& box = in.Labels.Crop; box.IsCrop())
  {
    std::vector<float> part(box.Box.NumberOfVoxels());
    voxeltet::CropVoxels(in.Grey.data(), box.FullDims, box.Box, part.data());
    in.Grey.swap(part);
  }
  return true;
}

/// Whether every point of the mesh lies in the grid's crop, CropMargin / 2 voxels in from those
/// of its sides that are not the image's. The domain's box and its margin (LabelGrid.h) then
/// hold every voxel the optimizer reads: the mesh keeps within a few voxels of the domain and
/// the target's stencil reaches 4.3 (the dual's mesh always; a mesh given on port 0 may not, and
/// then the whole image is read). The rest of the image is background, 4 bytes per voxel of the
/// run's peak (aal: 7.1 M voxels, its box 5.3 M).
bool InsideCrop(const voxeltet::LabelGrid& grid, const voxeltet::TetMesh& mesh)
{
  const voxeltet::GridGeometry& g = grid.Geometry;
  const voxeltet::GridCrop& crop = grid.Crop;
  constexpr double inset = voxeltet::CropMargin / 2;
  constexpr double none = std::numeric_limits<double>::infinity();
  double lo[3], hi[3];
  for (int k = 0; k < 3; ++k)
  {
    lo[k] = crop.Box.Lower[k] > 0 ? inset : -none;
    hi[k] = crop.Box.Upper[k] < crop.FullDims[k] ? g.Dims[k] - 1 - inset : none;
  }
  for (const voxeltet::Vec3& p : mesh.Points)
  {
    const voxeltet::Vec3 x = g.ToGrid(p);
    for (int k = 0; k < 3; ++k)
    {
      const double i = x[k] / g.Spacing[k];
      if (!(i >= lo[k] && i <= hi[k]))
      {
        return false;
      }
    }
  }
  return true;
}

/// ReadImage in the domain's box where the mesh lies in it (InsideCrop), else of the whole
/// image; crop: which of the two it read.
bool ReadImageAround(vtkTetFlipOptimizer* f,
  vtkImageData* image,
  vtkDataArray* chosen,
  int association,
  const voxeltet::TetMesh& mesh,
  bool& crop,
  ImageInput& in,
  std::string& error)
{
  crop = true;
  if (!ReadImage(f, image, chosen, association, crop, in, error))
  {
    return false;
  }
  if (!in.Labels.Crop.IsCrop() || InsideCrop(in.Labels, mesh))
  {
    return true;
  }
  crop = false;
  in = ImageInput();
  return ReadImage(f, image, chosen, association, crop, in, error);
}

/// A grey image's fit target, the trilinear iso-surface of its values (Algorithm.md section
/// 5.1); null without grey values. Its material 0, the image's label 1, must be the mesh's one
/// material.
bool GreyTarget(const ImageInput& in,
  const std::vector<long long>& meshLabels,
  double isoValue,
  std::unique_ptr<voxeltet::GreyIsoSurface>& target,
  std::string& error)
{
  if (in.Grey.empty())
  {
    return true;
  }
  if (meshLabels != std::vector<long long>{ 1 })
  {
    error = "UseIsoValue: the mesh must have the one material 1 of the thresholded image";
    return false;
  }
  target = std::make_unique<voxeltet::GreyIsoSurface>(in.Labels.Geometry, in.Grey, isoValue);
  return true;
}

voxeltet::FlipOptimizerParameters CoreParameters(vtkTetFlipOptimizer* f)
{
  voxeltet::FlipOptimizerParameters p;
  p.Measure = static_cast<voxeltet::QualityMeasure>(f->GetQualityMeasure());
  p.TargetQuality = f->GetTargetQuality();
  p.MaximumNumberOfIterations = f->GetMaximumNumberOfIterations();
  p.WorkPerTet = f->GetWorkPerTet();
  p.InteriorFlips = f->GetInteriorFlips();
  p.BoundaryFlips = f->GetBoundaryFlips();
  p.CoplanarityTolerance = f->GetCoplanarityTolerance();
  p.MaximumRingSize = f->GetMaximumRingSize();
  p.RemoveBoundarySlivers = f->GetRemoveBoundarySlivers();
  p.BoundarySliverAngle = f->GetBoundarySliverAngle();
  p.RelabelInterfaceSlivers = f->GetRelabelInterfaceSlivers();
  p.Smoothing = f->GetSmoothing();
  p.SmoothBoundaryVertices = f->GetSmoothBoundaryVertices();
  p.SmoothCurveVertices = f->GetSmoothCurveVertices();
  p.MaximumNormalDeviation = f->GetMaximumNormalDeviation();
  p.NumberOfSmoothingPasses = f->GetNumberOfSmoothingPasses();
  p.BoundaryEnhancement = f->GetBoundaryEnhancement();
  p.FitSurface = f->GetFitSurface();
  p.BalanceVolumes = f->GetBalanceVolumes();
  p.SurfaceSmoothingScale = f->GetSurfaceSmoothingScale();
  p.NumberOfThreads = f->GetNumberOfThreads();
  return p;
}

/// The input's point arrays (same points, same order), VertexClass, the input's field data and
/// the optimizer's statistics.
void WriteArrays(vtkUnstructuredGrid* input,
  const voxeltet::FlipOptimizerResult& result,
  vtkUnstructuredGrid* output)
{
  output->GetPointData()->PassData(input->GetPointData());
  vtkNew<vtkUnsignedCharArray> vertexClass;
  vertexClass->SetName(voxeltet::ArrayNames::VertexClass);
  vertexClass->SetNumberOfValues(static_cast<vtkIdType>(result.VertexClasses.size()));
  for (std::size_t v = 0; v < result.VertexClasses.size(); ++v)
  {
    vertexClass->SetValue(static_cast<vtkIdType>(v), result.VertexClasses[v]);
  }
  output->GetPointData()->RemoveArray(voxeltet::ArrayNames::VertexClass);
  output->GetPointData()->AddArray(vertexClass);
  output->GetFieldData()->PassData(input->GetFieldData());
  WriteStatistics(result, output->GetFieldData());
}

/// The input's agreement figures describe the input mesh: measured anew against the image,
/// or dropped without one.
void WriteAgreement(const voxeltet::LabelGrid* imageLabels,
  const voxeltet::FlipOptimizerResult& result,
  const std::vector<long long>& labelValues,
  int threads,
  vtkUnstructuredGrid* output)
{
  if (imageLabels)
  {
    voxeltet::WriteLabelAgreement(
      voxeltet::MeasureLabelAgreement(*imageLabels, result.Mesh, labelValues, threads),
      imageLabels->LabelValues,
      output->GetFieldData());
  }
  else
  {
    voxeltet::RemoveLabelAgreement(output->GetFieldData());
  }
}
} // namespace

vtkTetFlipOptimizer::vtkTetFlipOptimizer()
{
  this->SetNumberOfInputPorts(2);
  // Default label array: the point scalars of the image on port 1.
  this->SetInputArrayToProcess(
    0, 1, 0, vtkDataObject::FIELD_ASSOCIATION_POINTS, vtkDataSetAttributes::SCALARS);
}

void vtkTetFlipOptimizer::SetImageConnection(vtkAlgorithmOutput* output)
{
  this->SetInputConnection(1, output);
}

int vtkTetFlipOptimizer::FillInputPortInformation(int port, vtkInformation* info)
{
  if (port == 0)
  {
    info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkUnstructuredGrid");
    return 1;
  }
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkImageData");
  info->Set(vtkAlgorithm::INPUT_IS_OPTIONAL(), 1);
  return 1;
}

int vtkTetFlipOptimizer::RequestData(vtkInformation*,
  vtkInformationVector** inputVector,
  vtkInformationVector* outputVector)
{
  // 1. Fetch.
  vtkUnstructuredGrid* input = vtkUnstructuredGrid::GetData(inputVector[0]);
  vtkUnstructuredGrid* output = vtkUnstructuredGrid::GetData(outputVector);
  vtkImageData* image = vtkImageData::GetData(inputVector[1]);
  if (!input || !output)
  {
    vtkErrorMacro("the input must be a vtkUnstructuredGrid");
    return 0;
  }

  // 2-3. Validate and convert once.
  if (input->GetNumberOfCells() == 0)
  {
    return 1; // nothing to optimise: empty output
  }
  voxeltet::TetMesh mesh;
  std::vector<long long> labelValues;
  std::vector<std::uint8_t> classes;
  bool hasClasses = false;
  std::string error;
  if (!voxeltet::FromUnstructuredGrid(input, mesh, labelValues, error) ||
      !ReadVertexClasses(input, classes, hasClasses, error))
  {
    vtkErrorMacro(<< error);
    return 0;
  }
  ImageInput in;
  bool crop = true; // the image read in the domain's box (InsideCrop)
  int association = vtkDataObject::FIELD_ASSOCIATION_POINTS;
  vtkDataArray* chosen = nullptr;
  if (image)
  {
    chosen = this->LabelArrayName.empty()
               ? this->GetInputArrayToProcess(0, inputVector, association)
               : nullptr;
    if (!ReadImageAround(this, image, chosen, association, mesh, crop, in, error))
    {
      vtkErrorMacro(<< "port 1: " << error);
      return 0;
    }
  }
  // In the mesh's material indices: for the enhancement and the surface fit. When the mesh has
  // every label of the image (the usual case) those are the image's own indices. Otherwise the
  // grid is mapped in place (not copied: 4 bytes per image voxel beside the run) and read again
  // for the agreement after the run.
  const bool enhance = image && (this->BoundaryEnhancement || this->FitSurface);
  const bool remapped = enhance && ToMeshMaterials(in.Labels, labelValues);
  const voxeltet::LabelGrid* labels = enhance ? &in.Labels : nullptr;
  std::unique_ptr<voxeltet::GreyIsoSurface> grey;
  if (!GreyTarget(in, labelValues, this->IsoValue, grey, error))
  {
    vtkErrorMacro(<< error);
    return 0;
  }

  // 4. Run the core.
  voxeltet::ProgressAdapter progress(this);
  const voxeltet::FlipOptimizerResult result =
    voxeltet::FlipOptimizer(CoreParameters(this))
      .Run(std::move(mesh), hasClasses ? &classes : nullptr, labels, progress, grey.get());

  // 5. Map the stop reason (an abort leaves the output empty).
  if (const int done = voxeltet::MapStopReason(this, result.Reason, result.Message); done >= 0)
  {
    return done;
  }

  // 6. Write the mesh, the point arrays (same points, same order) and the statistics.
  if (remapped && !ReadImage(this, image, chosen, association, crop, in, error, true))
  {
    vtkErrorMacro(<< "port 1: " << error);
    return 0;
  }
  voxeltet::ToUnstructuredGrid(result.Mesh, labelValues, output);
  WriteArrays(input, result, output);
  WriteAgreement(image ? &in.Labels : nullptr, result, labelValues, this->NumberOfThreads, output);
  return 1;
}

void vtkTetFlipOptimizer::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "QualityMeasure: " << this->QualityMeasure << "\n";
  os << indent << "TargetQuality: " << this->TargetQuality << "\n";
  os << indent << "MaximumNumberOfIterations: " << this->MaximumNumberOfIterations << "\n";
  os << indent << "WorkPerTet: " << this->WorkPerTet << "\n";
  os << indent << "InteriorFlips: " << this->InteriorFlips << "\n";
  os << indent << "BoundaryFlips: " << this->BoundaryFlips << "\n";
  os << indent << "CoplanarityTolerance: " << this->CoplanarityTolerance << "\n";
  os << indent << "MaximumRingSize: " << this->MaximumRingSize << "\n";
  os << indent << "RemoveBoundarySlivers: " << this->RemoveBoundarySlivers << "\n";
  os << indent << "BoundarySliverAngle: " << this->BoundarySliverAngle << "\n";
  os << indent << "RelabelInterfaceSlivers: " << this->RelabelInterfaceSlivers << "\n";
  os << indent << "Smoothing: " << this->Smoothing << "\n";
  os << indent << "SmoothBoundaryVertices: " << this->SmoothBoundaryVertices << "\n";
  os << indent << "SmoothCurveVertices: " << this->SmoothCurveVertices << "\n";
  os << indent << "MaximumNormalDeviation: " << this->MaximumNormalDeviation << "\n";
  os << indent << "NumberOfSmoothingPasses: " << this->NumberOfSmoothingPasses << "\n";
  os << indent << "BoundaryEnhancement: " << this->BoundaryEnhancement << "\n";
  os << indent << "FitSurface: " << this->FitSurface << "\n";
  os << indent << "BalanceVolumes: " << this->BalanceVolumes << "\n";
  os << indent << "SurfaceSmoothingScale: " << this->SurfaceSmoothingScale << "\n";
  os << indent << "UseIsoValue: " << this->UseIsoValue << "\n";
  os << indent << "IsoValue: " << this->IsoValue << "\n";
  os << indent << "BackgroundLabel: " << this->BackgroundLabel << "\n";
  os << indent << "LabelArrayName: " << this->LabelArrayName << "\n";
  os << indent << "NumberOfThreads: " << this->NumberOfThreads << "\n";
}
