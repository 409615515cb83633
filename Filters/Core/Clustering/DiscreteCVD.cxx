// DiscreteCVD::Run (Documentation/Algorithm.md section 3) as a sequence of named steps:
//   1. ValidateInput        the grid, the spacing, N, the density and its maximum; N clamped
//   2. SelectComponents     the 6-connected components of the domain (FindComponents), those
//                           left out (LeaveOutComponents), the minimum of clusters of the others
//   3. BuildLevels          the clustering's density and the coarse-to-fine grids (CoarseToFine)
//   4. InitialiseLevel      per level, coarsest first: Classify, then SeedAndGrow (coarsest) or
//                           ProjectFrom (the coarser result), RepairConnectivity
//   5. RunPasses            the swap passes of the level (SwapPasses.cxx) until convergence
//   6. RepairAfterPasses    the safety net on level 0 (normally changes nothing), then
//      SpreadSites          the sites of each resolvable label component made to span it
//   7. FillResult           sites, classes and materials in world coordinates
// A stop request (Progress::ShouldStop, polled through a StopFlag by the workers of the passes)
// returns StopReason::Aborted from any step after the validation.
#include "Clustering/DiscreteCVD.h"

#include "Clustering/CVDLevel.h"
#include "Clustering/CoarseToFine.h"
#include "Clustering/LevelSteps.h"
#include "Common/Parallel.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <numeric>
#include <utility>

