// The steps DiscreteCVD::Run applies to one level after its initialisation
// (Documentation/Algorithm.md section 3): the swap passes until convergence, the budget or a
// stop, and the safety net after the last level's passes. Internal to the Clustering stage
// (declared here so that the tests can drive them on a level they prepared).
#pragma once

#include "Clustering/CVDLevel.h"
#include "Common/Parallel.h"

#include <vector>

namespace voxeltet
{
namespace cvd
{
/// The passes over which the energy tolerance is measured (Documentation/Algorithm.md section 3,
/// step 5).
constexpr int EnergyToleranceWindow = 5;

struct PassOutcome
{
  int Passes = 0;            // passes started
  bool Converged = false;    // the last pass moved nothing, or the energy tolerance was met
  bool ByTolerance = false;  // Converged by the energy tolerance (moves remained)
  bool Aborted = false;      // the stop flag was set (the level is then unfinished)
  long long FirstMoves = -1; // moves of the first pass (-1: no pass)
  long long LastMoves = -1;  // moves of the last pass (-1: no pass)
};

/// The swap passes of one level until a pass moves nothing, the energy decreased by at most
/// tolerance (relative) over the last EnergyToleranceWindow passes (tolerance 0: never),
/// maxPasses ran or stop is set (polled before each pass and by the workers within it).
/// Progress over the passes goes to `range`; the total energy after each pass to `energies`
/// (may be null).
PassOutcome RunPasses(CVDLevel& level,
  int maxPasses,
  double tolerance,
  const ProgressRange& range,
  const char* phase,
  StopFlag& stop,
  std::vector<double>* energies);

/// The safety net after the passes: the moves keep the clusters connected and non-empty, so
/// RepairConnectivity normally changes nothing; when it did, up to ExtraPasses more passes (their
/// count added to outcome.Passes, their convergence replacing outcome.Converged, a stop during
/// them setting outcome.Aborted) and a last repair; `tolerance` as for RunPasses.
void RepairAfterPasses(CVDLevel& level,
  double tolerance,
  const ProgressRange& range,
  StopFlag& stop,
  std::vector<double>* energies,
  PassOutcome& outcome);
/// On level 0 after RepairAfterPasses: up to 3 rounds of CVDLevel::SpreadLabelSites, each that
/// split something followed by up to 50 passes and RepairAfterPasses (counted in outcome as
/// there).
void SpreadSites(CVDLevel& level,
  const std::vector<std::int32_t>& component,
  const std::vector<int>& minimum,
  double tolerance,
  const ProgressRange& range,
  StopFlag& stop,
  std::vector<double>* energies,
  PassOutcome& outcome);
} // namespace cvd
} // namespace voxeltet
