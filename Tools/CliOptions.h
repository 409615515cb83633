// The command line of voxeltet (voxeltet.cxx): its exit codes, stages, settings and the chain of
// the four filters that the options configure; the options themselves (each bound to a
// setting or to a filter's Set method), the usage text and the checks that the options alone
// can make, before anything is read.
#pragma once

#include "CommandLine.h"
#include "MeshOutput.h"

#include <vtkCVDDualTetrahedralizer.h>
#include <vtkDiscreteCVDClustering.h>
#include <vtkNew.h>
#include <vtkTetFlipOptimizer.h>
#include <vtkVoxelMedialAxisDensity.h>

#include <string>
#include <vector>

namespace voxeltet
{
namespace cli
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
inline constexpr StageInfo Stages[4] = { { "density", false },
  { "clustering", false },
  { "dual", true },
  { "optimizer", true } };

inline const StageInfo& Info(Stage s)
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

/// Every option: the tool's own (bound to s) and the filters' (bound to the chain's filters).
void AddOptions(CommandLine& cli, Settings& s, Chain& chain);

/// The usage text and every option's help.
void PrintUsage(const CommandLine& cli);

/// Checks what the options alone can tell; false with a message (exit code 2).
bool ValidateSettings(const CommandLine& cli, const Settings& s, std::string& error);

/// Checks what the filters' ranges alone cannot: options that must agree with each other.
/// False with a message (exit code 2) instead of a failure after the reading.
bool ValidateFilterOptions(const CommandLine& cli, const Chain& chain, std::string& error);

/// Checks that the outputs fit what the run makes: an image for the density and clustering
/// stages, a mesh otherwise (a mesh input always makes a mesh). False: exit code 2.
bool ValidateOutputs(const Settings& s, bool meshInput, std::string& error);
} // namespace cli
} // namespace voxeltet