namespace voxeltet
{
namespace cvd
{
namespace
{
// Passes after a final repair that had to change something (normally it finds nothing).
constexpr int ExtraPasses = 10;
// Rounds of SpreadLabelSites, and the passes after each.
constexpr int SpreadRounds = 3;
constexpr int SpreadPasses = 50;
} // namespace

namespace
{
/// Extra passes after a level's own: their count added, their convergence and stop replacing
/// the level's (the last moves too, when they ran).
void AppendPasses(const PassOutcome& extra, PassOutcome& outcome)
{
  outcome.Passes += extra.Passes;
  outcome.Converged = extra.Converged;
  outcome.ByTolerance = extra.ByTolerance;
  outcome.BySites = extra.BySites;
  outcome.LastMoves = extra.Passes > 0 ? extra.LastMoves : outcome.LastMoves;
  outcome.Aborted = extra.Aborted;
}
} // namespace

void RepairAfterPasses(CVDLevel& level,
  const PassTolerances& tolerance,
  const ProgressRange& range,
  StopFlag& stop,
  std::vector<double>* energies,
  PassOutcome& outcome)
{
  if (level.RepairConnectivity(true) <= 0)
  {
    return;
  }
  const PassOutcome extra = RunPasses(
    level, ExtraPasses, tolerance, range, "Clustering: passes after repair", stop, energies);
  AppendPasses(extra, outcome);
  if (!extra.Aborted)
  {
    level.RepairConnectivity();
  }
}

void SpreadSites(CVDLevel& level,
  const std::vector<std::int32_t>& component,
  const std::vector<int>& minimum,
  const PassTolerances& tolerance,
  const ProgressRange& range,
  StopFlag& stop,
  std::vector<double>* energies,
  PassOutcome& outcome)
{
  for (int round = 0; round < SpreadRounds && !outcome.Aborted; ++round)
  {
    if (level.SpreadLabelSites(component, minimum) == 0)
    {
      return;
    }
    const PassOutcome extra = RunPasses(level,
      SpreadPasses,
      tolerance,
      range,
      "Clustering: passes after spreading sites",
      stop,
      energies);
    AppendPasses(extra, outcome);
    if (!extra.Aborted)
    {
      RepairAfterPasses(level, tolerance, range, stop, energies, outcome);
    }
  }
}
} // namespace cvd

namespace
{
ClusteringResult Failure(StopReason reason, const std::string& message)
{
  ClusteringResult result;
  result.Reason = reason;
  result.Message = message;
  return result;
}

// The 6-connected components of the domain: per voxel its component (or -1), per component
// its size, first voxel, material of the first voxel and whether it holds several materials.
struct DomainComponents
{
  std::vector<std::int32_t> Id;
  std::vector<SmallComponent> List; // KeptFromN not set here
};

DomainComponents FindComponents(const LabelGrid& grid, int threads)
{
  const std::size_t n = grid.Geometry.NumberOfVoxels();
  const cvd::VoxelGraph graph(grid.Geometry, threads);
  DomainComponents result;
  result.Id.assign(n, -1);
  std::vector<std::size_t> queue;
  for (std::size_t start = 0; start < n; ++start)
  {
    if (grid.Material[start] == Outside || result.Id[start] >= 0)
    {
      continue;
    }
    const std::int32_t id = static_cast<std::int32_t>(result.List.size());
    SmallComponent c;
    c.Material = grid.Material[start];
    c.FirstVoxel = start;
    c.Voxels = 1;
    result.Id[start] = id;
    graph.FloodFront(start,
      queue,
      [&](std::size_t, std::size_t q)
      {
        if (grid.Material[q] == Outside || result.Id[q] >= 0)
        {
          return false;
        }
        result.Id[q] = id;
        c.Mixed = c.Mixed || grid.Material[q] != c.Material;
        ++c.Voxels;
        return true;
      });
    result.List.push_back(c);
  }
  return result;
}

// Validates the density (finite, >= 0, not all zero) and returns its maximum over the domain,
// or a negative value with the message set.
float DensityMaximum(const LabelGrid& grid, const std::vector<float>& density, std::string& message)
{
  if (density.empty())
  {
    return 1.0f;
  }
  if (density.size() != grid.Material.size())
  {
    message = "the density has " + std::to_string(density.size()) + " values for " +
              std::to_string(grid.Material.size()) + " voxels";
    return -1;
  }
  float maximum = 0;
  for (std::size_t p = 0; p < density.size(); ++p)
  {
    if (grid.Material[p] == Outside)
    {
      continue;
    }
    if (!std::isfinite(density[p]) || density[p] < 0)
    {
      message = "the density must be finite and >= 0 (voxel " + std::to_string(p) + ")";
      return -1;
    }
    maximum = std::max(maximum, density[p]);
  }
  if (maximum <= 0)
  {
    message = "the density is zero over the whole domain";
    return -1;
  }
  return maximum;
}

void Warn(std::string& message, const std::string& text)
{
  message += (message.empty() ? "" : "; ") + text;
}

// Step 1: returns the error, or empty with the density maximum and N (clamped to the domain
// voxels, with a warning in message).
std::string ValidateInput(const LabelGrid& grid,
  const std::vector<float>& density,
  const ClusteringParameters& parameters,
  float& maximum,
  int& n,
  std::string& message)
{
  const auto& dims = grid.Geometry.Dims;
  if (dims[0] <= 0 || dims[1] <= 0 || dims[2] <= 0 ||
      grid.Material.size() != grid.Geometry.NumberOfVoxels())
  {
    return "the label grid is empty or its size does not match";
  }
  if (grid.Geometry.NumberOfVoxels() >= std::numeric_limits<std::uint32_t>::max())
  {
    return "the grid has more than 2^32 voxels";
  }
  const auto& spacing = grid.Geometry.Spacing;
  if (!(std::isfinite(spacing[0]) && std::isfinite(spacing[1]) && std::isfinite(spacing[2]) &&
        spacing[0] > 0 && spacing[1] > 0 && spacing[2] > 0))
  {
    return "the voxel spacing must be positive and finite";
  }
  const std::size_t domainVoxels = grid.NumberOfDomainVoxels();
  if (domainVoxels == 0)
  {
    return "the domain is empty: every voxel has the background label";
  }
  if (parameters.NumberOfClusters <= 0)
  {
    return "NumberOfClusters must be positive (got " + std::to_string(parameters.NumberOfClusters) +
           ")";
  }
  std::string error;
  maximum = DensityMaximum(grid, density, error);
  if (maximum < 0)
  {
    return error;
  }
  n = parameters.NumberOfClusters;
  if (static_cast<std::size_t>(n) > domainVoxels)
  {
    n = static_cast<int>(domainVoxels);
    Warn(message,
      "NumberOfClusters " + std::to_string(parameters.NumberOfClusters) + " clamped to the " +
        std::to_string(domainVoxels) + " domain voxels");
  }
  return {};
}

// The components kept for the clustering, and the grid they make up.
struct ComponentPlan
{
  DomainComponents Components; // Id renumbered over the kept ones (empty: a single one)
  std::vector<int> Minimum;    // per kept component: its minimum number of clusters
  std::size_t KeptVoxels = 0;
  LabelGrid Reduced; // the input without the left-out components (when any)
  bool LeftOut = false;
};

// Part of step 2: the grid without the left-out components, and the warning that names them.
// inPlace: the input itself (its materials given away), cleared there instead of in a copy.
void LeaveOutComponents(const LabelGrid& input,
  const std::vector<std::int32_t>& renumber,
  int n,
  ComponentPlan& plan,
  ClusteringResult& result,
  std::string& message,
  LabelGrid* inPlace)
{
  LabelGrid* reduced = inPlace;
  if (!reduced)
  {
    plan.Reduced.Geometry = input.Geometry;
    plan.Reduced.LabelValues = input.LabelValues;
    plan.Reduced.Material = input.Material;
    reduced = &plan.Reduced;
  }
  for (std::size_t p = 0; p < reduced->Material.size(); ++p)
  {
    const std::int32_t id = plan.Components.Id[p];
    if (id >= 0 && renumber[id] < 0)
    {
      reduced->Material[p] = Outside;
    }
  }
  std::vector<SmallComponent>& out = result.LeftOutComponents;
  std::stable_sort(out.begin(),
    out.end(),
    [](const SmallComponent& a, const SmallComponent& b) { return a.Voxels > b.Voxels; });
  std::string names;
  const std::size_t shown = std::min<std::size_t>(out.size(), 10);
  for (std::size_t c = 0; c < shown; ++c)
  {
    const SmallComponent& s = out[c];
    names += (c ? ", " : "") + std::string("label ") +
             std::to_string(input.LabelValues[s.Material]) + (s.Mixed ? "+" : "") + " (" +
             std::to_string(s.Voxels) + " voxels, kept from N >= " + std::to_string(s.KeptFromN) +
             ")";
  }
  if (shown < out.size())
  {
    names += " and " + std::to_string(out.size() - shown) + " smaller";
  }
  Warn(message,
    std::to_string(out.size()) + " of the " + std::to_string(plan.Components.List.size()) +
      " connected components are smaller than a mean cluster at N = " + std::to_string(n) +
      " and left out of the mesh: " + names + " (KeepAllComponents keeps every component)");
}

// Step 2: a component of fewer voxels than a mean cluster is left out (one site cannot mesh it,
// and specks of noise would take the sites of the large parts), unless KeepAllComponents; the
// largest is always kept. Each kept component gets at least min(4, its voxels / mean cluster)
// clusters (at least 1): a component of 4 or more mean clusters has the 4 sites of a tet.
ComponentPlan SelectComponents(const LabelGrid& input,
  int n,
  bool keepAll,
  int threads,
  ClusteringResult& result,
  std::string& message,
  LabelGrid* inPlace)
{
  ComponentPlan plan;
  plan.Components = FindComponents(input, threads);
  std::vector<SmallComponent>& list = plan.Components.List;
  const std::size_t allDomainVoxels = input.NumberOfDomainVoxels();
  result.NumberOfComponents = list.size();
  std::vector<std::int32_t> renumber(list.size(), -1);
  std::size_t largest = 0;
  for (std::size_t c = 1; c < list.size(); ++c)
  {
    largest = list[c].Voxels > list[largest].Voxels ? c : largest;
  }
  for (std::size_t c = 0; c < list.size(); ++c)
  {
    SmallComponent& component = list[c];
    const double clusters = static_cast<double>(component.Voxels) * n / allDomainVoxels;
    component.KeptFromN = static_cast<long long>(
      (allDomainVoxels + component.Voxels - 1) / component.Voxels); // ceil(D / voxels)
    if (clusters >= 1 || c == largest || keepAll)
    {
      renumber[c] = static_cast<std::int32_t>(plan.Minimum.size());
      plan.Minimum.push_back(std::clamp(static_cast<int>(clusters), 1, 4));
      plan.KeptVoxels += component.Voxels;
    }
    else
    {
      result.LeftOutComponents.push_back(component);
    }
  }
  plan.LeftOut = !result.LeftOutComponents.empty();
  if (plan.LeftOut)
  {
    LeaveOutComponents(input, renumber, n, plan, result, message, inPlace);
  }
  if (plan.Minimum.size() > 1)
  {
    for (std::int32_t& id : plan.Components.Id)
    {
      id = id >= 0 ? renumber[id] : -1;
    }
  }
  else
  {
    std::vector<std::int32_t>().swap(plan.Components.Id); // one component: its minimum <= 4 <= N
  }
  return plan;
}

// Step 4: the level's clusters from seeds (coarsest) or from the coarser level, made connected.
// Returns false when the level's domain has more components than clusters. The coarser level
// and its grid and density in the chain are freed once projected, before the repair's Reset
// makes this level's queue (level 0's peak: jhu189 N 5000, 4.04 M voxels, 7 MiB).
bool InitialiseLevel(cvd::CVDLevel& level,
  std::unique_ptr<cvd::CVDLevel>& coarser,
  cvd::LevelChain& chain,
  int l,
  int n,
  std::uint32_t seed)
{
  level.Classify();
  if (coarser)
  {
    level.ProjectFrom(*coarser);
  }
  else
  {
    level.SeedAndGrow(n, seed);
  }
  coarser.reset();
  if (l + 1 < chain.NumberOfLevels())
  {
    chain.Coarse[l].reset();
    std::vector<float>().swap(chain.Densities[l + 1]);
  }
  return level.RepairConnectivity() >= 0;
}

// Per site: the label set it is constrained to (that of its chosen boundary voxels, or the
// material of an interior cluster), ascending, at most the 4 smallest labels.
void FillMaterials(const cvd::CVDLevel& level, ClusteringResult& result)
{
  const LabelGrid& grid = level.Grid();
  const std::size_t numberOfClusters = level.Clusters.size();
  std::vector<std::uint64_t> key(numberOfClusters);
  for (std::size_t c = 0; c < numberOfClusters; ++c)
  {
    key[c] = level.Model().SiteLabelSet(level.Clusters[c]);
  }
  std::vector<char> done(numberOfClusters, 0);
  for (std::size_t p = 0; p < grid.Geometry.NumberOfVoxels(); ++p)
  {
    const std::int32_t c = level.ClusterId[p];
    if (c < 0 || done[c] || (key[c] != 0 && level.VoxelClass[p] < 2))
    {
      continue;
    }
    std::array<std::int32_t, 4> m{ -2, -2, -2, -2 };
    if (key[c] == 0)
    {
      m[0] = grid.Material[p];
    }
    else
    {
      int ijk[3];
      level.Graph().IJK(p, ijk);
      if (level.MakeElement(p, ijk).LabelSet != key[c])
      {
        continue;
      }
      std::int32_t labels[7];
      const int n = level.Graph().LabelSet(grid.Material, p, ijk, labels);
      // The sides of the image are the background for the sites' materials.
      int used = 0;
      for (int t = 0; t < n && used < 4; ++t)
      {
        const std::int32_t l = labels[t] < Outside ? Outside : labels[t];
        if (std::find(m.begin(), m.begin() + used, l) == m.begin() + used)
        {
          m[used++] = l;
        }
      }
    }
    result.Sites[c].Materials = m;
    done[c] = 1;
  }
}

// Step 7.
void FillResult(cvd::CVDLevel& level, double unit, ClusteringResult& result)
{
  const double unit3 = unit * unit * unit, unit5 = unit3 * unit * unit;
  result.Sites.resize(level.Clusters.size());
  for (std::size_t c = 0; c < level.Clusters.size(); ++c)
  {
    const cvd::ClusterSums& sums = level.Clusters[c];
    ClusterSite& site = result.Sites[c];
    Vec3 z = level.Model().Site(sums);
    for (int a = 0; a < 3; ++a)
    {
      z[a] = (z[a] - level.Shift()[a]) * unit;
    }
    site.Position = level.Grid().Geometry.ToWorld(z);
    site.Class = static_cast<VertexClass>(level.Model().TopClass(sums) - 1);
    site.Energy = std::max(0.0, sums.Energy) * unit5;
    site.Mass = sums.Mass * unit3;
  }
  for (double& e : result.EnergyPerPass)
  {
    e *= unit5;
  }
  FillMaterials(level, result);
  result.ClusterId = std::move(level.ClusterId);
  result.VoxelClass = std::move(level.VoxelClass);
}
LevelStop StopOf(const cvd::PassOutcome& outcome)
{
  if (outcome.Aborted)
  {
    return LevelStop::Aborted;
  }
  if (outcome.Converged)
  {
    return outcome.BySites       ? LevelStop::SitesSettled
           : outcome.ByTolerance ? LevelStop::Tolerance
                                 : LevelStop::NoMoves;
  }
  return LevelStop::PassLimit;
}

LevelReport ReportOf(const cvd::CVDLevel& level, const cvd::PassOutcome& outcome)
{
  LevelReport report;
  report.Dims = level.Grid().Geometry.Dims;
  report.DomainVoxels = level.NumberOfDomainVoxels();
  report.Passes = outcome.Passes;
  report.FirstMoves = outcome.FirstMoves;
  report.LastMoves = outcome.LastMoves;
  report.Energy = outcome.Aborted ? 0.0 : level.TotalEnergy();
  report.Stop = StopOf(outcome);
  return report;
}

// Steps 5-6 on an initialised level (l == 0: the input grid's, its energies recorded; then the
// label sites spread, step 6).
cvd::PassOutcome PassLevel(cvd::CVDLevel& level,
  int l,
  const ComponentPlan& plan,
  const ClusteringParameters& parameters,
  const ProgressRange& range,
  StopFlag& stop,
  ClusteringResult& result)
{
  std::vector<double>* energies = l == 0 ? &result.EnergyPerPass : nullptr;
  if (energies)
  {
    energies->push_back(level.TotalEnergy());
  }
  const cvd::PassTolerances tolerance{ parameters.EnergyTolerance, parameters.SiteTolerance };
  cvd::PassOutcome outcome = cvd::RunPasses(level,
    std::max(0, parameters.MaximumNumberOfPasses),
    tolerance,
    range,
    l == 0 ? "Clustering: swap passes" : "Clustering: coarse passes",
    stop,
    energies);
  if (l == 0 && !outcome.Aborted)
  {
    cvd::RepairAfterPasses(level, tolerance, range.Sub(1, 1), stop, energies, outcome);
    cvd::SpreadSites(
      level, plan.Components.Id, plan.Minimum, tolerance, range.Sub(1, 1), stop, energies, outcome);
  }
  result.Levels.push_back(ReportOf(level, outcome));
  return outcome;
}

// Steps 4-7 over the levels, coarsest first; level 0's passes are the ones reported in
// EnergyPerPass. A coarse level whose domain has more components than clusters is skipped (level
// 0 then seeds). Returns the result's reason (Error: level 0 has more components than clusters).
StopReason ClusterLevels(cvd::LevelChain& chain,
  const ComponentPlan& plan,
  const ClusteringParameters& parameters,
  int n,
  double unit,
  int threads,
  const ProgressRange& stage,
  StopFlag& stop,
  ClusteringResult& result)
{
  const int levels = chain.NumberOfLevels();
  std::unique_ptr<cvd::CVDLevel> coarser;
  for (int l = levels - 1; l >= 0; --l)
  {
    auto level = std::make_unique<cvd::CVDLevel>(chain.Grid(l),
      chain.Density(l),
      chain.Floors[l],
      unit,
      chain.Shifts[l],
      parameters.ConstrainBoundarySites,
      threads);
    // Progress: the coarse levels share [0.05, 0.30] (one part each), level 0 has the rest.
    const double k = levels - 1 - l;
    const ProgressRange range = l > 0 ? stage.Sub(0.05, 0.30).Sub(k / levels, (k + 1) / levels)
                                      : stage.Sub(0.05 + 0.25 * k / levels, 0.95);
    range.Report(0, "Clustering: initialisation");
    const bool initialised = InitialiseLevel(*level, coarser, chain, l, n, parameters.Seed);
    if (!initialised && l > 0)
    {
      result.Levels.push_back(ReportOf(*level, cvd::PassOutcome{}));
      result.Levels.back().Stop = LevelStop::Skipped;
      continue; // the next finer level seeds
    }
    if (!initialised)
    {
      return StopReason::Error;
    }
    if (l == 0 && plan.Minimum.size() > 1)
    {
      level->EnsureMinimumClusters(plan.Components.Id, plan.Minimum);
    }
    const cvd::PassOutcome outcome = PassLevel(*level, l, plan, parameters, range, stop, result);
    if (outcome.Aborted)
    {
      return StopReason::Aborted;
    }
    if (l > 0)
    {
      coarser = std::move(level);
      continue;
    }
    result.NumberOfPasses = outcome.Passes;
    stage.Report(0.97, "Clustering: output");
    FillResult(*level, unit, result);
    return outcome.Converged ? StopReason::Converged : StopReason::PassLimit;
  }
  return StopReason::Error; // not reached: level 0 returns
}
} // namespace

const char* ToString(LevelStop stop)
{
  switch (stop)
  {
    case LevelStop::NoMoves:
      return "no moves";
    case LevelStop::Tolerance:
      return "energy tolerance";
    case LevelStop::SitesSettled:
      return "sites settled";
    case LevelStop::PassLimit:
      return "pass limit";
    case LevelStop::Skipped:
      return "skipped";
    case LevelStop::Aborted:
      return "aborted";
  }
  return "unknown";
}

std::string LevelReportText(const ClusteringResult& result)
{
  std::string text;
  const std::size_t levels = result.Levels.size();
  for (std::size_t i = 0; i < levels; ++i)
  {
    const LevelReport& r = result.Levels[i];
    text += "clustering level " + std::to_string(levels - 1 - i) + ": " +
            std::to_string(r.Dims[0]) + "x" + std::to_string(r.Dims[1]) + "x" +
            std::to_string(r.Dims[2]) + " grid, " + std::to_string(r.DomainVoxels) +
            " domain voxels, " + std::to_string(r.Passes) + " passes";
    if (r.Passes > 0)
    {
      text += ", moves " + std::to_string(r.FirstMoves) + " first / " +
              std::to_string(r.LastMoves) + " last";
    }
    text += std::string(", ") + ToString(r.Stop) + "\n";
  }
  return text;
}

DiscreteCVD::DiscreteCVD(const ClusteringParameters& parameters)
  : Parameters(parameters)
{
}

ClusteringResult DiscreteCVD::Run(const LabelGrid& inputGrid,
  const std::vector<float>& density,
  Progress& progress) const
{
  return Run(inputGrid, std::vector<float>(density), progress);
}

ClusteringResult DiscreteCVD::Run(const LabelGrid& inputGrid,
  std::vector<float>&& density,
  Progress& progress) const
{
  return this->Run(inputGrid, std::move(density), progress, nullptr);
}

ClusteringResult DiscreteCVD::RunInPlace(LabelGrid& grid,
  std::vector<float>&& density,
  Progress& progress) const
{
  return this->Run(grid, std::move(density), progress, &grid);
}

ClusteringResult DiscreteCVD::Run(const LabelGrid& inputGrid,
  std::vector<float>&& density,
  Progress& progress,
  LabelGrid* inPlace) const
{
  // 1. ValidateInput.
  std::string message;
  float maximum = 0;
  int n = 0;
  const std::string error = ValidateInput(inputGrid, density, Parameters, maximum, n, message);
  if (!error.empty())
  {
    return Failure(StopReason::Error, error);
  }
  const int threads = ResolveThreads(Parameters.NumberOfThreads);
  // 2. SelectComponents, and N raised to the kept components' minimums.
  ClusteringResult result;
  ComponentPlan plan =
    SelectComponents(inputGrid, n, Parameters.KeepAllComponents, threads, result, message, inPlace);
  const int required = std::accumulate(plan.Minimum.begin(), plan.Minimum.end(), 0);
  if (required > n)
  {
    Warn(message,
      "NumberOfClusters raised from " + std::to_string(n) + " to " + std::to_string(required) +
        " so that each of the " + std::to_string(plan.Minimum.size()) +
        " components gets a site (KeepAllComponents)");
    n = required;
  }
  n = static_cast<int>(std::min<std::size_t>(n, plan.KeptVoxels)); // when some were left out
  // 3. BuildLevels.
  const LabelGrid& grid = plan.LeftOut && !inPlace ? plan.Reduced : inputGrid;
  // The sums are in the length unit of the smallest spacing: they do not depend on the scale of
  // the image or of the density.
  const auto& spacing = inputGrid.Geometry.Spacing;
  const double unit = std::min({ spacing[0], spacing[1], spacing[2] });
  cvd::LevelChain chain = cvd::BuildLevels(grid,
    std::move(density),
    maximum,
    plan.KeptVoxels,
    n,
    this->Parameters.JunctionClusterFraction,
    unit,
    threads);
  // 4.-7. ClusterLevels: InitialiseLevel, RunPasses, RepairAfterPasses, FillResult.
  result.Message = message;
  StopFlag stop(&progress);
  const ProgressRange stage(&progress);
  const StopReason reason =
    ClusterLevels(chain, plan, Parameters, n, unit, threads, stage, stop, result);
  if (reason == StopReason::Aborted)
  {
    return Failure(StopReason::Aborted, "aborted by the user");
  }
  if (reason == StopReason::Error)
  {
    return Failure(StopReason::Error,
      "the domain has more 6-connected components than NumberOfClusters (" + std::to_string(n) +
        "): every cluster must be connected");
  }
  result.Reason = reason;
  stage.Report(1.0, "Clustering: done");
  return result;
}
} // namespace voxeltet
