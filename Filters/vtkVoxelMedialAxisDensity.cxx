#include "vtkVoxelMedialAxisDensity.h"

#include "Adapters/HeldVectors.h"
#include "Adapters/ImageAdapter.h"
#include "Adapters/ProgressAdapter.h"
#include "Common/ArrayNames.h"
#include "Density/MedialAxisDensity.h"

#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkDataObject.h>
#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkInformation.h>
#include <vtkInformationVector.h>
#include <vtkNew.h>
#include <vtkObjectFactory.h>
#include <vtkPointData.h>
#include <vtkStreamingDemandDrivenPipeline.h>
#include <vtkUnsignedCharArray.h>

#include <utility>
#include <vector>

vtkStandardNewMacro(vtkVoxelMedialAxisDensity);

vtkVoxelMedialAxisDensity::vtkVoxelMedialAxisDensity()
{
  this->SetNumberOfInputPorts(1);
  this->SetNumberOfOutputPorts(1);
}

int vtkVoxelMedialAxisDensity::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkImageData");
  return 1;
}

int vtkVoxelMedialAxisDensity::RequestUpdateExtent(vtkInformation*,
  vtkInformationVector** inputVector,
  vtkInformationVector*)
{
  // Distances are global: the whole volume is always needed.
  vtkInformation* inInfo = inputVector[0]->GetInformationObject(0);
  inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_EXTENT(),
    inInfo->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT()),
    6);
  return 1;
}

namespace
{
/// The user density (UserDensityArrayName, none when empty) as one float per voxel; the error,
/// or an empty string.
std::string ReadUserDensity(vtkImageData* input,
  const std::string& name,
  int association,
  const voxeltet::LabelGrid& grid,
  std::vector<float>& painted)
{
  if (name.empty())
  {
    return {};
  }
  int paintedAssociation = association;
  vtkDataArray* array = voxeltet::FindVoxelArray(input, name.c_str(), paintedAssociation);
  if (!array || paintedAssociation != association)
  {
    return std::string("the input has no ") +
           (association == vtkDataObject::FIELD_ASSOCIATION_CELLS ? "cell" : "point") +
           " array named '" + name + "' (the user density needs the labels' association)";
  }
  std::string error;
  voxeltet::ToDensity(array, grid, painted, error);
  return error;
}

voxeltet::MedialAxisDensityParameters CoreParameters(vtkVoxelMedialAxisDensity* f)
{
  voxeltet::MedialAxisDensityParameters parameters;
  parameters.Gradation = f->GetGradation();
  parameters.MinimumSize = f->GetMinimumSize();
  parameters.MaximumSize = f->GetMaximumSize();
  parameters.Uniform = f->GetUniform();
  parameters.MedialAxisPruning = f->GetMedialAxisPruning();
  parameters.NumberOfVertices = f->GetNumberOfVertices();
  parameters.NumberOfThreads = f->GetNumberOfThreads();
  parameters.KeepFeatureArrays = f->GetOutputFeatureArrays();
  return parameters;
}

/// The stage's arrays, in the whole image. Outside a crop: not computed (Distance -1,
/// MedialAxis 0), outside the domain (the others 0). Without the feature arrays they are freed
/// first: the output then needs the pages of Density alone.
void WriteArrays(vtkDataSetAttributes* data,
  voxeltet::MedialAxisDensityResult& result,
  const voxeltet::GridCrop& crop,
  bool features)
{
  namespace names = voxeltet::ArrayNames;
  if (!features)
  {
    std::vector<float>().swap(result.Distance);
    std::vector<std::uint8_t>().swap(result.MedialAxis);
    std::vector<float>().swap(result.LocalFeatureSize);
    std::vector<float>().swap(result.Size);
  }
  else
  {
    voxeltet::AddHeldArray<vtkFloatArray>(data, names::Distance, result.Distance, crop, -1.0f);
    voxeltet::AddHeldArray<vtkUnsignedCharArray>(
      data, names::MedialAxis, result.MedialAxis, crop, std::uint8_t(0));
    voxeltet::AddHeldArray<vtkFloatArray>(
      data, names::LocalFeatureSize, result.LocalFeatureSize, crop, 0.0f);
    voxeltet::AddHeldArray<vtkFloatArray>(data, names::Size, result.Size, crop, 0.0f);
  }
  voxeltet::AddHeldArray<vtkFloatArray>(data, names::Density, result.Density, crop, 0.0f);
}
} // namespace

