// Initialisation and connectivity repair of a level (Documentation/Algorithm.md section 3), all
// built on VoxelGraph::FloodFill:
//   SeedAndGrow            N seeds drawn by rho^(3/5), grown all at once (GrowInto)
//   RepairConnectivity     each cluster keeps its heaviest 6-connected piece (CollectCluster);
//                          the rest is released and grown into by the neighbours; released
//                          islands take free ids (AssignOrphanComponents, MergeSmallestCluster);
//                          ids left empty re-seed by splitting the worst clusters
//                          (SplitWorstClusters, SplitCluster)
//   EnsureMinimumClusters  the minimum number of clusters per domain component
#include "Clustering/CVDLevel.h"

#include "Common/Parallel.h"
#include "Common/Vec3.h"

#include <algorithm>
#include <atomic>
#include <limits>
#include <queue>
#include <random>

namespace voxeltet
{
namespace cvd
{
namespace
{
constexpr std::size_t None = std::numeric_limits<std::size_t>::max();

/// Per cluster its first voxel (None when empty) and its voxel count, and the Unassigned voxels:
/// per thread a minimum and integer sums, so the same for any thread count.
void FirstVoxelsAndSizes(const std::vector<std::int32_t>& clusterId,
  std::size_t clusters,
  int team,
  std::vector<std::size_t>& first,
  std::vector<std::size_t>& size,
  long long& unassigned)
{
  constexpr std::int64_t Grain = 1 << 16; // voxels per chunk
  std::vector<std::vector<std::size_t>> firsts(team), counts(team);
  std::vector<long long> released(team, 0);
  ParallelFor(0,
    static_cast<std::int64_t>(clusterId.size()),
    Grain,
    team,
    nullptr,
    [&](std::int64_t lo, std::int64_t hi, int thread)
    {
      std::vector<std::size_t>& f = firsts[thread];
      std::vector<std::size_t>& k = counts[thread];
      if (f.empty())
      {
        f.assign(clusters, None);
        k.assign(clusters, 0);
      }
      for (std::int64_t p = lo; p < hi; ++p)
      {
        const std::int32_t c = clusterId[p];
        released[thread] += c == Unassigned;
        if (c >= 0)
        {
          f[c] = std::min(f[c], static_cast<std::size_t>(p));
          ++k[c];
        }
      }
    });
  size.assign(clusters, 0);
  first.assign(clusters, None);
  unassigned = 0;
  for (int t = 0; t < team; ++t)
  {
    unassigned += released[t];
    for (std::size_t c = 0; c < clusters && !firsts[t].empty(); ++c)
    {
      first[c] = std::min(first[c], firsts[t][c]);
      size[c] += counts[t][c];
    }
  }
}
} // namespace

void CVDLevel::SeedAndGrow(int numberOfClusters, std::uint32_t seed)
{
  // Seed (Documentation/Algorithm.md section 3): N voxels drawn with probability w_p / sum w, by
  // one sweep over sorted uniforms; a draw that hits an already seeded voxel moves on to the next
  // voxel. w_p = rho_p^(3/5), the point density of a CVD of density rho in 3D (Gersho): seeds drawn
  // by m_p crowd the dense parts (by (rho ratio)^(2/5)) and the passes then spend most of their
  // time moving clusters out of them.
  const std::size_t n = LevelGrid.Geometry.NumberOfVoxels();
  const auto& mat = LevelGrid.Material;
  ClusterId.assign(n, Outside);
  double total = 0;
  for (std::size_t p = 0; p < n; ++p)
  {
    if (mat[p] != Outside)
    {
      ClusterId[p] = Unassigned;
      total += SeedWeight(p);
    }
  }
  std::mt19937 engine(seed);
  std::vector<double> draws(numberOfClusters);
  for (double& u : draws)
  {
    u = (engine() + 0.5) * (total / 4294967296.0);
  }
  std::sort(draws.begin(), draws.end());
  std::vector<std::size_t> seeds;
  seeds.reserve(numberOfClusters);
  std::size_t next = 0;
  std::size_t pending = 0;
  double accumulated = 0;
  for (std::size_t p = 0; p < n; ++p)
  {
    if (mat[p] == Outside)
    {
      continue;
    }
    accumulated += SeedWeight(p);
    for (; next < draws.size() && draws[next] < accumulated; ++next)
    {
      ++pending;
    }
    if (pending > 0)
    {
      ClusterId[p] = static_cast<std::int32_t>(seeds.size());
      seeds.push_back(p);
      --pending;
    }
  }
  pending += draws.size() - next;
  for (std::size_t p = 0; p < n && pending > 0; ++p) // draws carried past the last voxel
  {
    if (ClusterId[p] == Unassigned)
    {
      ClusterId[p] = static_cast<std::int32_t>(seeds.size());
      seeds.push_back(p);
      --pending;
    }
  }
  Clusters.assign(numberOfClusters, ClusterSums{});
  GrowInto(std::move(seeds));
}

void CVDLevel::GrowInto(std::vector<std::size_t> front)
{
  // Grow: all clusters at once, breadth first over the 6-connected voxel graph, so that each
  // cluster stays connected to its seed (or to the piece it grows from).
  VoxelNeighbours.FloodFill(front,
    0,
    [this](std::size_t p, std::size_t q)
    {
      if (ClusterId[q] != Unassigned)
      {
        return false;
      }
      ClusterId[q] = ClusterId[p];
      return true;
    });
}

std::vector<std::size_t> CVDLevel::CollectCluster(std::size_t start)
{
  // The 6-connected piece of start's cluster that holds start.
  const std::int32_t c = ClusterId[start];
  std::vector<std::size_t> voxels{ start };
  Visited.Set(start);
  VoxelNeighbours.FloodFill(voxels,
    0,
    [&](std::size_t, std::size_t q)
    {
      if (ClusterId[q] != c || Visited[q])
      {
        return false;
      }
      Visited.Set(q);
      return true;
    });
  for (std::size_t v : voxels)
  {
    Visited.Reset(v);
  }
  return voxels;
}

bool CVDLevel::ClustersConnected(std::vector<std::size_t>& first, long long& unassigned)
{
  // Each cluster's first voxel and voxel count, then per cluster a flood from its first voxel:
  // connected when it reaches them all. (The sequential floods of every piece were 0.17 s CPU after
  // the sphere 200^3's level-0 passes, where no cluster has a second piece.)
  const std::size_t clusters = Clusters.size();
  const int team = std::max(Threads, 1);
  std::vector<std::size_t> size;
  FirstVoxelsAndSizes(ClusterId, clusters, team, first, size, unassigned);
  std::atomic<bool> split{ false };
  std::vector<std::vector<std::size_t>> queues(team);
  ParallelFor(0,
    static_cast<std::int64_t>(clusters),
    64,
    team,
    nullptr,
    [&](std::int64_t lo, std::int64_t hi, int thread)
    {
      for (std::int64_t c = lo; c < hi && !split.load(std::memory_order_relaxed); ++c)
      {
        const std::size_t start = first[c];
        if (start == None)
        {
          continue;
        }
        std::size_t reached = 1;
        Visited.SetConcurrently(start);
        VoxelNeighbours.FloodFront(start,
          queues[thread],
          [&](std::size_t, std::size_t q)
          {
            if (ClusterId[q] != c || !Visited.SetConcurrently(q))
            {
              return false;
            }
            ++reached;
            return true;
          });
        if (reached != size[c])
        {
          split.store(true, std::memory_order_relaxed);
        }
      }
    });
  Visited.Clear();
  return !split.load();
}

std::vector<std::size_t> CVDLevel::ReleaseDetachedPieces(long long& changed)
{
  // Each cluster keeps its heaviest piece; the others become Unassigned (counted in changed,
  // with the voxels that were Unassigned already). Returns per cluster its kept piece's first
  // voxel (None for an empty cluster).
  std::vector<std::size_t> first;
  long long unassigned = 0;
  if (ClustersConnected(first, unassigned))
  {
    changed += unassigned; // one piece each: its first voxel is the kept piece's
    return first;
  }
  const std::size_t n = LevelGrid.Geometry.NumberOfVoxels();
  std::vector<double> mainMass(Clusters.size(), -1);
  std::vector<std::size_t> mainStart(Clusters.size(), None);
  std::vector<std::size_t> pieces;
  for (std::size_t p = 0; p < n; ++p)
  {
    changed += ClusterId[p] == Unassigned;
    if (ClusterId[p] < 0 || Visited[p])
    {
      continue;
    }
    const std::vector<std::size_t> voxels = CollectCluster(p);
    double mass = 0;
    for (std::size_t v : voxels)
    {
      mass += Mass(v);
      Visited.Set(v); // the piece is done: the sweep skips its voxels
    }
    const std::int32_t c = ClusterId[p];
    pieces.push_back(p);
    if (mass > mainMass[c])
    {
      mainMass[c] = mass;
      mainStart[c] = p;
    }
  }
  Visited.Clear();
  for (std::size_t piece : pieces)
  {
    if (mainStart[ClusterId[piece]] != piece)
    {
      const std::vector<std::size_t> voxels = CollectCluster(piece);
      for (std::size_t v : voxels)
      {
        ClusterId[v] = Unassigned;
      }
      changed += static_cast<long long>(voxels.size());
    }
  }
  return mainStart;
}

long long CVDLevel::RepairConnectivity(bool sumsAreCurrent)
{
  // RepairConnectivity (Documentation/Algorithm.md section 3): each cluster keeps its heaviest
  // 6-connected piece; the other pieces are released and grown into by their neighbours; released
  // components that no cluster reaches get a free id (merging the smallest cluster into a
  // neighbour when none is free); ids left empty re-seed by splitting the worst clusters.
  const std::size_t n = LevelGrid.Geometry.NumberOfVoxels();
  long long changed = 0;
  const std::vector<std::size_t> mainStart = ReleaseDetachedPieces(changed);
  std::vector<std::int32_t> freeIds;
  for (std::size_t c = 0; c < Clusters.size(); ++c)
  {
    if (mainStart[c] == None)
    {
      freeIds.push_back(static_cast<std::int32_t>(c));
    }
  }
  if (changed == 0 && freeIds.empty())
  {
    if (!sumsAreCurrent)
    {
      Reset();
    }
    return 0;
  }
  std::vector<std::size_t> front; // the assigned voxels next to released ones
  for (std::size_t p = 0; p < n; ++p)
  {
    if (ClusterId[p] >= 0)
    {
      std::size_t nb[6];
      const int k = VoxelNeighbours.Neighbours(p, nb);
      for (int t = 0; t < k; ++t)
      {
        if (ClusterId[nb[t]] == Unassigned)
        {
          front.push_back(p);
          break;
        }
      }
    }
  }
  GrowInto(std::move(front));
  Reset();
  const int orphans = AssignOrphanComponents(freeIds);
  if (orphans < 0)
  {
    return -1;
  }
  if (orphans > 0) // else the ids are those of the last Reset, and so would be its sums
  {
    Reset();
  }
  if (!freeIds.empty())
  {
    changed += static_cast<long long>(freeIds.size());
    SplitWorstClusters(freeIds);
    Reset();
  }
  return changed;
}

int CVDLevel::AssignOrphanComponents(std::vector<std::int32_t>& freeIds)
{
  // A released component that touches no cluster (an island of the domain) takes a free id.
  const std::size_t n = LevelGrid.Geometry.NumberOfVoxels();
  int orphans = 0;
  std::vector<char> merged(Clusters.size(), 0);
  std::reverse(freeIds.begin(), freeIds.end()); // pop_back gives the smallest id first
  for (std::size_t p = 0; p < n; ++p)
  {
    if (ClusterId[p] != Unassigned)
    {
      continue;
    }
    if (freeIds.empty() && !MergeSmallestCluster(freeIds, merged))
    {
      // Every cluster took part in a merge since the last sums: refresh them and go on.
      Reset();
      std::fill(merged.begin(), merged.end(), 0);
      if (!MergeSmallestCluster(freeIds, merged))
      {
        return -1;
      }
    }
    const std::int32_t id = freeIds.back();
    freeIds.pop_back();
    ClusterId[p] = id;
    GrowInto({ p });
    ++orphans;
  }
  std::reverse(freeIds.begin(), freeIds.end());
  return orphans;
}

bool CVDLevel::MergeSmallestCluster(std::vector<std::int32_t>& freeIds,
  std::vector<char>& merged,
  const std::vector<char>* eligible)
{
  // Frees an id: the lightest cluster that has a neighbour joins the neighbour it shares the
  // most faces with (the union stays connected). Uses the sums of the last Reset().
  std::vector<std::int32_t> order;
  for (std::size_t c = 0; c < Clusters.size(); ++c)
  {
    if (!merged[c] && Clusters[c].Size > 0 && (!eligible || (*eligible)[c]))
    {
      order.push_back(static_cast<std::int32_t>(c));
    }
  }
  std::stable_sort(order.begin(),
    order.end(),
    [this](std::int32_t a, std::int32_t b) { return Clusters[a].Mass < Clusters[b].Mass; });
  for (std::int32_t c : order)
  {
    const std::vector<std::size_t> voxels = CollectCluster(Anchor[c]);
    std::vector<std::int32_t> faces; // per face to another cluster: that cluster
    for (std::size_t v : voxels)
    {
      std::size_t nb[6];
      const int k = VoxelNeighbours.Neighbours(v, nb);
      for (int t = 0; t < k; ++t)
      {
        const std::int32_t o = ClusterId[nb[t]];
        if (o >= 0 && o != c)
        {
          faces.push_back(o);
        }
      }
    }
    if (faces.empty())
    {
      continue;
    }
    std::sort(faces.begin(), faces.end());
    std::int32_t best = -1;
    int bestCount = 0;
    for (std::size_t a = 0; a < faces.size();)
    {
      std::size_t b = a;
      while (b < faces.size() && faces[b] == faces[a])
      {
        ++b;
      }
      if (static_cast<int>(b - a) > bestCount)
      {
        bestCount = static_cast<int>(b - a);
        best = faces[a];
      }
      a = b;
    }
    for (std::size_t v : voxels)
    {
      ClusterId[v] = best;
    }
    merged[c] = 1;
    merged[best] = 1; // its anchor stays valid but its mass is stale: do not merge it again
    freeIds.push_back(c);
    return true;
  }
  return false;
}

void CVDLevel::SplitWorstClusters(std::vector<std::int32_t>& freeIds,
  const std::vector<char>* eligible)
{
  // Re-seed each empty cluster where the energy is worst: split the cluster of highest E_i.
  std::priority_queue<std::pair<double, std::int32_t>> heap;
  for (std::size_t c = 0; c < Clusters.size(); ++c)
  {
    if (Clusters[c].Size >= 2 && (!eligible || (*eligible)[c]))
    {
      heap.emplace(Clusters[c].Energy, static_cast<std::int32_t>(c));
    }
  }
  for (std::int32_t id : freeIds)
  {
    while (!heap.empty() && (Clusters[heap.top().second].Size < 2 ||
                              heap.top().first != Clusters[heap.top().second].Energy))
    {
      heap.pop();
    }
    if (heap.empty())
    {
      return;
    }
    const std::int32_t c = heap.top().second;
    heap.pop();
    SplitCluster(c, id);
    for (std::int32_t h : { c, id })
    {
      if (Clusters[h].Size >= 2)
      {
        heap.emplace(Clusters[h].Energy, h);
      }
    }
  }
}

void CVDLevel::SplitCluster(std::int32_t c, std::int32_t id, std::size_t from)
{
  // Cluster c (of at least 2 voxels) split between its voxel a farthest from its site (or
  // `from`) and the voxel b farthest from a, by a two-source flood fill inside c (both halves
  // stay connected); b's half takes the empty id. Both clusters' sums are recomputed.
  const std::vector<std::size_t> voxels = CollectCluster(Anchor[c]);
  const auto farthest = [&](const Vec3& origin)
  {
    std::size_t best = voxels[0];
    double far = -1;
    for (std::size_t v : voxels)
    {
      const double d = SquaredDistance(MakeElement(v).Gamma, origin);
      if (d > far)
      {
        far = d;
        best = v;
      }
    }
    return best;
  };
  const std::size_t a = from != None ? from : farthest(Energy.Site(Clusters[c]));
  const std::size_t b = farthest(MakeElement(a).Gamma);
  std::vector<std::size_t> queue{ a, b };
  Visited.Set(a);
  Visited.Set(b);
  ClusterId[b] = id;
  VoxelNeighbours.FloodFill(queue,
    0,
    [&](std::size_t p, std::size_t q)
    {
      if (ClusterId[q] != c || Visited[q])
      {
        return false;
      }
      Visited.Set(q);
      ClusterId[q] = ClusterId[p];
      return true;
    });
  Clusters[c] = ClusterSums{};
  Clusters[id] = ClusterSums{};
  for (std::size_t v : voxels)
  {
    Visited.Reset(v);
    Clusters[ClusterId[v]].Add(MakeElement(v), 1);
  }
  Energy.Refresh(Clusters[c]);
  Energy.Refresh(Clusters[id]);
  Anchor[c] = a;
  Anchor[id] = b;
}

int CVDLevel::EnsureMinimumClusters(const std::vector<std::int32_t>& component,
  const std::vector<int>& minimum)
{
  // Each cluster lies in one domain component (it is connected): count them per component.
  const std::size_t numberOfClusters = Clusters.size();
  std::vector<std::int32_t> of(numberOfClusters, -1);
  std::vector<int> count(minimum.size(), 0);
  for (std::size_t c = 0; c < numberOfClusters; ++c)
  {
    if (Anchor[c] != None)
    {
      of[c] = component[Anchor[c]];
      ++count[of[c]];
    }
  }
  int moved = 0;
  for (std::size_t k = 0; k < minimum.size(); ++k)
  {
    while (count[k] < minimum[k])
    {
      // An id from a cluster of a component above its minimum (merged into a neighbour of its
      // own component, which stays connected), then a split of the worst cluster of k.
      std::vector<char> donor(numberOfClusters, 0), target(numberOfClusters, 0);
      for (std::size_t c = 0; c < numberOfClusters; ++c)
      {
        donor[c] = of[c] >= 0 && count[of[c]] > minimum[of[c]];
        target[c] = of[c] == static_cast<std::int32_t>(k);
      }
      std::vector<std::int32_t> freeIds;
      std::vector<char> merged(numberOfClusters, 0);
      if (!MergeSmallestCluster(freeIds, merged, &donor))
      {
        return moved; // nothing to take: the minimums exceed the budget (not expected)
      }
      Reset();
      --count[of[freeIds[0]]];
      of[freeIds[0]] = static_cast<std::int32_t>(k);
      ++count[k];
      SplitWorstClusters(freeIds, &target);
      Reset();
      ++moved;
    }
  }
  return moved;
}
} // namespace cvd
} // namespace voxeltet
