#include "Clustering/DiscreteCVD.h"

#include "Clustering/CVDLevel.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>

namespace voxeltet
{
namespace
{
// Coarse-to-fine: a level is added while its small clusters (see SmallClusterVoxels) keep this
// many voxels, so the coarsest clustering is still a meaningful CVD and each finer level only
// moves boundaries (clusters of a few voxels freeze in a poor local minimum).
constexpr double MinVoxelsPerCluster = 8.0;
// The quantile of the expected cluster sizes that counts as "small".
constexpr double SmallClusterQuantile = 0.01;
constexpr int MinCoarseDim = 4;
// Passes after a final repair that had to change something (normally it finds nothing).
constexpr int ExtraPasses = 10;
// Densities are floored at this fraction of the maximum, so that every mass is positive.
constexpr float DensityFloorFraction = 1e-6f;

// The expected size in voxels of the small clusters of n: a CVD of density rho has about
// rho^(3/5) points per unit volume in 3D (Gersho), so the cluster around voxel p has about
// sum_q rho_q^(3/5) / (n rho_p^(3/5)) voxels; this is its SmallClusterQuantile quantile over the
// domain voxels (domain voxels / n for a uniform density). With the medial-axis density the
// clusters of the thin parts are several times smaller than the mean.
double SmallClusterVoxels(const LabelGrid& grid,
  const std::vector<float>& density,
  float floor,
  std::size_t domainVoxels,
  int n)
{
  if (density.empty())
  {
    return static_cast<double>(domainVoxels) / n;
  }
  std::vector<float> weights;
  weights.reserve(domainVoxels);
  double total = 0;
  for (std::size_t p = 0; p < density.size(); ++p)
  {
    if (grid.Material[p] != Outside)
    {
      weights.push_back(std::pow(std::max(density[p], floor), 0.6f));
      total += weights.back();
    }
  }
  // The cluster sizes' low quantile is the weights' high one.
  const std::size_t k = static_cast<std::size_t>((1 - SmallClusterQuantile) * (weights.size() - 1));
  std::nth_element(weights.begin(), weights.begin() + k, weights.end());
  return total / (static_cast<double>(n) * weights[k]);
}

ClusteringResult Failure(StopReason reason, const std::string& message)
{
  ClusteringResult result;
  result.Reason = reason;
  result.Message = message;
  return result;
}

// The next coarser level: 2x2x2 blocks; a block is in the domain when at least half of its
// children are (a dilated coarse domain pushes the boundary clusters outwards and ends in a
// worse minimum; parts too thin to survive are grown into by the repair after projection), with
// the most frequent child material (ties: the smallest index), and the density that keeps the
// block's mass equal to the sum of its domain children's masses.
void Coarsen(const LabelGrid& fine,
  const float* fineDensity,
  float fineFloor,
  LabelGrid& coarse,
  std::vector<float>& coarseDensity,
  int threads)
{
  const auto& fd = fine.Geometry.Dims;
  coarse.Geometry.Dims = { (fd[0] + 1) / 2, (fd[1] + 1) / 2, (fd[2] + 1) / 2 };
  for (int a = 0; a < 3; ++a)
  {
    coarse.Geometry.Spacing[a] = 2 * fine.Geometry.Spacing[a];
  }
  coarse.LabelValues = fine.LabelValues;
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(coarse.Geometry.NumberOfVoxels());
  coarse.Material.assign(n, Outside);
  coarseDensity.assign(n, 0.0f);
#pragma omp parallel for num_threads(threads) schedule(static)
  for (std::ptrdiff_t c = 0; c < n; ++c)
  {
    int I, J, K;
    coarse.Geometry.IJK(c, I, J, K);
    std::int32_t labels[8];
    int count = 0;
    int children = 0;
    float density = 0;
    for (int dz = 0; dz < 2; ++dz)
      for (int dy = 0; dy < 2; ++dy)
        for (int dx = 0; dx < 2; ++dx)
        {
          const int i = 2 * I + dx, j = 2 * J + dy, k = 2 * K + dz;
          if (i >= fd[0] || j >= fd[1] || k >= fd[2])
          {
            continue;
          }
          ++children;
          const std::size_t p = fine.Geometry.Index(i, j, k);
          if (fine.Material[p] != Outside)
          {
            labels[count++] = fine.Material[p];
            density += fineDensity ? std::max(fineDensity[p], fineFloor) : 1.0f;
          }
        }
    if (2 * count < children)
    {
      continue;
    }
    std::int32_t best = labels[0];
    int bestCount = 0;
    for (int a = 0; a < count; ++a) // majority of at most 8 values; ties: the smallest index
    {
      const int times = static_cast<int>(std::count(labels, labels + count, labels[a]));
      if (times > bestCount || (times == bestCount && labels[a] < best))
      {
        bestCount = times;
        best = labels[a];
      }
    }
    coarse.Material[c] = best;
    coarseDensity[c] = density / 8;
  }
}

// Validates the density (finite, >= 0, not all zero) and returns its floor, or a negative
// value with the message set.
float DensityFloor(const LabelGrid& grid, const std::vector<float>& density, std::string& message)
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
  return maximum * DensityFloorFraction;
}

// The swap passes of one level until a pass moves nothing, the budget runs out or the user
// stops. Returns the number of passes run; energies (after each pass) go to `energies`.
int RunPasses(cvd::CVDLevel& level,
  int maxPasses,
  Progress& progress,
  double from,
  double to,
  const char* phase,
  std::vector<double>* energies,
  bool& converged,
  bool& aborted)
{
  converged = false;
  const int reportEvery = std::max(1, maxPasses / 25);
  int pass = 0;
  while (pass < maxPasses)
  {
    if (progress.ShouldStop())
    {
      aborted = true;
      return pass;
    }
    ++pass;
    const long long moves = level.SwapPass(pass);
    if (energies)
    {
      energies->push_back(level.TotalEnergy());
    }
    if (moves == 0)
    {
      converged = true;
      break;
    }
    if (pass % reportEvery == 0)
    {
      progress.Report(from + (to - from) * pass / maxPasses, phase);
    }
  }
  return pass;
}

// Per site: the label set it is constrained to (that of its chosen boundary voxels, or the
// material of an interior cluster), ascending, at most the 4 smallest labels.
void FillMaterials(const LabelGrid& grid, const cvd::CVDLevel& level, ClusteringResult& result)
{
  const auto& geo = grid.Geometry;
  const std::size_t numberOfClusters = level.Clusters.size();
  std::vector<std::uint64_t> key(numberOfClusters);
  for (std::size_t c = 0; c < numberOfClusters; ++c)
  {
    key[c] = level.SiteKey(level.Clusters[c]);
  }
  std::vector<char> done(numberOfClusters, 0);
  for (std::size_t p = 0; p < geo.NumberOfVoxels(); ++p)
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
      geo.IJK(p, ijk[0], ijk[1], ijk[2]);
      if (level.MakeElement(p, ijk).key != key[c])
      {
        continue;
      }
      std::int32_t labels[7];
      const int n = level.NeighbourhoodLabels(p, ijk, labels);
      std::copy(labels, labels + std::min(n, 4), m.begin());
    }
    result.Sites[c].Materials = m;
    done[c] = 1;
  }
}

