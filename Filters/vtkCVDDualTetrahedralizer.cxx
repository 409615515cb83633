#include "vtkCVDDualTetrahedralizer.h"

#include "Adapters/ClusteringAdapter.h"
#include "Adapters/MeshAdapter.h"
#include "Adapters/ProgressAdapter.h"
#include "Common/ArrayNames.h"
#include "Dual/DualTetrahedralizer.h"

#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkImageData.h>
#include <vtkInformation.h>
#include <vtkInformationVector.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkObjectFactory.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkStreamingDemandDrivenPipeline.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>

vtkStandardNewMacro(vtkCVDDualTetrahedralizer);

namespace
{
void AddFigure(vtkFieldData* field, const char* name, double value)
{
  vtkNew<vtkDoubleArray> array;
  array->SetName(name);
  array->InsertNextValue(value);
  field->AddArray(array);
}

// Point data VertexClass and ClusterId, field data with the agreement figures.
void WriteArrays(const voxeltet::DualResult& result,
  const std::vector<long long>& labelValues,
  vtkUnstructuredGrid* output)
{
  const vtkIdType n = static_cast<vtkIdType>(result.Mesh.Points.size());
  vtkNew<vtkUnsignedCharArray> vertexClass;
  vertexClass->SetName(voxeltet::ArrayNames::VertexClass);
  vertexClass->SetNumberOfValues(n);
  vtkNew<vtkIntArray> clusterId;
  clusterId->SetName(voxeltet::ArrayNames::ClusterId);
  clusterId->SetNumberOfValues(n);
  for (vtkIdType i = 0; i < n; ++i)
  {
    vertexClass->SetValue(i, static_cast<unsigned char>(result.VertexClasses[i]));
    clusterId->SetValue(i, result.SiteOfVertex[i]); // the cluster of the vertex's site
  }
  output->GetPointData()->AddArray(vertexClass);
  output->GetPointData()->AddArray(clusterId);
  output->GetPointData()->SetActiveScalars(voxeltet::ArrayNames::VertexClass);

  const voxeltet::DualStatistics& st = result.Statistics;
  vtkFieldData* field = output->GetFieldData();
  AddFigure(field, voxeltet::ArrayNames::DualAgreement, st.DualAgreement);
  AddFigure(field, voxeltet::ArrayNames::DualCoverage, st.DualCoverage);
  AddFigure(field, voxeltet::ArrayNames::MisplacedVoxelFraction, st.MisplacedVoxelFraction);
  AddFigure(field, voxeltet::ArrayNames::FallbackRepairs, static_cast<double>(st.FallbackRepairs));
  AddFigure(field, voxeltet::ArrayNames::DroppedSites, static_cast<double>(st.DroppedSites));
  voxeltet::WriteLabelAgreement(st.Agreement, labelValues, field);
}
} // namespace

vtkCVDDualTetrahedralizer::vtkCVDDualTetrahedralizer()
{
  this->SetNumberOfInputPorts(2);
  this->SetNumberOfOutputPorts(1);
}

int vtkCVDDualTetrahedralizer::FillInputPortInformation(int port, vtkInformation* info)
{
  if (port == 0)
  {
    info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkImageData");
    return 1;
  }
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPolyData");
  info->Set(vtkAlgorithm::INPUT_IS_OPTIONAL(), 1);
  return 1;
}

int vtkCVDDualTetrahedralizer::RequestUpdateExtent(vtkInformation*,
  vtkInformationVector** inputVector,
  vtkInformationVector*)
{
  // The dual is global: it always needs the whole clustered volume.
  vtkInformation* inInfo = inputVector[0]->GetInformationObject(0);
  if (inInfo)
  {
    inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_EXTENT(),
      inInfo->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT()),
      6);
  }
  return 1;
}

int vtkCVDDualTetrahedralizer::RequestData(vtkInformation*,
  vtkInformationVector** inputVector,
  vtkInformationVector* outputVector)
{
  // 1. Fetch.
  vtkImageData* input = vtkImageData::GetData(inputVector[0]);
  vtkPolyData* sites = inputVector[1]->GetNumberOfInformationObjects() > 0
                         ? vtkPolyData::GetData(inputVector[1])
                         : nullptr;
  vtkUnstructuredGrid* output = vtkUnstructuredGrid::GetData(outputVector);
  if (!input || !output)
  {
    vtkErrorMacro("the input must be the clustered vtkImageData of vtkDiscreteCVDClustering");
    return 0;
  }

  // 2-3. Validate and convert once.
  voxeltet::LabelGrid grid;
  std::vector<std::int32_t> clusterId;
  std::vector<voxeltet::ClusterSite> siteList;
  std::string error;
  // The pipeline releases the input after this run: ClusterId's storage may be taken.
  const bool consume =
    inputVector[0]->GetInformationObject(0)->Get(vtkDemandDrivenPipeline::RELEASE_DATA()) != 0;
  if (!voxeltet::ReadClustering(
        input, sites, grid, clusterId, siteList, error, this->CropToDomain, consume))
  {
    vtkErrorMacro(<< error);
    return 0;
  }

  // 4. Run the core.
  voxeltet::DualParameters parameters;
  parameters.MaximumRepairVisits = this->MaximumRepairVisits;
  parameters.BoundarySliverAngle = this->BoundarySliverAngle;
  parameters.ComputeDualAgreement = this->ComputeDualAgreement;
  parameters.NumberOfThreads = this->NumberOfThreads;
  voxeltet::ProgressAdapter progress(this);
  const voxeltet::DualResult result =
    voxeltet::DualTetrahedralizer(parameters).Run(grid, clusterId, siteList, progress);

  // 5. Map the stop reason (an abort leaves the output empty).
  if (const int done = voxeltet::MapStopReason(this, result.Reason, result.Message); done >= 0)
  {
    return done;
  }

  // 6. Write the mesh (world coordinates, MaterialId as original labels) and named arrays.
  voxeltet::ToUnstructuredGrid(result.Mesh, grid.LabelValues, output);
  WriteArrays(result, grid.LabelValues, output);
  this->LastDualAgreement = result.Statistics.DualAgreement;
  this->LastMisplacedVoxelFraction = result.Statistics.MisplacedVoxelFraction;
  this->LastFallbackRepairs = static_cast<int>(result.Statistics.FallbackRepairs);
  return 1;
}

void vtkCVDDualTetrahedralizer::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "MaximumRepairVisits: " << this->MaximumRepairVisits << "\n";
  os << indent << "BoundarySliverAngle: " << this->BoundarySliverAngle << "\n";
  os << indent << "ComputeDualAgreement: " << this->ComputeDualAgreement << "\n";
  os << indent << "NumberOfThreads: " << this->NumberOfThreads << "\n";
  os << indent << "CropToDomain: " << (this->CropToDomain ? "On" : "Off") << "\n";
}
