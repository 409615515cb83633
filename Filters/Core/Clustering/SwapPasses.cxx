// The swap-pass scheduler (Documentation/Algorithm.md section 3, ACVD): one SwapPass visits the
// queued cluster-boundary voxels in three phases,
//   ParallelPhase(unshifted)  slabs of z layers in parallel, each moving voxels between the
//                             clusters it owns (AssignOwners: the slab of the centroid); a voxel
//                             next to another slab's cluster is deferred
//   ParallelPhase(shifted)    the deferred voxels, by slabs shifted by half a slab
//   sequential                what is still deferred, in voxel order
// Per voxel: Visit (is it due: did its or a neighbouring cluster change since its last
// evaluation?), TryMoves (the best move across each of its faces: p to the neighbour's cluster or
// the neighbour to p's), Move (the O(1) sums update, the neighbours queued). A move is refused
// when it would empty or disconnect a cluster (ClusterConnectivity). The slabs depend on the grid
// only and no cluster is touched by two slabs: the result does not depend on the thread count.
#include "Clustering/CVDLevel.h"

#include "Common/Parallel.h"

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
// Visit's result bits: it moved a voxel; p stays queued for the next pass; p is deferred.
constexpr int VisitMoved = 1;
constexpr int VisitQueued = 2;
constexpr int VisitDeferred = 4;
// The workers poll the stop flag once per this many words of the queue (64 voxels a word).
constexpr std::size_t PollWords = 1024;
} // namespace

void CVDLevel::EnqueueAround(std::size_t p)
{
  // The voxels whose boundary status or neighbour clusters a move at p changed; the clusters
  // involved carry a newer change time, so these voxels will be evaluated again.
  Queue.Enqueue(p);
  std::size_t nb[6];
  const int k = VoxelNeighbours.Neighbours(p, nb);
  for (int t = 0; t < k; ++t)
  {
    if (LoadId(ClusterId, nb[t]) >= 0)
    {
      Queue.Enqueue(nb[t]);
    }
  }
}

void CVDLevel::AssignOwners(bool shifted)
{
  // Slabs of z layers: S = min(4, layers / 8) of them, or S + 1 shifted by half a slab (their
  // inner bounds are the middles of the first ones). Each cluster belongs to the slab holding
  // its centroid. Everything depends on the grid only, never on the thread count.
  const int layers = LevelGrid.Geometry.Dims[2];
  const int s = std::max(1, std::min(4, layers / 8));
  std::vector<int>& bounds = Queue.SlabBounds;
  bounds.clear();
  bounds.push_back(0);
  for (int b = 1; b < (shifted ? s + 1 : s); ++b)
  {
    bounds.push_back(shifted ? (2 * b - 1) * layers / (2 * s) : b * layers / s);
  }
  bounds.push_back(layers);
  Queue.Owner.resize(Clusters.size());
  for (std::size_t c = 0; c < Clusters.size(); ++c)
  {
    const ClusterSums& sums = Clusters[c];
    const double z = sums.Mass > 0 ? sums.Moment[2] / sums.Mass : 0;
    const int layer = static_cast<int>(std::lround((z - GridShift[2]) / LevelSpacing[2]));
    const auto above = std::upper_bound(bounds.begin() + 1, bounds.end() - 1, layer);
    Queue.Owner[c] = static_cast<std::uint8_t>(above - bounds.begin() - 1);
  }
}

long long CVDLevel::ParallelPhase(const std::vector<std::uint64_t>& queue,
  bool shifted,
  StopFlag* stop)
{
  // One parallel phase: each slab visits the queued voxels of its layers and moves voxels
  // between the clusters it owns only; the voxels touching another slab's cluster go to
  // Deferred. No cluster is read or written by two slabs: the result does not depend on the
  // threads (the bit sets are updated with atomic ORs, which commute).
  AssignOwners(shifted);
  Queue.Deferred.assign(queue.size(), 0);
  const std::uint64_t phase = ++Queue.Phase;
  const std::size_t layer = static_cast<std::size_t>(VoxelNeighbours.Stride(2));
  const std::vector<int>& bounds = Queue.SlabBounds;
  const int slabs = static_cast<int>(bounds.size()) - 1;
  std::vector<long long> moves(static_cast<std::size_t>(slabs), 0);
  ParallelFor(0,
    slabs,
    1,
    Threads,
    stop,
    [&](std::int64_t slab, std::int64_t, int)
    {
      const std::size_t from = layer * static_cast<std::size_t>(bounds[slab]);
      const std::size_t to = layer * static_cast<std::size_t>(bounds[slab + 1]);
      std::uint64_t counter = phase << 32;
      for (std::size_t w = from / 64; w * 64 < to; ++w)
      {
        if (stop && (w - from / 64) % PollWords == PollWords - 1 && stop->Poll())
        {
          return;
        }
        std::uint64_t bits = queue[w];
        if (w * 64 < from)
        {
          bits &= ~std::uint64_t(0) << (from - w * 64);
        }
        if (w * 64 + 64 > to)
        {
          bits &= ~(~std::uint64_t(0) << (to - w * 64));
        }
        moves[slab] += VisitWord(w, bits, static_cast<int>(slab), counter);
      }
    });
  long long total = 0;
  for (long long m : moves)
  {
    total += m;
  }
  return total;
}

