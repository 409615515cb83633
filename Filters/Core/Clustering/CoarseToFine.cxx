// The clustering's density and the coarse-to-fine chain (see CoarseToFine.h).
#include "Clustering/CoarseToFine.h"

#include "Clustering/ClusterCap.h"
#include "Clustering/DomainIndex.h"

#include "Common/Parallel.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>

namespace voxeltet
{
namespace cvd
{
namespace
{
// Coarse-to-fine: a level is added while its typical clusters (see TypicalClusterVoxels) keep
// this many voxels, so the coarsest clustering is still a meaningful CVD and each finer level
// mostly moves boundaries.
constexpr double MinVoxelsPerCluster = 8.0;
// The quantile of the expected cluster sizes that counts as "typical": the 20 % quantile, so
// that thin parts holding under a fifth of the domain do not keep the whole chain fine. (The
// 1 % quantile never allowed a coarse level on a medial-axis density capped at
// MinimumClusterVoxels = 24 < 8 x 8. The 10 % quantile gave the CT-like case one coarse level
// only although its clusters average 1500 voxels (10 % quantile 281 voxels, 20 % 1484): it ran
// 123 passes on its 7.5 M voxels, 100 s CPU; with a second coarse level 87 passes, 62 s,
// misclassified 7.8 % against 9.2 %. The liver (20 % quantile 516) keeps one: its next level
// would average 6 voxels per cluster. The median and the quartile also coarsened the 48^3
// dumbbell (20 % quantile 58 voxels < 64: not coarsened), whose rod then kept 2 clusters
// across instead of 3.)
constexpr double TypicalClusterQuantile = 0.2;
constexpr int MinCoarseDim = 4;
// Densities are floored at this fraction of the maximum, so that every mass is positive.
constexpr float DensityFloorFraction = 1e-6f;
// Where labels meet (JunctionMinimumCluster) the cap is at least a fraction of the mean cluster
// (domain voxels / N; ClusteringParameters::JunctionClusterFraction, default 0.8): a budget that
// cannot resolve the medial axis's features spreads its sites nearly evenly
// (Documentation/Algorithm.md section 3, the budget's cap). Measured on aal N 5000 (CLI defaults;
// mean Q4, min dihedral, tets below 18 deg, misclassified): 0 (the cap 24 alone) 0.637, 12.73,
// 225, 13.39 %; 0.2 0.662, 13.18, 55, 12.32 %; 0.42 0.707, 12.73, 47, 10.97 %; 0.6 0.732, 16.32,
// 8, 10.10 %; 0.8 0.757, 13.77, 4, 9.94 %; a uniform density 0.778, 12.34, 11, 10.23 %.

// The expected size in voxels of the typical clusters: a CVD of density rho has about
// rho^(3/5) points per unit volume in 3D (Gersho), so with the clustering's density the voxel p
// expects sites[p] = n rho_p^(3/5) / sum_q rho_q^(3/5) sites, and its cluster 1 / sites[p]
// voxels; this is the TypicalClusterQuantile quantile of those sizes over the domain.
double TypicalClusterVoxels(const std::vector<float>& sites, std::size_t domainVoxels, int n)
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
  // A quantile q of the cluster sizes is the quantile 1 - q of the weights.
  const std::size_t k =
    static_cast<std::size_t>((1 - TypicalClusterQuantile) * (weights.size() - 1));
  std::nth_element(weights.begin(), weights.begin() + k, weights.end());
  return 1.0 / weights[k];
}

// values (per voxel of grid, or empty) cut to its domain voxels, in voxel order, in place.
void KeepDomainValues(const LabelGrid& grid, std::vector<float>& values)
{
  if (values.empty())
  {
    return;
  }
  std::size_t kept = 0;
  for (std::size_t p = 0; p < values.size(); ++p)
  {
    if (grid.Material[p] != Outside)
    {
      values[kept++] = values[p];
    }
  }
  values.resize(kept);
  values.shrink_to_fit();
}

// Water filling of the point density w (summing to total) under the per-voxel caps 1 / m_p:
// lambda w_p capped at 1 / m_p, lambda such that the sum is n. The voxels are capped in the
// order of their thresholds 1 / (m_p w_p); with the first k capped, lambda = (n - their caps)
// / (the other weights). The capped sum is kept as a count per m, so that with one m it is
// k / m to the bit (the same as a single cap). The caps sum to more than n (at least one cap
// of 24 per 24 voxels: PointDensity).
std::vector<float> CappedDensity(const LabelGrid& grid,
  std::vector<float> w,
  double total,
  const std::vector<std::uint8_t>& minimum,
  int n,
  double junction)
{
  // m_p = JunctionMinimumCluster stands for the junctions' cap, junction (PointDensity), the
  // codes above it for that cap graded near thin labels (GradeJunctionCaps).
  double sizes[LastGradedJunctionCode + 1] = {};
  double caps[LastGradedJunctionCode + 1] = {};
  for (int m = EndMinimumCluster; m <= LastGradedJunctionCode; ++m)
  {
    sizes[m] = m >= JunctionMinimumCluster ? JunctionCap(m, junction) : m;
    caps[m] = 1.0 / sizes[m];
  }
  std::size_t count[LastGradedJunctionCode + 1] = {};
  struct Weight
  {
    float W;
    std::uint8_t M;
  };
  const std::size_t size = grid.Material.size();
  for (std::size_t p = 0; p < size; ++p)
  {
    count[minimum[p]] += grid.Material[p] != Outside;
  }
  const auto capped = [&]()
  {
    double sum = 0;
    for (int m = EndMinimumCluster; m <= LastGradedJunctionCode; ++m)
    {
      sum += count[m] * caps[m];
    }
    return sum;
  };
  std::vector<Weight> sorted;
  sorted.reserve(std::accumulate(std::begin(count), std::end(count), std::size_t{ 0 }));
  for (std::size_t p = 0, k = 0; p < size; ++p)
  {
    if (grid.Material[p] != Outside)
    {
      sorted.push_back({ w[k++], minimum[p] });
    }
  }
  std::fill(std::begin(count), std::end(count), std::size_t{ 0 });
  std::sort(sorted.begin(),
    sorted.end(),
    [&sizes](const Weight& a, const Weight& b) { return sizes[a.M] * a.W > sizes[b.M] * b.W; });
  double lambda = n / total, rest = total;
  for (const Weight& v : sorted)
  {
    // With the voxels before v capped: is v below its cap?
    const double candidate = (n - capped()) / rest;
    if (candidate * v.W <= caps[v.M])
    {
      lambda = candidate;
      break;
    }
    rest -= v.W;
    ++count[v.M];
  }
  for (std::size_t p = 0, k = 0; p < size; ++p)
  {
    if (grid.Material[p] != Outside)
    {
      w[k] = static_cast<float>(std::min(lambda * w[k], caps[minimum[p]]));
      ++k;
    }
  }
  return w;
}

// The share of the sites that the thin parts' ends may draw off the rest where the density is
// otherwise uniform (UniformBesideThinEnds): beyond it the ends are no longer a local feature
// but the part itself (the grey skull, 22490 voxels, 3034 of them within reach of an end, asks
// for 60 % of N 1000 more than a uniform share there; the armadillo's ears and tail 0.5 % of
// N 13000).
constexpr double ThinEndsShare = 0.02;

// The point density where the mean cluster is under the largest cap: uniform (empty), but
// where a thin part's end asks for clusters smaller than the mean (MinimumClusterSizes: codes
// under SmallestMinimumCluster lie within a few voxels of an end, Algorithm.md section 3):
// there one site per m_p voxels, elsewhere the same share each, summing to n. Without it every
// cluster at a blunt end of a rod a few voxels across is as large as the mean, and its chords
// cut the end (the armadillo's ears at N 13000, 20.9 voxels a cluster: 2.26 voxels off). When
// the ends would draw more than ThinEndsShare of n over their uniform share the density stays
// uniform (the skull at N 1000: with the ends' excess scaled down to 2 % of N instead,
// misclassified 5.84 -> 7.39 %, median volume error 2.37 -> 3.67 %).
std::vector<float> UniformBesideThinEnds(const LabelGrid& grid,
  std::size_t domainVoxels,
  int n,
  int threads)
{
  const double mean = static_cast<double>(domainVoxels) / n;
  std::vector<std::uint8_t> minimum = MinimumClusterSizes(grid, threads);
  const auto isEnd = [&](std::uint8_t m)
  { return m != 0 && m < mean && m < SmallestMinimumCluster; };
  double ends = 0, excess = 0;
  for (const std::uint8_t m : minimum)
  {
    if (isEnd(m))
    {
      ends += 1;
      excess += 1.0 / m - 1.0 / mean;
    }
  }
  if (ends == 0 || excess > ThinEndsShare * n)
  {
    return {};
  }
  const double rest = (n - ends / mean - excess) / (static_cast<double>(domainVoxels) - ends);
  std::vector<float> w;
  w.reserve(domainVoxels);
  for (std::size_t p = 0; p < minimum.size(); ++p)
  {
    if (grid.Material[p] != Outside)
    {
      const std::uint8_t m = minimum[p];
      w.push_back(static_cast<float>(isEnd(m) ? 1.0 / m : rest));
    }
  }
  return w;
}

// The clustering's point density (expected sites per voxel), from the input density: rho is
// divided by its maximum (so that a constant factor of the density changes nothing: the
// division is correctly rounded), floored at DensityFloorFraction, raised to 3/5 (Gersho) and
// scaled to sum to n over the domain; where a cluster would then be smaller than the voxel's
// minimum m_p (MinimumClusterSizes: 24, fewer where the domain is thin) it is capped at 1 / m_p
// and the rest scaled up again (water filling), so that the total stays n. Without the cap the
// medial-axis density of a label map with thin parts (h = one voxel wherever two labels
// interleave) asks for clusters of about 9 voxels, which the passes shrink to 1..4 voxels: a
// cluster that small cannot be centroidal on the grid, its site sits on a voxel face, and the
// Delaunay triangulation of such sites no longer follows the clusters (dual agreement 0.45
// against 0.66 with a uniform density on aal), so that the label vote of the dual pinches its
// materials (aal at N = 20000: 11196 pinched stars for the fallback repair, 97.7 % of the voxels
// in a tet of another label after it; with the cap: no fallback, 10.4 % at the dual). Empty when
// the result is uniform. w: the input density, turned into the point density in place.
std::vector<float> PointDensity(const LabelGrid& grid,
  std::vector<float> w,
  float maximum,
  std::size_t domainVoxels,
  int n,
  double junctionFraction,
  int threads)
{
  if (w.empty())
  {
    return {};
  }
  if (domainVoxels <= static_cast<std::size_t>(n) * LargestMinimumCluster)
  {
    // The mean cluster is under the largest cap: the grid limits every part alike (a smaller
    // cap in the thin parts then drew the sites off the rest: the skull at N 1000, 22490
    // voxels, misclassified 7.18 -> 9.24 %), but for the ends of thin parts.
    return UniformBesideThinEnds(grid, domainVoxels, n, threads);
  }
  // Where labels meet, a coarse budget cannot resolve the medial axis's features (h of one or
  // two voxels wherever labels interleave: on aal 20 % of the domain asks for 73 % of the sites):
  // the cap there is at least junctionFraction of the mean cluster. The smallest cap is
  // then the junctions' (with one label there are none).
  const double junction = grid.NumberOfMaterials() > 1
                            ? std::max<double>(LargestMinimumCluster,
                                junctionFraction * static_cast<double>(domainVoxels) / n)
                            : LargestMinimumCluster;
  const double cap = 1.0 / junction;
  const std::size_t size = w.size();
  double total = 0;
  float largest = 0;
  for (std::size_t p = 0; p < size; ++p)
  {
    if (grid.Material[p] != Outside)
    {
      const double r = std::max<double>(
        w[p] / static_cast<double>(maximum), static_cast<double>(DensityFloorFraction));
      w[p] = static_cast<float>(std::pow(r, 0.6));
      total += w[p];
      largest = std::max(largest, w[p]);
    }
  }
  // From here on per domain voxel (DomainIndex's slots), before the caps' passes make their own
  // per-voxel arrays beside it.
  KeepDomainValues(grid, w);
  const double lambda = n / total;
  if (lambda * largest <= cap)
  {
    for (float& v : w)
    {
      v = static_cast<float>(lambda * v); // no voxel reaches even the largest cap
    }
    return w;
  }
  std::vector<std::uint8_t> minimum = MinimumClusterSizes(grid, threads);
  GradeJunctionCaps(grid, junction, threads, minimum);
  return CappedDensity(grid, std::move(w), total, minimum, n, junction);
}

// One block of Coarsen: the material (Outside when fewer than half of the children are in the
// domain) and the summed density of the domain children.
std::int32_t CoarsenBlock(const LabelGrid& fine,
  const float* fineDensity,
  const DomainIndex* fineSlots,
  float fineFloor,
  int I,
  int J,
  int K,
  float& density)
{
  const auto& fd = fine.Geometry.Dims;
  std::int32_t labels[8];
  int count = 0;
  int children = 0;
  density = 0;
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
          density += fineDensity
                       ? std::max(fineDensity[fineSlots ? fineSlots->Slot(p) : p], fineFloor)
                       : 1.0f;
        }
      }
  if (2 * count < children)
  {
    return Outside;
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
  return best;
}

// The next coarser level: 2x2x2 blocks; a block is in the domain when at least half of its
// children are (a dilated coarse domain pushes the boundary clusters outwards and ends in a
// worse minimum; parts too thin to survive are grown into by the repair after projection), with
// the most frequent child material (ties: the smallest index), and the density that keeps the
// block's mass equal to the sum of its domain children's masses.
void Coarsen(const LabelGrid& fine,
  const float* fineDensity,
  const DomainIndex* fineSlots,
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
  const std::int64_t n = static_cast<std::int64_t>(coarse.Geometry.NumberOfVoxels());
  coarse.Material.assign(static_cast<std::size_t>(n), Outside);
  coarseDensity.assign(static_cast<std::size_t>(n), 0.0f);
  ParallelFor(0,
    n,
    1 << 14,
    threads,
    nullptr,
    [&](std::int64_t lo, std::int64_t hi, int)
    {
      for (std::int64_t c = lo; c < hi; ++c)
      {
        int I, J, K;
        coarse.Geometry.IJK(static_cast<std::size_t>(c), I, J, K);
        float density = 0;
        const std::int32_t material =
          CoarsenBlock(fine, fineDensity, fineSlots, fineFloor, I, J, K, density);
        if (material != Outside)
        {
          coarse.Material[c] = material;
          coarseDensity[c] = density / 8;
        }
      }
    });
}

} // namespace