void FillResult(const LabelGrid& grid, cvd::CVDLevel& level, ClusteringResult& result)
{
  result.Sites.resize(level.Clusters.size());
  for (std::size_t c = 0; c < level.Clusters.size(); ++c)
  {
    const cvd::ClusterSums& sums = level.Clusters[c];
    ClusterSite& site = result.Sites[c];
    Vec3 z = level.Site(sums);
    for (int a = 0; a < 3; ++a)
    {
      z[a] -= level.Shift()[a];
    }
    site.Position = grid.Geometry.ToWorld(z);
    site.Class = static_cast<VertexClass>(level.TopClass(sums) - 1);
    site.Energy = std::max(0.0, sums.E);
    site.Mass = sums.M;
  }
  FillMaterials(grid, level, result);
  result.ClusterId = std::move(level.ClusterId);
  result.VoxelClass = std::move(level.VoxelClass);
}
} // namespace

DiscreteCVD::DiscreteCVD(const ClusteringParameters& parameters)
  : Parameters(parameters)
{
}

ClusteringResult DiscreteCVD::Run(const LabelGrid& grid,
  const std::vector<float>& density,
  Progress& progress) const
{
  // 1. Validate the input and clamp N.
  const auto& dims = grid.Geometry.Dims;
  if (dims[0] <= 0 || dims[1] <= 0 || dims[2] <= 0 ||
      grid.Material.size() != grid.Geometry.NumberOfVoxels())
  {
    return Failure(StopReason::Error, "the label grid is empty or its size does not match");
  }
  if (grid.Geometry.NumberOfVoxels() >= std::numeric_limits<std::uint32_t>::max())
  {
    return Failure(StopReason::Error, "the grid has more than 2^32 voxels");
  }
  const std::size_t domainVoxels = grid.NumberOfDomainVoxels();
  if (domainVoxels == 0)
  {
    return Failure(StopReason::Error, "the domain is empty: every voxel has the background label");
  }
  if (Parameters.NumberOfClusters <= 0)
  {
    return Failure(StopReason::Error,
      "NumberOfClusters must be positive (got " + std::to_string(Parameters.NumberOfClusters) +
        ")");
  }
  std::string message;
  const float floor = DensityFloor(grid, density, message);
  if (floor < 0)
  {
    return Failure(StopReason::Error, message);
  }
  int n = Parameters.NumberOfClusters;
  if (static_cast<std::size_t>(n) > domainVoxels)
  {
    n = static_cast<int>(domainVoxels);
    message = "NumberOfClusters " + std::to_string(Parameters.NumberOfClusters) +
              " clamped to the " + std::to_string(domainVoxels) + " domain voxels";
  }
  const int threads =
    Parameters.NumberOfThreads > 0 ? Parameters.NumberOfThreads : omp_get_max_threads();
  const int maxPasses = std::max(0, Parameters.MaximumNumberOfPasses);
  const bool constrain = Parameters.ConstrainBoundarySites;

  // 2. The coarse-to-fine chain of grids (level 0 is the input).
  std::vector<std::unique_ptr<LabelGrid>> grids;
  std::vector<std::vector<float>> densities(1);
  std::vector<float> floors{ density.empty() ? 1.0f : floor };
  const LabelGrid* current = &grid;
  const float* currentDensity = density.empty() ? nullptr : density.data();
  double smallClusters = SmallClusterVoxels(grid, density, floor, domainVoxels, n);
  while (smallClusters / 8 >= MinVoxelsPerCluster &&
         *std::min_element(current->Geometry.Dims.begin(), current->Geometry.Dims.end()) >=
           2 * MinCoarseDim)
  {
    auto coarse = std::make_unique<LabelGrid>();
    std::vector<float> coarseDensity;
    Coarsen(*current, currentDensity, floors.back(), *coarse, coarseDensity, threads);
    const std::size_t coarseDomain = coarse->NumberOfDomainVoxels();
    if (coarseDomain < MinVoxelsPerCluster * n)
    {
      break;
    }
    floors.push_back(floors.back() / 8);
    densities.push_back(std::move(coarseDensity));
    grids.push_back(std::move(coarse));
    current = grids.back().get();
    currentDensity = densities.back().data();
    smallClusters /= 8;
  }
  std::vector<Vec3> shifts(grids.size() + 1);
  for (int a = 0; a < 3; ++a)
  {
    shifts[0][a] = -0.5 * (dims[a] - 1) * grid.Geometry.Spacing[a]; // centred: less cancellation
  }
  for (std::size_t l = 1; l < shifts.size(); ++l)
  {
    const LabelGrid& finer = l == 1 ? grid : *grids[l - 2];
    for (int a = 0; a < 3; ++a)
    {
      shifts[l][a] = shifts[l - 1][a] + 0.5 * finer.Geometry.Spacing[a];
    }
  }

  // 3. Coarsest level: classify, seed, grow, repair, passes; then each finer level: project,
  //    repair, passes. Level 0's passes are the ones reported in EnergyPerPass.
  ClusteringResult result;
  result.Message = message;
  std::unique_ptr<cvd::CVDLevel> coarser;
  bool converged = false;
  bool aborted = false;
  const int levels = static_cast<int>(grids.size()) + 1;
  for (int l = levels - 1; l >= 0; --l)
  {
    const LabelGrid& levelGrid = l == 0 ? grid : *grids[l - 1];
    const float* levelDensity =
      l == 0 ? (density.empty() ? nullptr : density.data()) : densities[l].data();
    auto level = std::make_unique<cvd::CVDLevel>(
      levelGrid, levelDensity, floors[l], shifts[l], constrain, threads);
    const double from = 0.05 + 0.25 * (levels - 1 - l) / levels;
    const double to = l == 0 ? 0.95 : 0.05 + 0.25 * (levels - l) / levels;
    progress.Report(from, "Clustering: initialisation");
    level->Classify();
    if (coarser)
    {
      level->ProjectFrom(*coarser);
      coarser.reset();
    }
    else
    {
      level->SeedAndGrow(n, Parameters.Seed);
    }
    if (level->RepairConnectivity() < 0)
    {
      return Failure(StopReason::Error,
        "the domain has more 6-connected components than NumberOfClusters (" + std::to_string(n) +
          "): every cluster must be connected");
    }
    if (l == 0)
    {
      result.EnergyPerPass.push_back(level->TotalEnergy());
    }
    const int passes = RunPasses(*level,
      maxPasses,
      progress,
      from,
      to,
      l == 0 ? "Clustering: swap passes" : "Clustering: coarse passes",
      l == 0 ? &result.EnergyPerPass : nullptr,
      converged,
      aborted);
    if (aborted)
    {
      return Failure(StopReason::Aborted, "aborted by the user");
    }
    if (l == 0)
    {
      result.NumberOfPasses = passes;
      // 4. Safety net: the moves keep clusters connected, so this normally changes nothing.
      const long long repaired = level->RepairConnectivity(true);
      if (repaired > 0)
      {
        result.NumberOfPasses += RunPasses(*level,
          ExtraPasses,
          progress,
          to,
          to,
          "Clustering: passes after repair",
          &result.EnergyPerPass,
          converged,
          aborted);
        level->RepairConnectivity();
      }
      // 5. The result in world coordinates.
      progress.Report(0.97, "Clustering: output");
      FillResult(grid, *level, result);
    }
    else
    {
      coarser = std::move(level);
    }
  }
  result.Reason = converged ? StopReason::Converged : StopReason::PassLimit;
  progress.Report(1.0, "Clustering: done");
  return result;
}
} // namespace voxeltet