long long CVDLevel::SwapPass(StopFlag* stop)
{
  // SwapPass (ACVD): visit the queued cluster-boundary voxels (a bit set, in voxel order). A
  // voxel is evaluated again only when its cluster or a neighbouring one changed since its last
  // evaluation (its moves, their energies and their connectivity depend on nothing else), so a
  // pass without moves proves a local minimum. Voxels that stay or become boundary go to the
  // next queue. Three phases: slabs in parallel, the voxels they deferred by shifted slabs in
  // parallel, and the rest sequentially.
  std::swap(Queue.Current, Queue.Next);
  std::fill(Queue.Next.begin(), Queue.Next.end(), 0);
  long long moves = ParallelPhase(Queue.Current, false, stop);
  const std::vector<std::uint64_t> deferred = Queue.Deferred;
  moves += ParallelPhase(deferred, true, stop);
  if (stop && stop->Requested())
  {
    return moves; // unfinished: the caller aborts
  }
  Queue.MoveCount = ++Queue.Phase << 32;
  for (std::size_t w = 0; w < Queue.Deferred.size(); ++w)
  {
    if (stop && w % PollWords == PollWords - 1 && stop->Poll())
    {
      break;
    }
    moves += VisitWord(w, Queue.Deferred[w], -1, Queue.MoveCount);
  }
  return moves;
}

int CVDLevel::VisitWord(std::size_t w, std::uint64_t bits, int slab, std::uint64_t& counter)
{
  // The voxels of one word of a queue; the bits they keep in Next and Deferred are gathered and
  // set with one atomic OR per word (another slab may set bits of the same word: OR commutes).
  std::uint64_t next = 0;
  std::uint64_t deferred = 0;
  int moves = 0;
  for (; bits != 0; bits &= bits - 1)
  {
    const int bit = std::countr_zero(bits);
    const int result = Visit(w * 64 + static_cast<std::size_t>(bit), slab, counter);
    moves += result & VisitMoved;
    next |= static_cast<std::uint64_t>((result & VisitQueued) != 0) << bit;
    deferred |= static_cast<std::uint64_t>((result & VisitDeferred) != 0) << bit;
  }
  if (next)
  {
    std::atomic_ref<std::uint64_t>(Queue.Next[w]).fetch_or(next, std::memory_order_relaxed);
  }
  if (deferred)
  {
    std::atomic_ref<std::uint64_t>(Queue.Deferred[w]).fetch_or(deferred, std::memory_order_relaxed);
  }
  return moves;
}

int CVDLevel::Visit(std::size_t p, int slab, std::uint64_t& counter)
{
  // One queued voxel; slab >= 0: only the clusters of that slab (the others defer p).
  const std::int32_t ci = LoadId(ClusterId, p);
  if (ci < 0)
  {
    return 0;
  }
  const std::vector<std::uint8_t>& owner = Queue.Owner;
  if (slab >= 0 && owner[ci] != slab)
  {
    return VisitDeferred;
  }
  std::size_t nb[6];
  const int k = VoxelNeighbours.Neighbours(p, nb);
  // First the mask of the neighbours in other clusters, without branches (which ones are is
  // unpredictable), then the slab and change time of those only.
  std::int32_t ids[6];
  unsigned others = 0;
  for (int t = 0; t < k; ++t)
  {
    ids[t] = LoadId(ClusterId, nb[t]);
    others |= static_cast<unsigned>(ids[t] >= 0 && ids[t] != ci) << t;
  }
  if (others == 0)
  {
    return 0;
  }
  bool foreign = false;
  std::uint64_t changed = Queue.Changed[ci];
  for (; others != 0; others &= others - 1)
  {
    const std::int32_t cq = ids[std::countr_zero(others)];
    if (slab >= 0 && owner[cq] != slab)
    {
      foreign = true;
    }
    else
    {
      changed = std::max(changed, Queue.Changed[cq]);
    }
  }
  if (changed > Queue.LastEvaluation[p])
  {
    if (TryMoves(p, slab, counter))
    {
      return VisitMoved | (foreign ? VisitDeferred : 0);
    }
    if (!foreign)
    {
      Queue.LastEvaluation[p] = counter; // fully evaluated now (a deferred voxel is not yet)
    }
  }
  return foreign ? VisitDeferred : VisitQueued;
}

