// voxeltet: the command-line mesher. Reads a labeled volume, runs the VoxelTet chain
//   vtkVoxelMedialAxisDensity -> vtkDiscreteCVDClustering -> vtkCVDDualTetrahedralizer ->
//   vtkTetFlipOptimizer
// (up to --stage), writes the mesh and prints its quality and validity.
//
// Exit codes: 0 success; 1 meshing failed, the mesh is invalid or an output failed to write;
// 2 bad command line (including outputs that cannot be written, checked before meshing);
// 3 unreadable input.
#include "CliOptions.h"
#include "MeshOutput.h"
#include "MeshReport.h"
#include "Observers.h"
#include "VolumeIO.h"

#include "Adapters/ClusteringAdapter.h"
#include "Adapters/MeshAdapter.h"
#include "Common/ArrayNames.h"
#include "Common/MeshValidity.h"
#include "Common/ProcessMemory.h"
#include "Common/TetQuality.h"

#include <vtkCVDDualTetrahedralizer.h>
#include <vtkDiscreteCVDClustering.h>
#include <vtkTetFlipOptimizer.h>
#include <vtkVoxelMedialAxisDensity.h>

#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkDataObject.h>
#include <vtkDataSetAttributes.h>
#include <vtkDemandDrivenPipeline.h>
#include <vtkFieldData.h>
#include <vtkImageData.h>
#include <vtkLogger.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkSmartPointer.h>
#include <vtkStringArray.h>
#include <vtkUnstructuredGrid.h>

