// One level of the clustering (see CVDLevel.h for the map of the stage's files):
//   CVDLevel      the level's sums in its length unit, its voxel graph
//   Classify      the voxel classes from the label sets (VoxelGraph::LabelSet)
//   AddBoundaryTerms  a boundary voxel's beta_p, normal and label set (MakeElement, in the .h)
//   ProjectFrom   the clusters of the coarser level onto this one
//   Reset         every cluster's sums from its voxels, every cluster-boundary voxel queued
#include "Clustering/CVDLevel.h"

#include "Common/Parallel.h"
#include "Common/Vec3.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

namespace voxeltet
{
namespace cvd
{
namespace
{
constexpr std::size_t None = std::numeric_limits<std::size_t>::max();
constexpr std::int64_t Grain = 1 << 16; // voxels per chunk of the parallel loops
} // namespace

void SwapQueue::Clear(std::size_t clusters)
{
  const std::size_t words = Domain.size();
  Current.assign(words, 0);
  Next.assign(words, 0);
  Deferred.assign(words, 0);
  Threshold.assign(NumberOfDomainVoxels(), -1.0);
  Drift.assign(clusters, 0.0);
  Bounded = false;
  for (auto& refused : Refused)
  {
    std::fill(refused.begin(), refused.end(), Refusal{});
  }
}

void SwapQueue::Enqueue(std::size_t p)
{
  std::atomic_ref<std::uint64_t>(Next[p >> 6])
    .fetch_or(std::uint64_t(1) << (p & 63), std::memory_order_relaxed);
}

CVDLevel::CVDLevel(const LabelGrid& grid,
  const float* density,
  float densityFloor,
  double unit,
  const Vec3& shift,
  bool constrain,
  int threads)
  : LevelGrid(grid)
  , Density(density)
  , DensityFloor(densityFloor)
  , LevelSpacing{ grid.Geometry.Spacing[0] / unit,
    grid.Geometry.Spacing[1] / unit,
    grid.Geometry.Spacing[2] / unit }
  , GridShift(shift)
  , Energy(constrain,
      { grid.Geometry.Spacing[0] / unit,
        grid.Geometry.Spacing[1] / unit,
        grid.Geometry.Spacing[2] / unit })
  , Threads(std::max(1, threads))
  , VoxelVolume(LevelSpacing[0] * LevelSpacing[1] * LevelSpacing[2])
  , VoxelNeighbours(grid.Geometry, Threads)
  , Visited(grid.Geometry.NumberOfVoxels())
{
  // A relative change of mass of 1 counts as one voxel edge of drift, and a threshold allows at
  // most half an edge: the masses stay above exp(-1/2) of theirs (SwapPasses.cxx, MoveSlack).
  // (Until session 18 two edges, a quarter of the mass: the mass was then 40 % of the drift of a
  // move on the sphere 200^3 at N 36000, whose weights m M / (M +- m) hardly depend on it.)
  Queue.MassScale = std::cbrt(VoxelVolume);
  Queue.MaximumSlack = 0.5 * std::cbrt(VoxelVolume);
  Queue.MassShrink = std::exp(-Queue.MaximumSlack / Queue.MassScale);
  Queue.Build(grid.Material); // the density's slots (Mass) are needed from the seeding on
}

double CVDLevel::SeedWeight(std::size_t p) const
{
  return Density
           ? std::pow(static_cast<double>(std::max(Density[Queue.Slot(p)], DensityFloor)), 0.6)
           : 1.0;
}

void CVDLevel::Classify()
{
  const auto& mat = LevelGrid.Material;
  const std::int64_t n = static_cast<std::int64_t>(LevelGrid.Geometry.NumberOfVoxels());
  VoxelClass.assign(static_cast<std::size_t>(n), 0);
  DomainVoxels = ParallelReduce(
    0,
    n,
    Grain,
    Threads,
    nullptr,
    std::size_t(0),
    [&](std::int64_t lo, std::int64_t hi)
    {
      std::size_t domain = 0;
      for (std::int64_t p = lo; p < hi; ++p)
      {
        if (mat[p] == Outside)
        {
          continue;
        }
        ++domain;
        int ijk[3];
        VoxelNeighbours.IJK(static_cast<std::size_t>(p), ijk);
        std::int32_t labels[7];
        const int distinct =
          VoxelNeighbours.LabelSet(mat, static_cast<std::size_t>(p), ijk, labels);
        VoxelClass[p] = static_cast<std::uint8_t>(std::min(distinct, 4));
      }
      return domain;
    },
    [](std::size_t a, std::size_t b) { return a + b; });
}

void CVDLevel::AddBoundaryTerms(std::size_t p, const int ijk[3], Element& e) const
{
  // Out of line, so that MakeElement stays small for the interior voxels of TryMoves.
  const auto& dims = LevelGrid.Geometry.Dims;
  // beta_p: the mean of the centres of the faces that lie on dO (Documentation/Algorithm.md
  // section 3).
  const std::int32_t own = LevelGrid.Material[p];
  Vec3 sum{ 0, 0, 0 };
  int faces = 0;
  int way[3] = { 0, 0, 0 };         // +1 or -1: the voxel faces one way along the axis
  std::int32_t other = Outside;     // the label beyond its faces on dO (one label for class 2)
  std::int32_t labels[7] = { own }; // the label set (VoxelGraph::LabelSet), from the same faces
  int n = 1;
  for (int a = 0; a < 3; ++a)
  {
    for (int d = -1; d <= 1; d += 2)
    {
      const int c = ijk[a] + d;
      const std::int32_t beyond = c < 0 || c >= dims[a]
                                    ? ImageSide(a, d)
                                    : LevelGrid.Material[p + d * VoxelNeighbours.Stride(a)];
      n = InsertLabel(labels, n, beyond);
      if (beyond != own)
      {
        sum[a] += 0.5 * d * LevelSpacing[a];
        ++faces;
        way[a] += d;
        other = beyond;
      }
    }
  }
  // Normal (the sides of a thin part, ClusterEnergy.cxx), on interfaces only, oriented from the
  // smaller label of the pair to the larger: the voxels of both labels on one interface face one
  // way, the two faces of a sheet opposite ways.
  const int orientation = e.Class == 2 ? (own < other ? 1 : -1) : 0;
  for (int a = 0; a < 3; ++a)
  {
    e.Normal[a] = static_cast<std::int8_t>(way[a] * orientation);
  }
  for (int b = 0; b < 3; ++b)
  {
    e.Beta[b] = e.Gamma[b] + sum[b] / faces;
  }
  // The label set's key: the sorted labels hashed (FNV-1a over 32-bit words); never 0.
  std::uint64_t key = 1469598103934665603ull;
  for (int t = 0; t < n; ++t)
  {
    key = (key ^ static_cast<std::uint32_t>(labels[t])) * 1099511628211ull;
  }
  e.LabelSet = key | 1;
}

void CVDLevel::ProjectFrom(const CVDLevel& coarse)
{
  const auto& geo = LevelGrid.Geometry;
  const auto& cgeo = coarse.Grid().Geometry;
  const auto& mat = LevelGrid.Material;
  const std::int64_t n = static_cast<std::int64_t>(geo.NumberOfVoxels());
  ClusterId.assign(static_cast<std::size_t>(n), Outside);
  ParallelFor(0,
    n,
    Grain,
    Threads,
    nullptr,
    [&](std::int64_t lo, std::int64_t hi, int)
    {
      for (std::int64_t p = lo; p < hi; ++p)
      {
        if (mat[p] != Outside)
        {
          int i, j, k;
          geo.IJK(static_cast<std::size_t>(p), i, j, k);
          const std::int32_t c = coarse.ClusterId[cgeo.Index(i / 2, j / 2, k / 2)];
          ClusterId[p] = c >= 0 ? c : Unassigned;
        }
      }
    });
  Clusters.assign(coarse.Clusters.size(), ClusterSums{});
}

void CVDLevel::Reset()
{
  const std::size_t n = LevelGrid.Geometry.NumberOfVoxels();
  std::fill(Clusters.begin(), Clusters.end(), ClusterSums{});
  Anchor.assign(Clusters.size(), None);
  Queue.Clear(Clusters.size());
  for (std::size_t p = 0; p < n; ++p)
  {
    const std::int32_t c = ClusterId[p];
    if (c < 0)
    {
      continue;
    }
    Clusters[c].Add(MakeElement(p), 1);
    if (Anchor[c] == None)
    {
      Anchor[c] = p;
    }
    std::size_t nb[6];
    const int k = VoxelNeighbours.Neighbours(p, nb);
    for (int t = 0; t < k; ++t)
    {
      if (ClusterId[nb[t]] >= 0 && ClusterId[nb[t]] != c)
      {
        Queue.Enqueue(p);
        break;
      }
    }
  }
  for (ClusterSums& c : Clusters)
  {
    Energy.Refresh(c);
  }
}

double CVDLevel::SiteMotion(std::vector<Vec3>& sites) const
{
  // The mean over the clusters of |z_i - z_i'|^2 / h_i^2 with h_i = V_i^(1/3), the edge of a
  // cube of the cluster's volume (its spacing to the next sites, up to a factor): a graded
  // clustering's small clusters count as much as its large ones.
  const std::size_t n = Clusters.size();
  const bool first = sites.size() != n;
  sites.resize(n);
  const double voxel = LevelSpacing[0] * LevelSpacing[1] * LevelSpacing[2];
  double sum = 0;
  for (std::size_t c = 0; c < n; ++c)
  {
    const ClusterSums& sums = Clusters[c];
    if (sums.Size <= 0)
    {
      continue;
    }
    const Vec3 z = Energy.Site(sums);
    if (!first)
    {
      const double volume = sums.Size * voxel;
      sum += SquaredDistance(z, sites[c]) / std::cbrt(volume * volume);
    }
    sites[c] = z;
  }
  return first || n == 0 ? 0.0 : sum / static_cast<double>(n);
}

double CVDLevel::TotalEnergy() const
{
  double total = 0;
  for (const ClusterSums& c : Clusters)
  {
    total += c.Energy;
  }
  return total;
}
} // namespace cvd
} // namespace voxeltet