namespace
{
/// Level 0's sites per voxel w turned into the mass rho' = w^(5/3) in place; returns the least
/// positive one (1 for an empty level). In parallel: a pow per voxel was half of BuildLevels; the
/// floor is a minimum, the same in any order.
float ToMassDensity(std::vector<float>& level0, int threads)
{
  if (level0.empty())
  {
    return 1.0f;
  }
  return ParallelReduce(
    0,
    static_cast<std::int64_t>(level0.size()),
    1 << 16,
    threads,
    nullptr,
    std::numeric_limits<float>::max(),
    [&](std::int64_t lo, std::int64_t hi)
    {
      float floor = std::numeric_limits<float>::max();
      for (std::int64_t p = lo; p < hi; ++p)
      {
        float& w = level0[p];
        if (w > 0)
        {
          w = static_cast<float>(std::pow(static_cast<double>(w), 5.0 / 3.0));
          floor = std::min(floor, w);
        }
      }
      return floor;
    },
    [](float a, float b) { return std::min(a, b); });
}
} // namespace

LevelChain BuildLevels(const LabelGrid& grid,
  std::vector<float> density,
  float maximum,
  std::size_t domainVoxels,
  int n,
  double junctionFraction,
  double unit,
  int threads)
{
  // Level 0: the clustering's density (see PointDensity), sites per voxel -> rho' = w^(5/3).
  LevelChain chain;
  chain.Input = &grid;
  chain.Densities.push_back(
    PointDensity(grid, std::move(density), maximum, domainVoxels, n, junctionFraction, threads));
  std::vector<float>& level0 = chain.Densities[0];
  double typicalClusters = TypicalClusterVoxels(level0, domainVoxels, n);
  chain.Floors.push_back(ToMassDensity(level0, threads));
  // The coarser levels, while their typical clusters keep MinVoxelsPerCluster voxels.
  const LabelGrid* current = &grid;
  const float* currentDensity = chain.Density(0);
  DomainIndex level0Slots;
  if (currentDensity)
  {
    level0Slots.Build(grid.Material);
  }
  while (typicalClusters / 8 >= MinVoxelsPerCluster &&
         *std::min_element(current->Geometry.Dims.begin(), current->Geometry.Dims.end()) >=
           2 * MinCoarseDim)
  {
    auto coarse = std::make_unique<LabelGrid>();
    std::vector<float> coarseDensity;
    // Level 0's density is per domain voxel already (PointDensity), the coarser ones until the end.
    Coarsen(*current,
      currentDensity,
      current == &grid && currentDensity ? &level0Slots : nullptr,
      chain.Floors.back(),
      *coarse,
      coarseDensity,
      threads);
    if (coarse->NumberOfDomainVoxels() < MinVoxelsPerCluster * n)
    {
      break;
    }
    chain.Floors.push_back(chain.Floors.back() / 8);
    chain.Densities.push_back(std::move(coarseDensity));
    chain.Coarse.push_back(std::move(coarse));
    current = chain.Coarse.back().get();
    currentDensity = chain.Densities.back().data();
    typicalClusters /= 8;
  }
  // The coarser levels' densities kept for their domain voxels only, in voxel order, as level
  // 0's (the clustering's mass per domain voxel; the sphere 200^3 level 0: 31.5 -> 12.6 MB).
  for (std::size_t l = 1; l < chain.Densities.size(); ++l)
  {
    KeepDomainValues(chain.Grid(static_cast<int>(l)), chain.Densities[l]);
  }
  // The voxel centres of each level in the unit, level 0 centred (less cancellation).
  const auto& dims = grid.Geometry.Dims;
  const auto& spacing = grid.Geometry.Spacing;
  chain.Shifts.resize(chain.Coarse.size() + 1);
  for (int a = 0; a < 3; ++a)
  {
    chain.Shifts[0][a] = -0.5 * (dims[a] - 1) * (spacing[a] / unit);
  }
  for (std::size_t l = 1; l < chain.Shifts.size(); ++l)
  {
    const LabelGrid& finer = chain.Grid(static_cast<int>(l) - 1);
    for (int a = 0; a < 3; ++a)
    {
      chain.Shifts[l][a] = chain.Shifts[l - 1][a] + 0.5 * (finer.Geometry.Spacing[a] / unit);
    }
  }
  return chain;
}
} // namespace cvd
} // namespace voxeltet
