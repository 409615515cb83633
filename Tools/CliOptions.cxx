// The options of voxeltet (CliOptions.h): the tool's own, then one group per filter of the chain,
// bound to the filter's clamped Set methods (FilterOptions.h), so that an option's default and
// range are the filter's.
#include "CliOptions.h"

#include "FilterOptions.h"

#include <iostream>
#include <sstream>

namespace voxeltet
{
namespace cli
{
namespace
{
void AddGeneralOptions(CommandLine& cli, Settings& s)
{
  const std::string g = "General";
  cli.Add({ "output",
    'o',
    g,
    "output file, repeatable; format from the extension: " + OutputFormatList(),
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
  AddOutputOptions(cli, s.Output);
}

/// One option for the three stages that read the image (same name: it sets all three).
const char* const CropHelp = "density, clustering and dual work on the domain's bounding box "
                             "(+ 8 voxels) only; off: on the whole image";

void AddDensityOptions(CommandLine& cli, vtkVoxelMedialAxisDensity* f)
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

void AddClusteringOptions(CommandLine& cli, vtkDiscreteCVDClustering* f)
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
  VOXELTET_CLAMPED_REAL_OPTION(cli,
    g,
    f,
    SiteTolerance,
    "a level ends when its sites moved by at most this fraction of their clusters' size per pass "
    "(RMS over 5 passes; 0: never)");
  VOXELTET_CLAMPED_REAL_OPTION(cli,
    g,
    f,
    JunctionClusterFraction,
    "where labels meet, no cluster is expected under this fraction of the mean cluster (0: the "
    "density's own sizes, for thin parts inside a thick label at a coarse N)");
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

void AddDualOptions(CommandLine& cli, vtkCVDDualTetrahedralizer* f)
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
void AddOptimizerOptions(CommandLine& cli, vtkTetFlipOptimizer* f)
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
    "give a flat tet between materials that nothing else raises to its neighbour material "
    "(with the image: also relocate one of its vertices, or contract one of its edges)");
}

/// The optimizer's smoothing, boundary enhancement, surface fit and image options, listed after
/// its flip options (the same group in the help).
void AddOptimizerSmoothingOptions(CommandLine& cli, vtkTetFlipOptimizer* f)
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
  VOXELTET_BOOL_OPTION(cli,
    g,
    f,
    BalanceVolumes,
    "after the fit, surface vertices move (at most a voxel) so that every label has the volume "
    "of its voxels");
  VOXELTET_CLAMPED_REAL_OPTION(cli,
    g,
    f,
    SurfaceSmoothingScale,
    "Gaussian standard deviation (voxels) smoothing the labels into that surface");
  VOXELTET_INT_OPTION(cli, g, f, BackgroundLabel, "label outside the domain");
  VOXELTET_BOOL_OPTION(cli, g, f, UseIsoValue, "grey-value image: domain where value >= iso");
  VOXELTET_REAL_OPTION(cli, g, f, IsoValue, "threshold used with --use-iso-value");
}
} // namespace

void AddOptions(CommandLine& cli, Settings& s, Chain& chain)
{
  AddGeneralOptions(cli, s);
  AddDensityOptions(cli, chain.Density);
  AddClusteringOptions(cli, chain.Clustering);
  AddDualOptions(cli, chain.Dual);
  AddOptimizerOptions(cli, chain.Optimizer);
  AddOptimizerSmoothingOptions(cli, chain.Optimizer);
}

void PrintUsage(const CommandLine& cli)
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

bool ValidateSettings(const CommandLine& cli, const Settings& s, std::string& error)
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
    if (OutputFormatOf(out) == OutputFormat::Unknown)
    {
      error = "unknown output format '" + out + "' (" + OutputFormatList() + ")";
      return false;
    }
  }
  return true;
}

bool ValidateFilterOptions(const CommandLine& cli, const Chain& chain, std::string& error)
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

bool ValidateOutputs(const Settings& s, bool meshInput, std::string& error)
{
  if (meshInput && s.StageGiven && !Info(s.LastStage).MakesMesh)
  {
    error = "the input is a mesh: --stage must be dual (convert only) or optimizer";
    return false;
  }
  const bool makesMesh = meshInput || Info(s.LastStage).MakesMesh;
  return CheckOutputs(s.Outputs, s.Output, makesMesh, error);
}
} // namespace cli
} // namespace voxeltet
