#include "Clustering/DiscreteCVD.h"

#include "Clustering/CVDLevel.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <memory>
#include <numeric>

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
// The smallest expected cluster the density may ask for (about 3 voxels across; 8 still
// scrambles aal, 24 keeps 3 clusters across the rod of the 48^3 dumbbell): see
// PointDensity.
constexpr double MinimumClusterVoxels = 24.0;
// Passes after a final repair that had to change something (normally it finds nothing).
constexpr int ExtraPasses = 10;
// Densities are floored at this fraction of the maximum, so that every mass is positive.
constexpr float DensityFloorFraction = 1e-6f;

// The expected size in voxels of the small clusters: a CVD of density rho has about
// rho^(3/5) points per unit volume in 3D (Gersho), so with the clustering's density the voxel p
// expects sites[p] = n rho_p^(3/5) / sum_q rho_q^(3/5) sites, and its cluster 1 / sites[p]
// voxels; this is the SmallClusterQuantile quantile of those sizes over the domain.
double SmallClusterVoxels(const std::vector<float>& sites, std::size_t domainVoxels, int n)
{
  if (sites.empty())
  {
    return static_cast<double>(domainVoxels) / n;
  }
  std::vector<float> weights;
  weights.reserve(domainVoxels);
  for (const float w : sites)
  {
    if (w > 0)
    {
      weights.push_back(w);
    }
  }
  // The cluster sizes' low quantile is the weights' high one.
  const std::size_t k = static_cast<std::size_t>((1 - SmallClusterQuantile) * (weights.size() - 1));
  std::nth_element(weights.begin(), weights.begin() + k, weights.end());
  return 1.0 / weights[k];
}

// The 6-connected components of the domain: per voxel its component (or -1), per component
// its size, first voxel, material of the first voxel and whether it holds several materials.
struct DomainComponents
{
  std::vector<std::int32_t> Id;
  std::vector<SmallComponent> List; // KeptFromN not set here
};

DomainComponents FindComponents(const LabelGrid& grid)
{
  const GridGeometry& g = grid.Geometry;
  const std::size_t n = g.NumberOfVoxels();
  DomainComponents result;
  result.Id.assign(n, -1);
  const std::size_t stride[3] = {
    1, static_cast<std::size_t>(g.Dims[0]), static_cast<std::size_t>(g.Dims[0]) * g.Dims[1]
  };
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
    queue.assign(1, start);
    result.Id[start] = id;
    for (std::size_t head = 0; head < queue.size(); ++head)
    {
      const std::size_t p = queue[head];
      c.Mixed = c.Mixed || grid.Material[p] != c.Material;
      int ijk[3];
      g.IJK(p, ijk[0], ijk[1], ijk[2]);
      for (int a = 0; a < 3; ++a)
      {
        for (int d = -1; d <= 1; d += 2)
        {
          const int t = ijk[a] + d;
          if (t < 0 || t >= g.Dims[a])
          {
            continue;
          }
          const std::size_t q = d < 0 ? p - stride[a] : p + stride[a];
          if (grid.Material[q] != Outside && result.Id[q] < 0)
          {
            result.Id[q] = id;
            queue.push_back(q);
          }
        }
      }
    }
    c.Voxels = queue.size();
    result.List.push_back(c);
  }
  return result;
}