int vtkVoxelMedialAxisDensity::RequestData(vtkInformation*,
  vtkInformationVector** inputVector,
  vtkInformationVector* outputVector)
{
  // 1. Fetch.
  vtkImageData* input = vtkImageData::GetData(inputVector[0]);
  vtkImageData* output = vtkImageData::GetData(outputVector, 0);
  if (!input || !output)
  {
    vtkErrorMacro("the input must be a vtkImageData");
    return 0;
  }
  output->Initialize(); // every early return leaves an empty output
  int association = vtkDataObject::FIELD_ASSOCIATION_POINTS;
  vtkDataArray* labels = this->GetInputArrayToProcess(0, inputVector, association);
  if (!labels)
  {
    labels = voxeltet::DefaultLabelArray(input, association);
  }

  // 2-3. Validate and convert once.
  voxeltet::LabelGrid grid;
  voxeltet::LabelConversion conversion;
  conversion.BackgroundLabel = this->BackgroundLabel;
  conversion.UseIsoValue = this->UseIsoValue;
  conversion.IsoValue = this->IsoValue;
  conversion.Crop = this->CropToDomain;
  std::string error;
  if (!voxeltet::ToLabelGrid(input, labels, association, conversion, grid, error))
  {
    vtkErrorMacro(<< error);
    return 0;
  }
  std::vector<float> painted;
  error = ReadUserDensity(input, this->UserDensityArrayName, association, grid, painted);
  if (!error.empty())
  {
    vtkErrorMacro(<< error);
    return 0;
  }

  // 4. Run the core.
  voxeltet::ProgressAdapter progress(this);
  const voxeltet::GridCrop crop = grid.Crop;
  // The grid is given away (an anisotropic spacing is rescaled in it, not on a copy).
  voxeltet::MedialAxisDensityResult result =
    voxeltet::MedialAxisDensity(CoreParameters(this)).Run(std::move(grid), painted, progress);
  // The converted inputs are no longer needed: free them before the outputs are copied.
  std::vector<std::int32_t>().swap(grid.Material);
  std::vector<float>().swap(painted);

  // 5. Map the stop reason (an abort leaves the output empty).
  if (const int done = voxeltet::MapStopReason(this, result.Reason, result.Message); done >= 0)
  {
    return done;
  }
  this->LastNumberOfMedialVoxels = static_cast<vtkIdType>(result.NumberOfMedialVoxels);
  this->LastNumberOfSizingRounds = result.NumberOfSizingRounds;

  // 6. Write the named arrays next to the labels.
  output->ShallowCopy(input);
  WriteArrays(association == vtkDataObject::FIELD_ASSOCIATION_CELLS
                ? static_cast<vtkDataSetAttributes*>(output->GetCellData())
                : static_cast<vtkDataSetAttributes*>(output->GetPointData()),
    result,
    crop,
    this->OutputFeatureArrays);
  this->UpdateProgress(1.0);

  // 7. Done.
  return 1;
}

void vtkVoxelMedialAxisDensity::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Gradation: " << this->Gradation << "\n";
  os << indent << "MinimumSize: " << this->MinimumSize << "\n";
  os << indent << "MaximumSize: " << this->MaximumSize << "\n";
  os << indent << "Uniform: " << (this->Uniform ? "On" : "Off") << "\n";
  os << indent << "MedialAxisPruning: " << this->MedialAxisPruning << "\n";
  os << indent << "NumberOfVertices: " << this->NumberOfVertices << "\n";
  os << indent << "UserDensityArrayName: " << this->UserDensityArrayName << "\n";
  os << indent << "BackgroundLabel: " << this->BackgroundLabel << "\n";
  os << indent << "UseIsoValue: " << (this->UseIsoValue ? "On" : "Off") << "\n";
  os << indent << "IsoValue: " << this->IsoValue << "\n";
  os << indent << "NumberOfThreads: " << this->NumberOfThreads << "\n";
  os << indent << "CropToDomain: " << (this->CropToDomain ? "On" : "Off") << "\n";
  os << indent << "OutputFeatureArrays: " << (this->OutputFeatureArrays ? "On" : "Off") << "\n";
}
