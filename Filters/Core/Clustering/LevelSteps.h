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

/// What ends a level's passes besides a pass without moves (0: never; Algorithm.md section 3,
/// step 5): the relative energy decrease over the window, and the sites' motion per pass
/// (CVDLevel::SiteMotion, its root mean over the window).
struct PassTolerances
{
  double Energy = 0;
  double Sites = 0;
};

struct PassOutcome
{
  int Passes = 0;            // passes started
  bool Converged = false;    // the last pass moved nothing, or a tolerance was met
  bool ByTolerance = false;  // Converged by the energy tolerance (moves remained)
  bool BySites = false;      // Converged by the site tolerance (moves remained)
  bool Aborted = false;      // the stop flag was set (the level is then unfinished)
  long long FirstMoves = -1; // moves of the first pass (-1: no pass)
  long long LastMoves = -1;  // moves of the last pass (-1: no pass)
};

/// The swap passes of one level until a pass moves nothing, the energy decreased by at most
/// tolerance.Energy (relative) over the last EnergyToleranceWindow passes, the sites moved by at
/// most tolerance.Sites of their clusters' size per pass over those passes (RMS), maxPasses ran
/// or stop is set (polled before each pass and by the workers within it).
/// Progress over the passes goes to `range`; the total energy after each pass to `energies`
/// (may be null).
PassOutcome RunPasses(CVDLevel& level,
  int maxPasses,
  const PassTolerances& tolerance,
  const ProgressRange& range,
  const char* phase,
  StopFlag& stop,
  std::vector<double>* energies);

/// The safety net after the passes: the moves keep the clusters connected and non-empty, so
/// RepairConnectivity normally changes nothing; when it did, up to ExtraPasses more passes (their
/// count added to outcome.Passes, their convergence replacing outcome.Converged, a stop during
/// them setting outcome.Aborted) and a last repair; `tolerance` as for RunPasses.
void RepairAfterPasses(CVDLevel& level,
  const PassTolerances& tolerance,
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
  const PassTolerances& tolerance,
  const ProgressRange& range,
  StopFlag& stop,
  std::vector<double>* energies,
  PassOutcome& outcome);
} // namespace cvd
} // namespace voxeltet