// The clustering's point density (expected sites per voxel), from the input density: rho is
// divided by its maximum (so that a constant factor of the density changes nothing: the
// division is correctly rounded), floored at DensityFloorFraction, raised to 3/5 (Gersho) and
// scaled to sum to n over the domain; where a cluster would then be smaller than
// MinimumClusterVoxels it is capped at 1 / MinimumClusterVoxels and the rest scaled up again
// (water filling), so that the total stays n. Without the cap the medial-axis density of a
// label map with thin parts (h = one voxel wherever two labels interleave) asks for clusters
// of about 9 voxels, which the passes shrink to 1..4 voxels: a cluster that small cannot be
// centroidal on the grid, its site sits on a voxel face, and the Delaunay triangulation of such
// sites no longer follows the clusters (dual agreement 0.45 against 0.66 with a uniform density
// on aal), so that the label vote of the dual pinches its materials (aal at N = 20000: 11196
// pinched stars for the fallback repair, 97.7 % of the voxels in a tet of another label after
// it; with the cap: no fallback, 10.4 % at the dual). Empty when the result is uniform.
std::vector<float> PointDensity(const LabelGrid& grid,
  const std::vector<float>& density,
  float maximum,
  std::size_t domainVoxels,
  int n)
{
  const double cap = 1.0 / MinimumClusterVoxels;
  if (density.empty() || domainVoxels * cap <= n)
  {
    return {}; // uniform, or even the cap everywhere leaves fewer than n sites: uniform
  }
  const std::size_t size = density.size();
  std::vector<float> w(size, 0.0f);
  double total = 0;
  float largest = 0;
  for (std::size_t p = 0; p < size; ++p)
  {
    if (grid.Material[p] != Outside)
    {
      const double r = std::max<double>(
        density[p] / static_cast<double>(maximum), static_cast<double>(DensityFloorFraction));
      w[p] = static_cast<float>(std::pow(r, 0.6));
      total += w[p];
      largest = std::max(largest, w[p]);
    }
  }
  double lambda = n / total;
  if (lambda * largest > cap)
  {
    // Water filling: the k largest weights capped, lambda = (n - k cap) / (the other weights).
    std::vector<float> sorted;
    sorted.reserve(domainVoxels);
    for (std::size_t p = 0; p < size; ++p)
    {
      if (grid.Material[p] != Outside)
      {
        sorted.push_back(w[p]);
      }
    }
    std::sort(sorted.begin(), sorted.end(), std::greater<float>());
    double rest = total;
    for (std::size_t k = 0; k < sorted.size(); ++k)
    {
      // With the first k capped: is the (k+1)-th below the cap?
      const double candidate = (n - k * cap) / rest;
      if (candidate * sorted[k] <= cap)
      {
        lambda = candidate;
        break;
      }
      rest -= sorted[k];
    }
  }
  for (std::size_t p = 0; p < size; ++p)
  {
    if (grid.Material[p] != Outside)
    {
      w[p] = static_cast<float>(std::min(lambda * w[p], cap));
    }
  }
  return w;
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

void FillResult(const LabelGrid& grid, cvd::CVDLevel& level, double unit, ClusteringResult& result)
{
  const double unit3 = unit * unit * unit, unit5 = unit3 * unit * unit;
  result.Sites.resize(level.Clusters.size());
  for (std::size_t c = 0; c < level.Clusters.size(); ++c)
  {
    const cvd::ClusterSums& sums = level.Clusters[c];
    ClusterSite& site = result.Sites[c];
    Vec3 z = level.Site(sums);
    for (int a = 0; a < 3; ++a)
    {
      z[a] = (z[a] - level.Shift()[a]) * unit;
    }
    site.Position = grid.Geometry.ToWorld(z);
    site.Class = static_cast<VertexClass>(level.TopClass(sums) - 1);
    site.Energy = std::max(0.0, sums.E) * unit5;
    site.Mass = sums.M * unit3;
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

ClusteringResult DiscreteCVD::Run(const LabelGrid& inputGrid,
  const std::vector<float>& density,
  Progress& progress) const
{
  // 1. Validate the input.
  const auto& dims = inputGrid.Geometry.Dims;
  if (dims[0] <= 0 || dims[1] <= 0 || dims[2] <= 0 ||
      inputGrid.Material.size() != inputGrid.Geometry.NumberOfVoxels())
  {
    return Failure(StopReason::Error, "the label grid is empty or its size does not match");
  }
  if (inputGrid.Geometry.NumberOfVoxels() >= std::numeric_limits<std::uint32_t>::max())
  {
    return Failure(StopReason::Error, "the grid has more than 2^32 voxels");
  }
  const auto& spacing = inputGrid.Geometry.Spacing;
  if (!(std::isfinite(spacing[0]) && std::isfinite(spacing[1]) && std::isfinite(spacing[2]) &&
        spacing[0] > 0 && spacing[1] > 0 && spacing[2] > 0))
  {
    return Failure(StopReason::Error, "the voxel spacing must be positive and finite");
  }
  const std::size_t allDomainVoxels = inputGrid.NumberOfDomainVoxels();
  if (allDomainVoxels == 0)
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
  const float maximum = DensityMaximum(inputGrid, density, message);
  if (maximum < 0)
  {
    return Failure(StopReason::Error, message);
  }
  const auto warn = [&message](const std::string& text)
  { message += (message.empty() ? "" : "; ") + text; };
  int n = Parameters.NumberOfClusters;
  if (static_cast<std::size_t>(n) > allDomainVoxels)
  {
    n = static_cast<int>(allDomainVoxels);
    warn("NumberOfClusters " + std::to_string(Parameters.NumberOfClusters) + " clamped to the " +
         std::to_string(allDomainVoxels) + " domain voxels");
  }

  // 2. The 6-connected components of the domain. A component of fewer voxels than a mean
  //    cluster is left out (one site cannot mesh it, and specks of noise would take the sites
  //    of the large parts), unless KeepAllComponents; the largest is always kept. Each kept
  //    component gets at least min(4, its voxels / mean cluster) clusters (at least 1): a
  //    component of 4 or more mean clusters has the 4 sites of a tet.
  DomainComponents components = FindComponents(inputGrid);
  ClusteringResult result;
  result.NumberOfComponents = components.List.size();
  std::vector<int> minimum;
  std::vector<std::int32_t> renumber(components.List.size(), -1);
  std::size_t largest = 0;
  for (std::size_t c = 1; c < components.List.size(); ++c)
  {
    largest = components.List[c].Voxels > components.List[largest].Voxels ? c : largest;
  }
  std::size_t keptVoxels = 0;
  for (std::size_t c = 0; c < components.List.size(); ++c)
  {
    SmallComponent& component = components.List[c];
    const double clusters = static_cast<double>(component.Voxels) * n / allDomainVoxels;
    component.KeptFromN = static_cast<long long>(
      (allDomainVoxels + component.Voxels - 1) / component.Voxels); // ceil(D / voxels)
    if (clusters >= 1 || c == largest || Parameters.KeepAllComponents)
    {
      renumber[c] = static_cast<std::int32_t>(minimum.size());
      minimum.push_back(std::clamp(static_cast<int>(clusters), 1, 4));
      keptVoxels += component.Voxels;
    }
    else
    {
      result.LeftOutComponents.push_back(component);
    }
  }
  LabelGrid reduced;
  const bool leftOut = !result.LeftOutComponents.empty();
  if (leftOut)
  {
    reduced.Geometry = inputGrid.Geometry;
    reduced.LabelValues = inputGrid.LabelValues;
    reduced.Material = inputGrid.Material;
    for (std::size_t p = 0; p < reduced.Material.size(); ++p)
    {
      if (components.Id[p] >= 0 && renumber[components.Id[p]] < 0)
      {
        reduced.Material[p] = Outside;
      }
    }
    std::stable_sort(result.LeftOutComponents.begin(),
      result.LeftOutComponents.end(),
      [](const SmallComponent& a, const SmallComponent& b) { return a.Voxels > b.Voxels; });
    std::string names;
    const std::size_t shown = std::min<std::size_t>(result.LeftOutComponents.size(), 10);
    for (std::size_t c = 0; c < shown; ++c)
    {
      const SmallComponent& s = result.LeftOutComponents[c];
      names += (c ? ", " : "") + std::string("label ") +
               std::to_string(inputGrid.LabelValues[s.Material]) + (s.Mixed ? "+" : "") + " (" +
               std::to_string(s.Voxels) + " voxels, kept from N >= " + std::to_string(s.KeptFromN) +
               ")";
    }
    if (shown < result.LeftOutComponents.size())
    {
      names += " and " + std::to_string(result.LeftOutComponents.size() - shown) + " smaller";
    }
    warn(std::to_string(result.LeftOutComponents.size()) + " of the " +
         std::to_string(components.List.size()) +
         " connected components are smaller than a mean cluster at N = " + std::to_string(n) +
         " and left out of the mesh: " + names + " (KeepAllComponents keeps every component)");
  }
  if (minimum.size() > 1)
  {
    for (std::int32_t& id : components.Id)
    {
      id = id >= 0 ? renumber[id] : -1;
    }
  }
  else
  {
    std::vector<std::int32_t>().swap(components.Id); // one component: its minimum <= 4 <= N
  }
  const LabelGrid& grid = leftOut ? reduced : inputGrid;
  const std::size_t domainVoxels = keptVoxels;
  const int required = std::accumulate(minimum.begin(), minimum.end(), 0);
  if (required > n)
  {
    warn("NumberOfClusters raised from " + std::to_string(n) + " to " + std::to_string(required) +
         " so that each of the " + std::to_string(minimum.size()) +
         " components gets a site (KeepAllComponents)");
    n = required;
  }
  if (static_cast<std::size_t>(n) > domainVoxels)
  {
    n = static_cast<int>(domainVoxels); // only when components were left out
  }
  const int threads =
    Parameters.NumberOfThreads > 0 ? Parameters.NumberOfThreads : omp_get_max_threads();
  const int maxPasses = std::max(0, Parameters.MaximumNumberOfPasses);
  const bool constrain = Parameters.ConstrainBoundarySites;

  // 3. The clustering's density (see PointDensity), in the length unit of the smallest spacing:
  //    the sums do not depend on the scale of the image or of the density.
  const double unit = std::min({ spacing[0], spacing[1], spacing[2] });
  std::vector<float> level0Density = PointDensity(grid, density, maximum, domainVoxels, n);
  double smallClusters = SmallClusterVoxels(level0Density, domainVoxels, n);
  float level0Floor = 1.0f;
  if (!level0Density.empty())
  {
    level0Floor = std::numeric_limits<float>::max();
    for (float& w : level0Density) // sites per voxel -> rho' = w^(5/3)
    {
      if (w > 0)
      {
        w = static_cast<float>(std::pow(static_cast<double>(w), 5.0 / 3.0));
        level0Floor = std::min(level0Floor, w);
      }
    }
  }

  // 4. The coarse-to-fine chain of grids (level 0 is the input).
  std::vector<std::unique_ptr<LabelGrid>> grids;
  std::vector<std::vector<float>> densities(1);
  std::vector<float> floors{ level0Floor };
  const LabelGrid* current = &grid;
  const float* currentDensity = level0Density.empty() ? nullptr : level0Density.data();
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
    shifts[0][a] = -0.5 * (dims[a] - 1) * (spacing[a] / unit); // centred: less cancellation
  }
  for (std::size_t l = 1; l < shifts.size(); ++l)
  {
    const LabelGrid& finer = l == 1 ? grid : *grids[l - 2];
    for (int a = 0; a < 3; ++a)
    {
      shifts[l][a] = shifts[l - 1][a] + 0.5 * (finer.Geometry.Spacing[a] / unit);
    }
  }

  // 5. Coarsest level: classify, seed, grow, repair, passes; then each finer level: project,
  //    repair, passes. Level 0's passes are the ones reported in EnergyPerPass. A coarse level
  //    whose domain has more components than clusters is skipped (level 0 then seeds).
  result.Message = message;
  std::unique_ptr<cvd::CVDLevel> coarser;
  bool converged = false;
  bool aborted = false;
  const int levels = static_cast<int>(grids.size()) + 1;
  for (int l = levels - 1; l >= 0; --l)
  {
    const LabelGrid& levelGrid = l == 0 ? grid : *grids[l - 1];
    const float* levelDensity =
      l == 0 ? (level0Density.empty() ? nullptr : level0Density.data()) : densities[l].data();
    auto level = std::make_unique<cvd::CVDLevel>(
      levelGrid, levelDensity, floors[l], unit, shifts[l], constrain, threads);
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
      if (l > 0)
      {
        continue; // the next finer level seeds
      }
      return Failure(StopReason::Error,
        "the domain has more 6-connected components than NumberOfClusters (" + std::to_string(n) +
          "): every cluster must be connected");
    }
    if (l == 0)
    {
      if (minimum.size() > 1)
      {
        level->EnsureMinimumClusters(components.Id, minimum);
      }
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
      // 6. Safety net: the moves keep clusters connected, so this normally changes nothing.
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
      // 7. The result in world coordinates.
      progress.Report(0.97, "Clustering: output");
      FillResult(grid, *level, unit, result);
    }
    else
    {
      coarser = std::move(level);
    }
  }
  const double unit5 = std::pow(unit, 5);
  for (double& e : result.EnergyPerPass)
  {
    e *= unit5;
  }
  result.Reason = converged ? StopReason::Converged : StopReason::PassLimit;
  progress.Report(1.0, "Clustering: done");
  return result;
}
} // namespace voxeltet