#include <malloc.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace
{
using namespace voxeltet::cli;

/// User + system time of the process so far (all threads), seconds.
double CpuSeconds()
{
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_utime.tv_sec + usage.ru_stime.tv_sec +
         1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

/// The process's peak resident memory so far, MiB: VmHWM (PeakMemoryKiB), which starts afresh
/// at exec. Not ru_maxrss: after fork + exec that also counts the parent's pages at the fork (a
/// CLI started by a large process, a benchmark driver or pvpython, reported the parent's size).
/// ru_maxrss where /proc is missing.
double PeakMemoryMiB()
{
  long kib = voxeltet::PeakMemoryKiB();
  if (kib <= 0)
  {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    kib = usage.ru_maxrss;
  }
  return static_cast<double>(kib) / 1024.0;
}

/// Runs one filter with the progress bar; false when it reported an error or gave no data.
bool RunStage(vtkAlgorithm* filter,
  Stage stage,
  voxeltet::ProgressBar* bar,
  voxeltet::MessageWindow* messages,
  int index,
  int count)
{
  char label[64];
  std::snprintf(label, sizeof(label), "[%d/%d] %-10s", index, count, Info(stage).Name);
  bar->SetStage(label);
  bar->Watch(filter);
  messages->ClearErrors();
  const auto start = std::chrono::steady_clock::now();
  const double cpuStart = CpuSeconds();
  filter->Update();
  const double seconds =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double cpu = CpuSeconds() - cpuStart;
  auto* data = vtkDataSet::SafeDownCast(filter->GetOutputDataObject(0));
  if (messages->HasError() || !data || data->GetNumberOfPoints() == 0)
  {
    std::cerr << "voxeltet: the " << Info(stage).Name << " stage failed"
              << (messages->HasError() ? ": " + messages->GetFirstError() : "") << "\n";
    return false;
  }
  // The CPU time of all threads (on a loaded machine the wall time is not the stage's cost) and
  // the process's peak resident memory so far.
  std::fprintf(stdout,
    "%s: %.3f s (cpu %.3f s), peak memory %.0f MiB\n",
    Info(stage).Name,
    seconds,
    cpu,
    PeakMemoryMiB());
  return true;
}

void SelectLabelArray(vtkAlgorithm* filter, const Settings& s)
{
  if (!s.LabelArray.empty())
  {
    filter->SetInputArrayToProcess(
      0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_POINTS_THEN_CELLS, s.LabelArray.c_str());
  }
}

/// The array the filters will read: --label-array (points, then cells) or the active
/// scalars (points, then cells); association set to vtkDataObject::FIELD_ASSOCIATION_*.
vtkDataArray* FindLabelArray(vtkImageData* image, const Settings& s, int& association)
{
  vtkDataArray* array = s.LabelArray.empty()
                          ? image->GetPointData()->GetScalars()
                          : image->GetPointData()->GetArray(s.LabelArray.c_str());
  association = vtkDataObject::FIELD_ASSOCIATION_POINTS;
  if (!array)
  {
    array = s.LabelArray.empty() ? image->GetCellData()->GetScalars()
                                 : image->GetCellData()->GetArray(s.LabelArray.c_str());
    association = vtkDataObject::FIELD_ASSOCIATION_CELLS;
  }
  return array;
}

/// Checks the label array of the volume before anything runs (exit code 3 otherwise): it
/// exists, has one value per voxel, no NaN or infinity, and the domain (labels other than
/// the background, or values >= the iso-value) is not empty.
bool CheckLabelArray(vtkImageData* image,
  const Settings& s,
  vtkVoxelMedialAxisDensity* density,
  std::string& error)
{
  int association = 0;
  vtkDataArray* array = FindLabelArray(image, s, association);
  if (!array)
  {
    error = s.LabelArray.empty()
              ? "the input has no scalars: name the label array with --label-array"
              : "the input has no array named '" + s.LabelArray + "'";
    return false;
  }
  const std::string name = array->GetName() ? array->GetName() : "scalars";
  if (array->GetNumberOfComponents() != 1)
  {
    error = "the array '" + name + "' has " + std::to_string(array->GetNumberOfComponents()) +
            " components: a label or grey-value image has one";
    return false;
  }
  const vtkIdType expected = association == vtkDataObject::FIELD_ASSOCIATION_POINTS
                               ? image->GetNumberOfPoints()
                               : image->GetNumberOfCells();
  if (array->GetNumberOfTuples() != expected)
  {
    error = "the array '" + name + "' has " + std::to_string(array->GetNumberOfTuples()) +
            " values for " + std::to_string(expected) + " voxels";
    return false;
  }
  const int type = array->GetDataType();
  if (type == VTK_FLOAT || type == VTK_DOUBLE)
  {
    for (vtkIdType i = 0; i < expected; ++i)
    {
      const double v = array->GetComponent(i, 0);
      if (!std::isfinite(v))
      {
        int dims[3];
        image->GetDimensions(dims);
        const int nx = association == vtkDataObject::FIELD_ASSOCIATION_POINTS
                         ? dims[0]
                         : std::max(1, dims[0] - 1);
        const int ny = association == vtkDataObject::FIELD_ASSOCIATION_POINTS
                         ? dims[1]
                         : std::max(1, dims[1] - 1);
        std::ostringstream where;
        where << "the array '" << name << "' holds " << v << " at voxel (" << i % nx << ", "
              << (i / nx) % ny << ", " << i / (static_cast<vtkIdType>(nx) * ny)
              << "): every value must be finite";
        error = where.str();
        return false;
      }
    }
  }
  double range[2];
  array->GetRange(range, 0);
  std::ostringstream why;
  if (density->GetUseIsoValue())
  {
    if (range[1] < density->GetIsoValue())
    {
      why << "no voxel has a value >= the iso-value " << density->GetIsoValue()
          << " (the values of '" << name << "' are in [" << range[0] << ", " << range[1]
          << "]): the domain is empty";
      error = why.str();
      return false;
    }
  }
  else if (range[0] == range[1] && range[0] == static_cast<double>(density->GetBackgroundLabel()))
  {
    why << "every voxel has the background label " << density->GetBackgroundLabel()
        << ": the domain is empty (another --background-label, or --use-iso-value for a "
           "grey-value image?)";
    error = why.str();
    return false;
  }
  return true;
}

void PrintClusteringSummary(vtkDiscreteCVDClustering* clustering)
{
  vtkImageData* out = clustering->GetOutput(0);
  vtkDataArray* ids = out->GetPointData()->GetArray(voxeltet::ArrayNames::ClusterId);
  ids = ids ? ids : out->GetCellData()->GetArray(voxeltet::ArrayNames::ClusterId);
  const auto sites = vtkDataSet::SafeDownCast(clustering->GetOutputDataObject(1));
  std::cout << "clustering: " << (sites ? sites->GetNumberOfPoints() : 0) << " clusters, "
            << clustering->GetLastNumberOfPasses() << " passes, energy "
            << clustering->GetLastEnergy() << (ids ? "" : " (no ClusterId array!)") << "\n";
  std::cout << clustering->GetLastLevelReport();
}

/// The optimizer's FlipKinds / FlipCounts field data as "optimizer: 2-3 12, 3-2 4, ...".
void PrintFlipCounts(vtkDataObject* mesh)
{
  vtkFieldData* fd = mesh->GetFieldData();
  auto* kinds = vtkStringArray::SafeDownCast(fd->GetAbstractArray(voxeltet::ArrayNames::FlipKinds));
  vtkDataArray* counts = fd->GetArray(voxeltet::ArrayNames::FlipCounts);
  if (!kinds || !counts || kinds->GetNumberOfValues() != counts->GetNumberOfTuples())
  {
    return;
  }
  std::cout << "optimizer flips:";
  for (vtkIdType i = 0; i < kinds->GetNumberOfValues(); ++i)
  {
    std::cout << (i ? ", " : " ") << kinds->GetValue(i) << " " << counts->GetTuple1(i);
  }
  std::cout << "\n";
  vtkDataArray* moves = fd->GetArray("VolumeBalanceMoves");
  vtkDataArray* error = fd->GetArray("VolumeBalanceError");
  if (moves && error && error->GetNumberOfTuples() == 2 && moves->GetTuple1(0) > 0)
  {
    std::cout << "volume balance: " << moves->GetTuple1(0)
              << " vertices moved, median label volume error against the voxels "
              << 100 * error->GetTuple1(0) << " % -> " << 100 * error->GetTuple1(1) << " %\n";
  }
}

/// Reports, writes and checks the mesh (exit code 1 if invalid or not written); with `clustered`
/// (the image the mesh came from), also its agreement with the image's labels: from the mesh's
/// field data, else measured here when the image is the clustering's (has ClusterId).
int FinishMesh(vtkUnstructuredGrid* grid, const Settings& s, vtkImageData* clustered = nullptr)
{
  voxeltet::TetMesh mesh;
  std::vector<long long> labelValues;
  std::string error;
  if (!voxeltet::FromUnstructuredGrid(grid, mesh, labelValues, error))
  {
    std::cerr << "voxeltet: the result is not a tet mesh: " << error << "\n";
    return Failed;
  }
  const voxeltet::ValidityReport validity = voxeltet::CheckTetMesh(mesh);
  voxeltet::PrintMeshReport(
    std::cout, mesh, labelValues, voxeltet::SummarizeQuality(mesh), validity);
  // The stage that made the mesh (dual, or the optimizer with the image) measured its agreement
  // already: printed from its field data, measured here only when it is missing.
  voxeltet::MeshLabelAgreement agreement;
  std::vector<long long> gridLabels;
  voxeltet::LabelGrid labels;
  std::vector<std::int32_t> clusterId;
  std::vector<voxeltet::ClusterSite> sites;
  if (clustered && voxeltet::ReadLabelAgreement(grid->GetFieldData(), agreement, gridLabels))
  {
    voxeltet::PrintLabelAgreement(std::cout, agreement, gridLabels);
  }
  else if (clustered &&
           voxeltet::ReadClustering(clustered, nullptr, labels, clusterId, sites, error))
  {
    voxeltet::PrintLabelAgreement(
      std::cout, voxeltet::MeasureLabelAgreement(labels, mesh, labelValues, 0), labels.LabelValues);
  }
  int code = Success;
  for (const std::string& out : s.Outputs)
  {
    if (!voxeltet::WriteMesh(out, grid, mesh, labelValues, s.Output, error))
    {
      std::cerr << "voxeltet: " << error << "\n";
      code = Failed;
      continue;
    }
    std::cout << "wrote " << out << "\n";
  }
  if (!s.Output.Surfaces.empty())
  {
    if (voxeltet::WriteSurfaces(s.Output.Surfaces, mesh, labelValues, s.Output, error))
    {
      std::cout << "wrote " << s.Output.Surfaces << "\n";
    }
    else
    {
      std::cerr << "voxeltet: " << error << "\n";
      code = Failed;
    }
  }
  if (!validity.Valid())
  {
    std::cerr << "voxeltet: the mesh is INVALID (see the validity line above)\n";
    code = Failed;
  }
  return code;
}

int FinishImage(vtkImageData* image, const Settings& s)
{
  int code = Success;
  for (const std::string& out : s.Outputs)
  {
    std::string error;
    if (!voxeltet::WriteImage(out, image, error))
    {
      std::cerr << "voxeltet: " << error << "\n";
      code = Failed;
      continue;
    }
    std::cout << "wrote " << out << "\n";
  }
  return code;
}

/// A stage's output cut from its filter: a shallow copy for the next stage (SetInputData, so that
/// nothing upstream runs again), the filter's own output released. An array then lives only as
/// long as a copy that still holds it (the CLI drops each one once no later stage reads it).
template<typename T>
vtkSmartPointer<T> Detach(vtkAlgorithm* filter, int port = 0)
{
  vtkDataObject* output = filter->GetOutputDataObject(port);
  auto copy = vtkSmartPointer<T>::New();
  copy->ShallowCopy(output);
  output->ReleaseData();
  return copy;
}

void RemoveVoxelArray(vtkImageData* image, const char* name)
{
  image->GetPointData()->RemoveArray(name);
  image->GetCellData()->RemoveArray(name);
}

/// The mesh stages after the clustering: dual, then the optimizer, up to s.LastStage. clustered:
/// the clustering's image (labels, ClusterId, VoxelClass), dropped once the dual has read it;
/// image: the input volume, whose labels (or grey values) the optimizer reads.
int MeshClusters(Chain& chain,
  vtkSmartPointer<vtkImageData> clustered,
  vtkImageData* image,
  const Settings& s,
  voxeltet::ProgressBar* bar,
  voxeltet::MessageWindow* messages,
  int index,
  int count)
{
  chain.Dual->SetInputData(clustered);
  if (s.LastStage != Stage::Dual)
  {
    // The dual reads neither VoxelClass nor, after it, does anything else, and the clustered
    // image is released after the dual: it may take ClusterId's storage instead of copying it
    // (the sphere 200^3 N 36000: the dual stage's own peak 194 -> 156 MiB).
    RemoveVoxelArray(clustered, voxeltet::ArrayNames::VoxelClass);
    vtkDemandDrivenPipeline::SafeDownCast(chain.Dual->GetInputAlgorithm()->GetExecutive())
      ->SetReleaseDataFlag(0, 1);
  }
  if (!RunStage(chain.Dual, Stage::Dual, bar, messages, index, count))
  {
    return Failed;
  }
  std::cout << "dual: agreement with the discrete dual " << chain.Dual->GetLastDualAgreement()
            << ", misplaced voxel fraction " << chain.Dual->GetLastMisplacedVoxelFraction()
            << ", fallback repairs " << chain.Dual->GetLastFallbackRepairs() << "\n";
  if (s.LastStage == Stage::Dual)
  {
    return FinishMesh(chain.Dual->GetOutput(), s, clustered);
  }
  // The optimizer needs the labels only: the cluster ids (4 bytes per image voxel) are freed
  // before it runs.
  const vtkSmartPointer<vtkUnstructuredGrid> dualMesh = Detach<vtkUnstructuredGrid>(chain.Dual);
  chain.Dual->SetInputData(nullptr);
  clustered = nullptr;
  chain.Optimizer->SetInputData(dualMesh);
  // The input volume still has the labels, or the grey values of UseIsoValue: they drive the
  // boundary enhancement and the surface fit's target (Algorithm.md section 5.1).
  chain.Optimizer->SetInputData(1, image);
  if (!s.LabelArray.empty())
  {
    chain.Optimizer->SetInputArrayToProcess(
      0, 1, 0, vtkDataObject::FIELD_ASSOCIATION_POINTS_THEN_CELLS, s.LabelArray.c_str());
  }
  else // the image's active scalars, as for the other stages
  {
    chain.Optimizer->SetInputArrayToProcess(
      0, 1, 0, vtkDataObject::FIELD_ASSOCIATION_POINTS_THEN_CELLS, vtkDataSetAttributes::SCALARS);
  }
  if (!RunStage(chain.Optimizer, Stage::Optimizer, bar, messages, index + 1, count))
  {
    return Failed;
  }
  PrintFlipCounts(chain.Optimizer->GetOutput());
  return FinishMesh(chain.Optimizer->GetOutput(), s, image);
}

/// The chain from a volume: density, clustering, then the mesh stages, up to s.LastStage. Each
/// stage reads a detached copy of the one before, so that each per-voxel array is freed once
/// no later stage needs it (the density's Density after the clustering, which keeps its own
/// copy of it).
int MeshVolume(vtkImageData* image,
  Chain& chain,
  const Settings& s,
  voxeltet::ProgressBar* bar,
  voxeltet::MessageWindow* messages)
{
  const int count = static_cast<int>(s.LastStage) + 1;
  chain.Density->SetInputData(image);
  SelectLabelArray(chain.Density, s);
  if (!RunStage(chain.Density, Stage::Density, bar, messages, 1, count))
  {
    return Failed;
  }
  std::cout << "density: " << chain.Density->GetLastNumberOfMedialVoxels() << " medial voxels, "
            << chain.Density->GetLastNumberOfSizingRounds() << " sizing rounds\n";
  if (s.LastStage == Stage::Density)
  {
    return FinishImage(chain.Density->GetOutput(), s);
  }
  // The clustering reads the labels and Density only (the feature arrays of
  // --output-feature-arrays are not kept for it).
  vtkSmartPointer<vtkImageData> density = Detach<vtkImageData>(chain.Density);
  chain.Density->SetInputData(nullptr);
  for (const char* name : { voxeltet::ArrayNames::Distance,
         voxeltet::ArrayNames::MedialAxis,
         voxeltet::ArrayNames::LocalFeatureSize,
         voxeltet::ArrayNames::Size })
  {
    RemoveVoxelArray(density, name);
  }
  chain.Clustering->SetInputData(density);
  if (s.LastStage != Stage::Clustering)
  {
    // The density image is released after the clustering: it may take the Density array's
    // storage instead of copying it (4 bytes per voxel off the stage's peak).
    vtkDemandDrivenPipeline::SafeDownCast(chain.Clustering->GetInputAlgorithm()->GetExecutive())
      ->SetReleaseDataFlag(0, 1);
  }
  SelectLabelArray(chain.Clustering, s);
  if (!RunStage(chain.Clustering, Stage::Clustering, bar, messages, 2, count))
  {
    return Failed;
  }
  PrintClusteringSummary(chain.Clustering);
  if (s.LastStage == Stage::Clustering)
  {
    return FinishImage(chain.Clustering->GetOutput(0), s);
  }
  // The dual reads the labels, ClusterId, VoxelClass and the sites' field data, not Density.
  vtkSmartPointer<vtkImageData> clustered = Detach<vtkImageData>(chain.Clustering);
  chain.Clustering->SetInputData(nullptr);
  density = nullptr;
  RemoveVoxelArray(clustered, voxeltet::ArrayNames::Density);
  return MeshClusters(chain, std::move(clustered), image, s, bar, messages, 3, count);
}

/// A tet mesh as input: optimise it (unless --stage dual),
/// then report and convert.
int MeshGrid(vtkUnstructuredGrid* grid,
  Chain& chain,
  const Settings& s,
  voxeltet::ProgressBar* bar,
  voxeltet::MessageWindow* messages)
{
  if (!s.StageGiven || s.LastStage == Stage::Optimizer)
  {
    chain.Optimizer->SetInputData(grid);
    if (!RunStage(chain.Optimizer, Stage::Optimizer, bar, messages, 1, 1))
    {
      return Failed;
    }
    PrintFlipCounts(chain.Optimizer->GetOutput());
    return FinishMesh(chain.Optimizer->GetOutput(), s);
  }
  std::cout << "input is a mesh: converting it without optimisation\n";
  return FinishMesh(grid, s);
}
} // namespace

int main(int argc, char* argv[])
{
  // Per-voxel arrays (megabytes) always in their own mappings, returned to the system when
  // freed: glibc's default threshold rises to the size of a freed mapping (up to 32 MiB), and
  // the stages' later arrays of that size then stay in the heap after they are freed (the
  // process peak grows stage by stage).
  mallopt(M_MMAP_THRESHOLD, 1 << 20);
  vtkNew<voxeltet::MessageWindow> messages;
  vtkOutputWindow::SetInstance(messages);
  vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF); // messages has them already
  Settings settings;
  Chain chain;
  voxeltet::CommandLine cli;
  AddOptions(cli, settings, chain);
  std::string error;
  if (!cli.Parse(argc, argv, error))
  {
    std::cerr << "voxeltet: " << error << "\n";
    return BadCommandLine;
  }
  if (settings.Help)
  {
    PrintUsage(cli);
    return Success;
  }
  if (!cli.WasGiven("number-of-vertices"))
  {
    // The density predicts the vertex budget of the clustering unless told otherwise.
    chain.Density->SetNumberOfVertices(chain.Clustering->GetNumberOfClusters());
  }
  voxeltet::InputData input;
  if (!ValidateSettings(cli, settings, error) || !ValidateFilterOptions(cli, chain, error))
  {
    std::cerr << "voxeltet: " << error << "\n";
    return BadCommandLine;
  }
  messages->SetQuietErrors(true);
  if (!voxeltet::ReadInput(cli.Positional[0], input, error) ||
      (input.Image && !CheckLabelArray(input.Image, settings, chain.Density, error)))
  {
    std::cerr << "voxeltet: cannot read the input: " << error << "\n";
    return UnreadableInput;
  }
  messages->SetQuietErrors(false);
  if (!ValidateOutputs(settings, input.Mesh != nullptr, error) ||
      !voxeltet::CheckInputLabelsFitTags(
        input.Mesh ? static_cast<vtkDataSet*>(input.Mesh) : static_cast<vtkDataSet*>(input.Image),
        settings.LabelArray,
        chain.Density->GetBackgroundLabel(),
        chain.Density->GetUseIsoValue(),
        settings.Outputs,
        settings.Output,
        error))
  {
    std::cerr << "voxeltet: " << error << "\n";
    return BadCommandLine;
  }
  std::cout << "input: " << cli.Positional[0] << " (" << input.Format
            << (input.Frame.empty() ? "" : ", coordinates " + input.Frame) << ")\n";
  vtkNew<voxeltet::ProgressBar> bar;
  bar->SetQuiet(settings.Quiet);
  if (input.Mesh)
  {
    return MeshGrid(input.Mesh, chain, settings, bar, messages);
  }
  return MeshVolume(input.Image, chain, settings, bar, messages);
}
