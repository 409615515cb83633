// voxeltet: the command-line mesher. Reads a labeled volume, runs the VoxelTet chain
//   vtkVoxelMedialAxisDensity -> vtkDiscreteCVDClustering -> vtkCVDDualTetrahedralizer ->
//   vtkTetFlipOptimizer
// (up to --stage), writes the mesh and prints its quality and validity.
//
// Exit codes: 0 success; 1 meshing failed, the mesh is invalid or an output failed to write;
// 2 bad command line (including outputs that cannot be written, checked before meshing);
// 3 unreadable input.
#include "CommandLine.h"
#include "FilterOptions.h"
#include "MeshOutput.h"
#include "MeshReport.h"
#include "Observers.h"
#include "VolumeIO.h"

#include "Adapters/ClusteringAdapter.h"
#include "Adapters/MeshAdapter.h"
#include "Common/ArrayNames.h"
#include "Common/MeshValidity.h"
#include "Common/TetQuality.h"

#include <vtkCVDDualTetrahedralizer.h>
#include <vtkDiscreteCVDClustering.h>
#include <vtkTetFlipOptimizer.h>
#include <vtkVoxelMedialAxisDensity.h>

#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkDataObject.h>
#include <vtkDataSetAttributes.h>
#include <vtkFieldData.h>
#include <vtkImageData.h>
#include <vtkLogger.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkSmartPointer.h>
#include <vtkStringArray.h>
#include <vtkUnstructuredGrid.h>

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace
{
enum ExitCode
{
  Success = 0,
  Failed = 1,
  BadCommandLine = 2,
  UnreadableInput = 3
};

/// The stages in chain order; --stage names the last one to run.
enum class Stage
{
  Density = 0,
  Clustering = 1,
  Dual = 2,
  Optimizer = 3
};
struct StageInfo
{
  const char* Name;
  bool MakesMesh;
};
const StageInfo Stages[4] = { { "density", false },
  { "clustering", false },
  { "dual", true },
  { "optimizer", true } };

const StageInfo& Info(Stage s)
{
  return Stages[static_cast<int>(s)];
}

/// Options of the tool itself (the filters' options are bound to the filters).
struct Settings
{
  std::vector<std::string> Outputs;
  voxeltet::OutputOptions Output; // --scale, --surfaces (MeshOutput.h)
  std::string LabelArray;
  Stage LastStage = Stage::Optimizer;
  bool StageGiven = false;
  bool Quiet = false;
  bool Help = false;
};

/// The filters of the chain, configured by the options before anything runs.
struct Chain
{
  vtkNew<vtkVoxelMedialAxisDensity> Density;
  vtkNew<vtkDiscreteCVDClustering> Clustering;
  vtkNew<vtkCVDDualTetrahedralizer> Dual;
  vtkNew<vtkTetFlipOptimizer> Optimizer;
};

void AddGeneralOptions(voxeltet::CommandLine& cli, Settings& s)
{
  const std::string g = "General";
  cli.Add({ "output",
    'o',
    g,
    "output file, repeatable; format from the extension: " + voxeltet::OutputFormatList(),
    "FILE",
    nullptr,
    [&s](const std::string& v, std::string&)
    {
      s.Outputs.push_back(v);
      return true;
    } });
  cli.Add({ "stage",
    0,
    g,
    "last stage to run: density, clustering, dual or optimizer; for a mesh input, dual = "
    "check and convert only",
    "NAME",
    [] { return std::string(Info(Stage::Optimizer).Name); },
    [&s](const std::string& v, std::string& error)
    {
      for (int i = 0; i < 4; ++i)
      {
        if (v == Stages[i].Name)
        {
          s.LastStage = static_cast<Stage>(i);
          s.StageGiven = true;
          return true;
        }
      }
      error = "expected density, clustering, dual or optimizer";
      return false;
    } });
  cli.Add({ "label-array",
    0,
    g,
    "the label array of the input (point or cell data; none: the active scalars), for every "
    "stage (the filters' LabelArray, the optimizer's LabelArrayName)",
    "NAME",
    [&s] { return s.LabelArray.empty() ? std::string("none") : s.LabelArray; },
    [&s](const std::string& v, std::string&)
    {
      s.LabelArray = v;
      return true;
    } });
  cli.Add({ "quiet",
    'q',
    g,
    "no progress bar (flag)",
    "",
    nullptr,
    [&s](const std::string&, std::string&)
    {
      s.Quiet = true;
      return true;
    } });
  cli.Add({ "help",
    'h',
    g,
    "print this help and exit (flag)",
    "",
    nullptr,
    [&s](const std::string&, std::string&)
    {
      s.Help = true;
      return true;
    } });
  voxeltet::AddOutputOptions(cli, s.Output);
}

/// One option for the three stages that read the image (same name: it sets all three).
const char* const CropHelp = "density, clustering and dual work on the domain's bounding box "
                             "(+ 8 voxels) only; off: on the whole image";

void AddDensityOptions(voxeltet::CommandLine& cli, vtkVoxelMedialAxisDensity* f)
{
  const std::string g = "Density (vtkVoxelMedialAxisDensity)";
  VOXELTET_POSITIVE_REAL_OPTION(cli,
    g,
    f,
    Gradation,
    "gradation K of the sizing field: h grows by at most K per unit length (must be > 0)");
  VOXELTET_CLAMPED_REAL_OPTION(
    cli, g, f, MinimumSize, "lower clamp of the size h, physical units (0: the voxel size)");
  VOXELTET_CLAMPED_REAL_OPTION(
    cli, g, f, MaximumSize, "upper clamp of the size h, physical units (0: none)");
  VOXELTET_BOOL_OPTION(cli, g, f, Uniform, "uniform density instead of the medial-axis sizing");
  VOXELTET_CLAMPED_REAL_OPTION(
    cli, g, f, MedialAxisPruning, "medial axis pruning angle, degrees (0: no pruning)");
  VOXELTET_CLAMPED_INT_OPTION(
    cli, g, f, NumberOfVertices, 0, "vertex count the density predicts (not given: follows -n)");
  VOXELTET_STRING_OPTION(
    cli, g, f, UserDensityArrayName, "painted density array that multiplies the density");
  VOXELTET_INT_OPTION(cli, g, f, BackgroundLabel, "label outside the domain");
  VOXELTET_BOOL_OPTION(cli, g, f, UseIsoValue, "grey-value image: domain where value >= iso");
  VOXELTET_REAL_OPTION(cli, g, f, IsoValue, "threshold used with --use-iso-value");
  VOXELTET_CLAMPED_INT_OPTION(
    cli, g, f, NumberOfThreads, 0, "threads, 0 = all cores (the result does not depend on it)");
  VOXELTET_BOOL_OPTION(cli, g, f, CropToDomain, CropHelp);
  VOXELTET_BOOL_OPTION(cli,
    g,
    f,
    OutputFeatureArrays,
    "also output Distance, MedialAxis, LocalFeatureSize and Size (--stage density)");
}

void AddClusteringOptions(voxeltet::CommandLine& cli, vtkDiscreteCVDClustering* f)
{
  const std::string g = "Clustering (vtkDiscreteCVDClustering)";
  VOXELTET_CLAMPED_INT_OPTION(cli,
    g,
    f,
    NumberOfClusters,
    'n',
    "vertex budget N: number of clusters = mesh vertices (clamped to the domain voxels)");
  VOXELTET_CLAMPED_INT_OPTION(
    cli, g, f, MaximumNumberOfPasses, 0, "budget of swap passes (per level)");
  VOXELTET_CLAMPED_REAL_OPTION(cli,
    g,
    f,
    EnergyTolerance,
    "a level ends when its energy decreased by at most this fraction over 5 passes (0: never)");
  VOXELTET_CLAMPED_INT_OPTION(cli, g, f, Seed, 0, "seed of the random initialisation");
  VOXELTET_BOOL_OPTION(cli,
    g,
    f,
    ConstrainBoundarySites,
    "sites of boundary clusters on the label boundaries (paper eq. 11)");
  VOXELTET_BOOL_OPTION(
    cli, g, f, KeepAllComponents, "every connected component gets a site, however small");
  VOXELTET_INT_OPTION(cli, g, f, BackgroundLabel, "label outside the domain");
  VOXELTET_BOOL_OPTION(cli, g, f, UseIsoValue, "grey-value image: domain where value >= iso");
  VOXELTET_REAL_OPTION(cli, g, f, IsoValue, "threshold used with --use-iso-value");
  VOXELTET_STRING_OPTION(cli,
    g,
    f,
    DensityArrayName,
    "per-voxel density array (none: Density if present, else uniform)");
  VOXELTET_CLAMPED_INT_OPTION(
    cli, g, f, NumberOfThreads, 0, "threads, 0 = all cores (the result does not depend on it)");
  VOXELTET_BOOL_OPTION(cli, g, f, CropToDomain, CropHelp);
}

void AddDualOptions(voxeltet::CommandLine& cli, vtkCVDDualTetrahedralizer* f)
{
  const std::string g = "Dual (vtkCVDDualTetrahedralizer)";
  VOXELTET_CLAMPED_INT_OPTION(
    cli, g, f, MaximumRepairVisits, 0, "local manifold repairs at one vertex before the fallback");
  VOXELTET_CLAMPED_REAL_OPTION_AS(cli,
    g,
    f,
    BoundarySliverAngle,
    DualBoundarySliverAngle,
    "drop flat boundary tets below this minimal dihedral angle, degrees (0 keeps them)");
  VOXELTET_BOOL_OPTION(
    cli, g, f, ComputeDualAgreement, "measure the agreement with the discrete dual");
  VOXELTET_CLAMPED_INT_OPTION(
    cli, g, f, NumberOfThreads, 0, "threads, 0 = all cores (the result does not depend on it)");
  VOXELTET_BOOL_OPTION(cli, g, f, CropToDomain, CropHelp);
}

/// The optimizer's queue and flip options.
void AddOptimizerOptions(voxeltet::CommandLine& cli, vtkTetFlipOptimizer* f)
{
  const std::string g = "Optimizer (vtkTetFlipOptimizer)";
  VOXELTET_CLAMPED_INT_OPTION(cli,
    g,
    f,
    QualityMeasure,
    0,
    "quality driving the flips: 0 min dihedral (Q1), 1 radius ratio (Q3), 2 mean ratio (Q4)");
  VOXELTET_CLAMPED_REAL_OPTION(cli,
    g,
    f,
    TargetQuality,
    "tets below this quality are worked on (degrees for Q1, else a ratio)");
  VOXELTET_CLAMPED_INT_OPTION(
    cli, g, f, MaximumNumberOfIterations, 0, "budget of queue pops per flip pass");
  VOXELTET_CLAMPED_REAL_OPTION(cli,
    g,
    f,
    WorkPerTet,
    "queue pops of the whole run per input tet (+ 1000): the bound on its time");
  VOXELTET_BOOL_OPTION(cli, g, f, InteriorFlips, "2-3, 3-2, 4-4, edge removal, 5-4 flips");
  VOXELTET_BOOL_OPTION(
    cli, g, f, BoundaryFlips, "2-2 / 4-4 flips on coplanar boundary and interface faces");
  VOXELTET_CLAMPED_REAL_OPTION(cli,
    g,
    f,
    CoplanarityTolerance,
    "angle (degrees) up to which interface faces count as coplanar (0: exact, volumes kept)");
  VOXELTET_CLAMPED_INT_OPTION(
    cli, g, f, MaximumRingSize, 0, "largest number of tets around an edge for edge removal");
  VOXELTET_BOOL_OPTION(cli,
    g,
    f,
    RemoveBoundarySlivers,
    "remove a flat tet (or a thin lens of them) on the curved boundary when nothing else "
    "raises it");
  VOXELTET_CLAMPED_REAL_OPTION(
    cli, g, f, BoundarySliverAngle, "largest surface turn such a removal may cause, degrees");
  VOXELTET_BOOL_OPTION(cli,
    g,
    f,
    RelabelInterfaceSlivers,
    "give a flat tet between materials that nothing else raises to its neighbour material");
}

/// The optimizer's smoothing, boundary enhancement, surface fit and image options, listed after
/// its flip options (the same group in the help).
void AddOptimizerSmoothingOptions(voxeltet::CommandLine& cli, vtkTetFlipOptimizer* f)
{
  const std::string g = "Optimizer (vtkTetFlipOptimizer)";
  VOXELTET_BOOL_OPTION(cli, g, f, Smoothing, "optimisation-based vertex smoothing");
  VOXELTET_BOOL_OPTION(cli,
    g,
    f,
    SmoothBoundaryVertices,
    "with smoothing, curved boundary and interface vertices slide on the input's surface");
  VOXELTET_BOOL_OPTION(cli,
    g,
    f,
    SmoothCurveVertices,
    "with smoothing, junction-curve vertices slide along the input's curve (corners stay)");
  VOXELTET_CLAMPED_REAL_OPTION(cli,
    g,
    f,
    MaximumNormalDeviation,
    "largest angle of a surface face around a sliding curve vertex from its interface's "
    "normal, degrees");
  VOXELTET_CLAMPED_INT_OPTION(
    cli, g, f, NumberOfSmoothingPasses, 0, "rounds of flips + smoothing after the first");
  VOXELTET_CLAMPED_INT_OPTION(
    cli, g, f, NumberOfThreads, 0, "threads, 0 = all cores (the result does not depend on it)");
  VOXELTET_BOOL_OPTION(cli,
    g,
    f,
    BoundaryEnhancement,
    "flips that reduce the voxels covered by tets of another label (paper 4.2.3)");
  VOXELTET_BOOL_OPTION(cli,
    g,
    f,
    FitSurface,
    "boundary and interface vertices onto the smooth sub-voxel surface of the labels (of a "
    "grey image: its iso-surface)");
  VOXELTET_CLAMPED_REAL_OPTION(cli,
    g,
    f,
    SurfaceSmoothingScale,
    "Gaussian standard deviation (voxels) smoothing the labels into that surface");
  VOXELTET_INT_OPTION(cli, g, f, BackgroundLabel, "label outside the domain");
  VOXELTET_BOOL_OPTION(cli, g, f, UseIsoValue, "grey-value image: domain where value >= iso");
  VOXELTET_REAL_OPTION(cli, g, f, IsoValue, "threshold used with --use-iso-value");
}

void PrintUsage(const voxeltet::CommandLine& cli)
{
  std::cout << "usage: voxeltet INPUT -n VERTICES -o OUTPUT [-o OUTPUT ...] [options]\n\n"
               "Tetrahedral mesh of a labeled volume by discrete centroidal Voronoi clustering\n"
               "(Dardenne, Valette et al. 2009). INPUT: .vti, .mha/.mhd, .nrrd/.nhdr,\n"
               ".nii/.nii.gz, .inr/.inr.gz, .dcm, a DICOM series folder, .vtk (image), or a tet\n"
               "mesh (.vtu, .vtk) to optimise and convert. The mesh is in the image's physical\n"
               "coordinates, unconverted (NIfTI: RAS from the sform/qform; MetaImage, DICOM:\n"
               "LPS; NRRD: its space). Options take their value as '--name value' or\n"
               "'--name=value'; [..] is the default.\n";
  cli.PrintHelp(std::cout);
  std::cout << "\nExit codes: 0 success, 1 meshing failed / invalid mesh / output not written,\n"
               "2 bad command line (unknown or unwritable output, checked before meshing),\n"
               "3 unreadable input.\n";
}

/// Checks what the options alone can tell; false with a message (exit code 2).
bool ValidateSettings(const voxeltet::CommandLine& cli, const Settings& s, std::string& error)
{
  if (cli.Positional.size() != 1)
  {
    error = cli.Positional.empty() ? "no INPUT given" : "more than one INPUT given";
    return false;
  }
  if (s.Outputs.empty())
  {
    error = "no output given (-o FILE)";
    return false;
  }
  for (const std::string& out : s.Outputs)
  {
    if (voxeltet::OutputFormatOf(out) == voxeltet::OutputFormat::Unknown)
    {
      error = "unknown output format '" + out + "' (" + voxeltet::OutputFormatList() + ")";
      return false;
    }
  }
  return true;
}

/// Checks what the filters' ranges alone cannot: options that must agree with each other.
/// False with a message (exit code 2) instead of a failure after the reading.
bool ValidateFilterOptions(const voxeltet::CommandLine& cli, const Chain& chain, std::string& error)
{
  const double minimum = chain.Density->GetMinimumSize();
  const double maximum = chain.Density->GetMaximumSize();
  if (maximum > 0 && minimum > maximum)
  {
    std::ostringstream s;
    s << "--minimum-size " << minimum << " is larger than --maximum-size " << maximum;
    error = s.str();
    return false;
  }
  if (cli.WasGiven("target-quality") &&
      chain.Optimizer->GetQualityMeasure() != vtkTetFlipOptimizer::MIN_DIHEDRAL &&
      chain.Optimizer->GetTargetQuality() > 1.0)
  {
    std::ostringstream s;
    s << "--target-quality " << chain.Optimizer->GetTargetQuality()
      << " is not a ratio: with --quality-measure " << chain.Optimizer->GetQualityMeasure()
      << " the target is in [0, 1]";
    error = s.str();
    return false;
  }
  return true;
}

/// Checks that the outputs fit what the run makes: an image for the density and clustering
/// stages, a mesh otherwise (a mesh input always makes a mesh). False: exit code 2.
bool ValidateOutputs(const Settings& s, bool meshInput, std::string& error)
{
  if (meshInput && s.StageGiven && !Info(s.LastStage).MakesMesh)
  {
    error = "the input is a mesh: --stage must be dual (convert only) or optimizer";
    return false;
  }
  const bool makesMesh = meshInput || Info(s.LastStage).MakesMesh;
  return voxeltet::CheckOutputs(s.Outputs, s.Output, makesMesh, error);
}

/// User + system time of the process so far (all threads), seconds.
double CpuSeconds()
{
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_utime.tv_sec + usage.ru_stime.tv_sec +
         1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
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
  // the process's peak resident memory so far (Linux: ru_maxrss in KiB).
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  std::fprintf(stdout,
    "%s: %.3f s (cpu %.3f s), peak memory %.0f MiB\n",
    Info(stage).Name,
    seconds,
    cpu,
    usage.ru_maxrss / 1024.0);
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
}

/// Converts, reports and writes the final mesh. Exit code 1 if invalid or not written.
/// Reports, writes and checks the mesh; with `clustered` (the clustering's output image), also
/// its agreement with the image's labels.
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

/// The mesh stages after the clustering: dual, then the optimizer, up to s.LastStage.
int MeshClusters(Chain& chain,
  const Settings& s,
  voxeltet::ProgressBar* bar,
  voxeltet::MessageWindow* messages,
  int index,
  int count)
{
  chain.Dual->SetInputConnection(chain.Clustering->GetOutputPort(0));
  if (!RunStage(chain.Dual, Stage::Dual, bar, messages, index, count))
  {
    return Failed;
  }
  std::cout << "dual: agreement with the discrete dual " << chain.Dual->GetLastDualAgreement()
            << ", misplaced voxel fraction " << chain.Dual->GetLastMisplacedVoxelFraction()
            << ", fallback repairs " << chain.Dual->GetLastFallbackRepairs() << "\n";
  if (s.LastStage == Stage::Dual)
  {
    return FinishMesh(chain.Dual->GetOutput(), s, chain.Clustering->GetOutput(0));
  }
  chain.Optimizer->SetInputConnection(chain.Dual->GetOutputPort(0));
  // The clustered image (port 1) still has the labels, or the grey values of UseIsoValue: it
  // drives the boundary enhancement and the surface fit's target (Algorithm.md section 5.1).
  chain.Optimizer->SetImageConnection(chain.Clustering->GetOutputPort(0));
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
  return FinishMesh(chain.Optimizer->GetOutput(), s, chain.Clustering->GetOutput(0));
}

/// The chain from a volume: density, clustering, then the mesh stages, up to s.LastStage.
int MeshVolume(vtkImageData* image,
  Chain& chain,
  const Settings& s,
  voxeltet::ProgressBar* bar,
  voxeltet::MessageWindow* messages)
{
  const int count = static_cast<int>(s.LastStage) + 1;
  chain.Clustering->SetInputData(image);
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
  // The clustering reads the labels and Density only: the density's other per-voxel arrays
  // (13 bytes per image voxel) are dropped before it runs instead of staying to the end.
  vtkPointData* densityPoints = chain.Density->GetOutput()->GetPointData();
  vtkCellData* densityCells = chain.Density->GetOutput()->GetCellData();
  for (const char* name : { voxeltet::ArrayNames::Distance,
         voxeltet::ArrayNames::MedialAxis,
         voxeltet::ArrayNames::LocalFeatureSize,
         voxeltet::ArrayNames::Size })
  {
    densityPoints->RemoveArray(name);
    densityCells->RemoveArray(name);
  }
  chain.Clustering->SetInputConnection(chain.Density->GetOutputPort(0));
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
  return MeshClusters(chain, s, bar, messages, 3, count);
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
  vtkNew<voxeltet::MessageWindow> messages;
  vtkOutputWindow::SetInstance(messages);
  vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF); // messages has them already
  Settings settings;
  Chain chain;
  voxeltet::CommandLine cli;
  AddGeneralOptions(cli, settings);
  AddDensityOptions(cli, chain.Density);
  AddClusteringOptions(cli, chain.Clustering);
  AddDualOptions(cli, chain.Dual);
  AddOptimizerOptions(cli, chain.Optimizer);
  AddOptimizerSmoothingOptions(cli, chain.Optimizer);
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