bool CVDLevel::TryMoves(std::size_t p, int slab, std::uint64_t& counter)
{
  // For each graph edge (p, q) across clusters: the lowest of {as is, p -> C_j, q -> C_i}.
  const std::int32_t ci = LoadId(ClusterId, p);
  int ijk[3];
  VoxelNeighbours.IJK(p, ijk);
  const Element ep = MakeElement(p, ijk);
  const double eiWithoutP = Clusters[ci].Size > 1 ? Energy.Delta(Clusters[ci], ep, -1)
                                                  : std::numeric_limits<double>::infinity();
  std::int32_t seen[6];
  double ejWithP[6];
  int distinct = 0;
  for (int a = 0; a < 3; ++a)
  {
    for (int d = -1; d <= 1; d += 2)
    {
      int qijk[3] = { ijk[0], ijk[1], ijk[2] };
      qijk[a] += d;
      if (qijk[a] < 0 || qijk[a] >= LevelGrid.Geometry.Dims[a])
      {
        continue;
      }
      const std::size_t q = p + d * VoxelNeighbours.Stride(a);
      const std::int32_t cj = LoadId(ClusterId, q);
      if (cj < 0 || cj == ci || (slab >= 0 && Queue.Owner[cj] != slab))
      {
        continue;
      }
      const ClusterSums& Ci = Clusters[ci];
      const ClusterSums& Cj = Clusters[cj];
      int slot = 0;
      while (slot < distinct && seen[slot] != cj)
      {
        ++slot;
      }
      if (slot == distinct) // E(C_j + p) once per neighbouring cluster
      {
        seen[distinct] = cj;
        ejWithP[distinct++] = Energy.Delta(Cj, ep, 1);
      }
      const double base = Ci.Energy + Cj.Energy;
      const double tolerance = 1e-11 * std::abs(base); // no cycling on rounding noise
      const double movePToJ = eiWithoutP + ejWithP[slot];
      const Element eq = MakeElement(q, qijk);
      const double moveQToI = Energy.MoveDelta(Cj, Ci, eq);
      const bool pFirst = movePToJ <= moveQToI;
      for (int option = 0; option < 2; ++option)
      {
        const bool moveP = (option == 0) == pFirst;
        const double delta = moveP ? movePToJ : moveQToI;
        if (delta < -tolerance && CanRemove(moveP ? p : q))
        {
          if (moveP)
          {
            Move(p, ep, cj, ++counter);
          }
          else
          {
            Move(q, eq, ci, ++counter);
          }
          return true;
        }
      }
    }
  }
  return false;
}

void CVDLevel::Move(std::size_t p, const Element& e, std::int32_t to, std::uint64_t stamp)
{
  const std::int32_t from = LoadId(ClusterId, p);
  Clusters[from].Add(e, -1);
  Clusters[to].Add(e, 1);
  Energy.Refresh(Clusters[from]);
  Energy.Refresh(Clusters[to]);
  StoreId(ClusterId, p, to);
  Queue.Changed[from] = stamp;
  Queue.Changed[to] = stamp;
  EnqueueAround(p);
}

bool CVDLevel::CanRemove(std::size_t p)
{
  // Removing p keeps C_i 6-connected iff p's 6-neighbours in C_i stay connected without p; a
  // move never empties a cluster.
  const std::int32_t c = LoadId(ClusterId, p);
  if (Clusters[c].Size <= 1)
  {
    return false;
  }
  // Visited is scratch shared by the slabs: each test touches its own cluster's voxels only.
  return ConnectivityTest(VoxelNeighbours, ClusterId, Visited).CanRemove(p, c);
}
} // namespace cvd
} // namespace voxeltet
