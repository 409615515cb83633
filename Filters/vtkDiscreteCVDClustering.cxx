#include "vtkDiscreteCVDClustering.h"

#include "Adapters/ClusteringAdapter.h"
#include "Adapters/ImageAdapter.h"
#include "Adapters/ProgressAdapter.h"
#include "Clustering/DiscreteCVD.h"
#include "Common/ArrayNames.h"

#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkDataObject.h>
#include <vtkImageData.h>
#include <vtkInformation.h>
#include <vtkInformationVector.h>
#include <vtkObjectFactory.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkStreamingDemandDrivenPipeline.h>

#include <utility>

vtkStandardNewMacro(vtkDiscreteCVDClustering);

vtkDiscreteCVDClustering::vtkDiscreteCVDClustering()
{
  this->SetNumberOfInputPorts(1);
  this->SetNumberOfOutputPorts(2);
}

vtkPolyData* vtkDiscreteCVDClustering::GetSitesOutput()
{
  return vtkPolyData::SafeDownCast(this->GetOutputDataObject(1));
}

int vtkDiscreteCVDClustering::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkImageData");
  return 1;
}

int vtkDiscreteCVDClustering::FillOutputPortInformation(int port, vtkInformation* info)
{
  info->Set(vtkDataObject::DATA_TYPE_NAME(), port == 0 ? "vtkImageData" : "vtkPolyData");
  return 1;
}

int vtkDiscreteCVDClustering::RequestInformation(vtkInformation*,
  vtkInformationVector**,
  vtkInformationVector*)
{
  return 1; // the output image has the input's extent, spacing and origin (default copy)
}

int vtkDiscreteCVDClustering::RequestUpdateExtent(vtkInformation*,
  vtkInformationVector** inputVector,
  vtkInformationVector*)
{
  // The clustering is global: it always needs the whole volume.
  vtkInformation* inInfo = inputVector[0]->GetInformationObject(0);
  inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_EXTENT(),
    inInfo->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT()),
    6);
  return 1;
}

namespace
{
/// The density: the array DensityArrayName, or without a name the density filter's "Density"
/// array when there is one (else none: uniform), as one float per voxel; the error, or an empty
/// string. consume: the pipeline releases the input after this run, so the density filter's
/// array may give its storage away (taken: the array it emptied, else null).
std::string ReadDensity(vtkImageData* input,
  const std::string& name,
  int association,
  const voxeltet::LabelGrid& grid,
  bool consume,
  std::vector<float>& density,
  vtkDataArray*& taken)
{
  taken = nullptr;
  int densityAssociation = association;
  vtkDataArray* array = voxeltet::FindVoxelArray(
    input, name.empty() ? voxeltet::ArrayNames::Density : name.c_str(), densityAssociation);
  if (!name.empty() && !array)
  {
    return "the input has no density array named '" + name + "'";
  }
  if (!array)
  {
    return {};
  }
  if (densityAssociation != association)
  {
    return "the density array must have the association (point/cell) of the labels";
  }
  std::string error;
  bool emptied = false;
  voxeltet::TakeOrCopyDensity(array, grid, consume, density, emptied, error);
  taken = emptied ? array : nullptr;
  return error;
}

voxeltet::ClusteringParameters CoreParameters(vtkDiscreteCVDClustering* f)
{
  voxeltet::ClusteringParameters parameters;
  parameters.NumberOfClusters = f->GetNumberOfClusters();
  parameters.MaximumNumberOfPasses = f->GetMaximumNumberOfPasses();
  parameters.EnergyTolerance = f->GetEnergyTolerance();
  parameters.SiteTolerance = f->GetSiteTolerance();
  parameters.JunctionClusterFraction = f->GetJunctionClusterFraction();
  parameters.Seed = static_cast<std::uint32_t>(f->GetSeed());
  parameters.ConstrainBoundarySites = f->GetConstrainBoundarySites();
  parameters.KeepAllComponents = f->GetKeepAllComponents();
  parameters.NumberOfThreads = f->GetNumberOfThreads();
  return parameters;
}
} // namespace

int vtkDiscreteCVDClustering::RequestData(vtkInformation*,
  vtkInformationVector** inputVector,
  vtkInformationVector* outputVector)
{
  // 1. Fetch.
  vtkImageData* input = vtkImageData::GetData(inputVector[0]);
  vtkImageData* output = vtkImageData::GetData(outputVector, 0);
  vtkPolyData* sites = vtkPolyData::GetData(outputVector, 1);
  if (!input || !output || !sites)
  {
    vtkErrorMacro("the input must be a vtkImageData");
    return 0;
  }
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
  std::vector<float> density;
  vtkDataArray* taken = nullptr;
  const bool consume =
    inputVector[0]->GetInformationObject(0)->Get(vtkDemandDrivenPipeline::RELEASE_DATA()) != 0;
  error = ReadDensity(input, this->DensityArrayName, association, grid, consume, density, taken);
  if (!error.empty())
  {
    vtkErrorMacro(<< error);
    return 0;
  }

  // 4. Run the core.
  this->LastLevelReport.clear();
  voxeltet::ProgressAdapter progress(this);
  voxeltet::ClusteringResult result =
    voxeltet::DiscreteCVD(CoreParameters(this)).RunInPlace(grid, std::move(density), progress);

  // 5. Map the stop reason (an abort leaves the output empty).
  if (const int done = voxeltet::MapStopReason(this, result.Reason, result.Message); done >= 0)
  {
    return done;
  }

  // 6. Write the named arrays (the materials are no longer needed: freed before the image-size
  // arrays are made, the stage's peak on aal 228 -> 201 MiB).
  std::vector<std::int32_t>().swap(grid.Material);
  output->ShallowCopy(input);
  if (taken) // emptied: not an output
  {
    output->GetPointData()->RemoveArray(taken->GetName());
    output->GetCellData()->RemoveArray(taken->GetName());
  }
  const std::string labelName = labels->GetName() ? labels->GetName() : "";
  voxeltet::WriteClustering(
    result, grid, association, labelName, this->BackgroundLabel, output, sites);
  this->LastNumberOfPasses = result.NumberOfPasses;
  this->LastEnergy = result.EnergyPerPass.empty() ? 0.0 : result.EnergyPerPass.back();
  this->LastLevelReport = voxeltet::LevelReportText(result);
  return 1;
}

void vtkDiscreteCVDClustering::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "NumberOfClusters: " << this->NumberOfClusters << "\n";
  os << indent << "MaximumNumberOfPasses: " << this->MaximumNumberOfPasses << "\n";
  os << indent << "EnergyTolerance: " << this->EnergyTolerance << "\n";
  os << indent << "SiteTolerance: " << this->SiteTolerance << "\n";
  os << indent << "JunctionClusterFraction: " << this->JunctionClusterFraction << "\n";
  os << indent << "Seed: " << this->Seed << "\n";
  os << indent << "ConstrainBoundarySites: " << this->ConstrainBoundarySites << "\n";
  os << indent << "KeepAllComponents: " << this->KeepAllComponents << "\n";
  os << indent << "BackgroundLabel: " << this->BackgroundLabel << "\n";
  os << indent << "UseIsoValue: " << this->UseIsoValue << "\n";
  os << indent << "IsoValue: " << this->IsoValue << "\n";
  os << indent << "DensityArrayName: " << this->DensityArrayName << "\n";
  os << indent << "NumberOfThreads: " << this->NumberOfThreads << "\n";
  os << indent << "CropToDomain: " << (this->CropToDomain ? "On" : "Off") << "\n";
}
