// When a level's swap passes end (Documentation/Algorithm.md section 3, step 5): RunPasses runs
// SwapPass (SwapPasses.cxx) until a pass moves nothing, the energy tolerance or the site
// tolerance is met, the budget ran out or a stop is requested, and reports the progress.
#include "Clustering/LevelSteps.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace voxeltet
{
namespace cvd
{
namespace
{
/// The site tolerance's state: the sites after the last pass and each pass's motion
/// (CVDLevel::SiteMotion, a mean of squares). On real segmentations the sites creep on for tens
/// of passes, each moving them by a small fraction of their spacing, after the mesh has its
/// shape.
struct SiteSettling
{
  std::vector<Vec3> Sites;
  std::vector<double> Motion;
  /// After a pass: did the sites move by at most `tolerance` of their clusters' size per pass,
  /// root mean square over the last EnergyToleranceWindow passes?
  bool Settled(CVDLevel& level, double tolerance)
  {
    this->Motion.push_back(level.SiteMotion(this->Sites));
    if (this->Motion.size() < static_cast<std::size_t>(EnergyToleranceWindow))
    {
      return false;
    }
    double mean = 0;
    for (int k = 1; k <= EnergyToleranceWindow; ++k)
    {
      mean += this->Motion[this->Motion.size() - k];
    }
    return mean <= EnergyToleranceWindow * tolerance * tolerance;
  }
};

/// The bar's fraction from the energy gain over the window: linear in its logarithm from the
/// first gain (firstGain, set on the first call) to the tolerance, as the gain falls about
/// geometrically.
double ToleranceFraction(double gain, double tolerance, double& firstGain)
{
  firstGain = firstGain > 0 ? firstGain : gain;
  if (firstGain > tolerance && gain > 0)
  {
    return std::log(firstGain / gain) / std::log(firstGain / tolerance);
  }
  return 0;
}
} // namespace

PassOutcome RunPasses(CVDLevel& level,
  int maxPasses,
  const PassTolerances& tolerances,
  const ProgressRange& range,
  const char* phase,
  StopFlag& stop,
  std::vector<double>* energies)
{
  PassOutcome outcome;
  std::vector<double> history(1, level.TotalEnergy()); // before the passes, then after each
  double firstGain = 0, shown = 0;
  const double tolerance = tolerances.Energy;
  SiteSettling settling;
  if (tolerances.Sites > 0)
  {
    level.SiteMotion(settling.Sites);
  }
  while (outcome.Passes < maxPasses)
  {
    if (stop.Poll())
    {
      outcome.Aborted = true;
      return outcome;
    }
    ++outcome.Passes;
    const long long moves = level.SwapPass(&stop);
    if (stop.Requested()) // the pass is unfinished
    {
      outcome.Aborted = true;
      return outcome;
    }
    outcome.FirstMoves = outcome.Passes == 1 ? moves : outcome.FirstMoves;
    outcome.LastMoves = moves;
    history.push_back(level.TotalEnergy());
    if (energies)
    {
      energies->push_back(history.back());
    }
    if (moves == 0)
    {
      outcome.Converged = true;
      break;
    }
    // The site tolerance (Algorithm.md section 3, step 5): on real segmentations the sites creep
    // on for tens of passes, each moving them by a small fraction of their spacing, after the
    // mesh has its shape.
    if (tolerances.Sites > 0 && settling.Settled(level, tolerances.Sites))
    {
      outcome.Converged = true;
      outcome.BySites = true;
      break;
    }
    // The energy tolerance (Algorithm.md section 3, step 5): the moves may creep on for hundreds of
    // passes while the energy no longer changes in its first four digits.
    const double before = history[std::max(0, outcome.Passes - EnergyToleranceWindow)];
    if (tolerance > 0 && outcome.Passes >= EnergyToleranceWindow &&
        before - history.back() <= tolerance * std::abs(before))
    {
      outcome.Converged = true;
      outcome.ByTolerance = true;
      break;
    }
    // The bar follows whichever end comes first: the pass budget, or the energy gain over the
    // window falling from its first value to the tolerance (linear in its logarithm, as the
    // gain falls about geometrically), so a level that converges by the tolerance does not sit
    // at passes / budget and then jump.
    double fraction = static_cast<double>(outcome.Passes) / maxPasses;
    if (tolerance > 0 && outcome.Passes >= EnergyToleranceWindow)
    {
      const double gain = (before - history.back()) / std::max(std::abs(before), 1e-300);
      fraction = std::max(fraction, ToleranceFraction(gain, tolerance, firstGain));
    }
    fraction = std::max(shown, std::min(fraction, 0.99));
    if (std::floor(50 * fraction) > std::floor(50 * shown) || outcome.Passes % 10 == 0)
    {
      char text[96];
      std::snprintf(text, sizeof(text), "%s, pass %d", phase, outcome.Passes);
      range.Report(fraction, text);
    }
    shown = fraction;
  }
  return outcome;
}

} // namespace cvd
} // namespace voxeltet
