// The swap-pass scheduler (Documentation/Algorithm.md section 3, ACVD): one SwapPass visits the
// queued cluster-boundary voxels in three phases,
//   ParallelPhase(unshifted)  slabs of z layers in parallel, each moving voxels between the
//                             clusters it owns (AssignOwners: the slab of the centroid); a voxel
//                             next to another slab's cluster is deferred
//   ParallelPhase(shifted)    the deferred voxels, by slabs shifted by half a slab
//   sequential                what is still deferred, in voxel order
// Per voxel: Visit (is it due: have its and its neighbours' clusters drifted beyond what its last
// evaluation allows, see MoveSlack?), TryMoves (the best move across each of its faces: p to the
// neighbour's cluster or the neighbour to p's), Move (the O(1) sums update, the drift, the
// neighbours queued). A move is refused when it would empty or disconnect a cluster
// (ClusterConnectivity). The slabs depend on the grid only and no cluster is moved by two
// slabs: the result does not depend on the thread count. A voxel is skipped only when TryMoves
// would find no move, so the skips change the work, never the result.
#include "Clustering/CVDLevel.h"

#include "Common/Parallel.h"
#include "Common/Vec3.h"

#include <algorithm>
#include <atomic>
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
// The least drift of a move, in MassScale units (far above the rounding of sums of drifts).
constexpr double MinimumDrift = 1e-9;
// The connectivity refusals remembered per slab (CanRemove): 2^RefusalBits slots.
constexpr int RefusalBits = 14;
// The queue's words (64 voxels each) ahead of the visits whose neighbours' lines are prefetched
// (CVDLevel::Prefetch).
constexpr std::size_t PrefetchWords = 8;

// The drifts and thresholds are read by the workers of other slabs (a voxel next to a foreign
// cluster reads that cluster's drift): relaxed atomics, plain moves on x86-64.
double LoadRelaxed(const std::vector<double>& values, std::size_t i)
{
  return std::atomic_ref<double>(const_cast<double&>(values[i])).load(std::memory_order_relaxed);
}
void StoreRelaxed(std::vector<double>& values, std::size_t i, double value)
{
  std::atomic_ref<double>(values[i]).store(value, std::memory_order_relaxed);
}

// The slack of a voxel evaluated on all its faces without a move: how far its clusters may drift
// before one of its moves could gain (Documentation/Algorithm.md section 3). The gain of moving
// an interior voxel e (mass m, centre gamma) from C_i to C_j is a closed form in their sites s
// and masses M (EnergyModel::InteriorDelta):
//   -w_i |gamma - s_i|^2 + w_j |gamma - s_j|^2,  w_i in [m, m M_i / (M_i - m)],
//   w_j in [m M_j / (M_j + m), m]  (m for a constrained site).
// While the two sites moved by X_i and X_j, X_i + X_j <= X, and each mass by a factor within
// exp(+-X / MassScale) (the summed drift grew by at most X <= MaximumSlack), it is at least
// -a (r_i + X_i)^2 + b (r_j - X_j)^2 (a >= b: the weights' bounds at the smallest masses, r: the
// distances at the evaluation), which stays positive while sqrt(a) X_i + sqrt(b) X_j <=
// sqrt(a) X is below sqrt(b) r_j - sqrt(a) r_i: up to X = sqrt(b / a) r_j - r_i. A face with a
// boundary voxel (whose moves shift constrained sites) gives 0: the voxel is evaluated again at
// the next change of one of its clusters.
// MoveSlack is that bound for one move: rFrom, rTo the distances of the voxel to the two sites,
// u and v its mass over the smallest masses the two clusters may reach; the roots of the weights
// over m bounded without roots: 1 / sqrt(1 - u) <= 1 + u (u <= 1/2), 1 / sqrt(1 + v) >= 1 - v / 2,
// so that X >= ((1 - v / 2) r_j - (1 + u) r_i) / (1 + u) >= num (1 - u). (Until session 18 the
// bound let each site move by X, half of this one: the same skips' proof, fewer skips.)
double MoveSlack(double rFrom, double rTo, double u, double v)
{
  if (u >= 0.5 || v >= 2)
  {
    return 0;
  }
  const double num = (1 - 0.5 * v) * rTo - (1 + u) * rFrom;
  return num > 0 ? num * (1 - u) : 0;
}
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
        PrefetchAhead(queue, w);
        moves[slab] += VisitWord(w, bits, static_cast<int>(slab));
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
  // voxel is evaluated again only when its cluster or a neighbouring one drifted beyond its
  // threshold since its last evaluation (its moves, their energies and their connectivity depend
  // on nothing else), so a pass without moves proves a local minimum. Voxels that stay or become
  // boundary go to the next queue. Three phases: slabs in parallel, the voxels they deferred by
  // shifted slabs in parallel, and the rest sequentially.
  std::swap(Queue.Current, Queue.Next);
  std::fill(Queue.Next.begin(), Queue.Next.end(), 0);
  long long moves = ParallelPhase(Queue.Current, false, stop);
  const std::vector<std::uint64_t> deferred = Queue.Deferred;
  moves += ParallelPhase(deferred, true, stop);
  if (stop && stop->Requested())
  {
    return moves; // unfinished: the caller aborts
  }
  for (std::size_t w = 0; w < Queue.Deferred.size(); ++w)
  {
    if (stop && w % PollWords == PollWords - 1 && stop->Poll())
    {
      break;
    }
    PrefetchAhead(Queue.Deferred, w);
    moves += VisitWord(w, Queue.Deferred[w], -1);
  }
  // While many voxels move, every cluster drifts past the slacks before they could save an
  // evaluation: they are computed once the moves are down to 2 % of the domain.
  Queue.Bounded = moves * 50 < static_cast<long long>(DomainVoxels);
  return moves;
}

void CVDLevel::PrefetchAhead(const std::vector<std::uint64_t>& queue, std::size_t w) const
{
  if (w + PrefetchWords < queue.size() && queue[w + PrefetchWords] != 0)
  {
    Prefetch(w + PrefetchWords);
  }
}

void CVDLevel::Prefetch(std::size_t w) const
{
  // The visits and evaluations are bound by the latency of the loads of the neighbours' ids,
  // densities and labels one or more layers away (perf, CT-like level 0: the neighbours' ids in
  // Visit, Density in TryMoves, Material in AddBoundaryTerms), which the hardware prefetcher does
  // not follow: their cache lines for the 64 voxels of queue word w, a few words ahead.
  const std::size_t n = ClusterId.size();
  const std::size_t sy = static_cast<std::size_t>(VoxelNeighbours.Stride(1));
  const std::size_t sz = static_cast<std::size_t>(VoxelNeighbours.Stride(2));
  const std::size_t base = 64 * w;
  const std::int32_t* ids = ClusterId.data();
  const std::int32_t* labels = LevelGrid.Material.data();
  if (w + 1 < Queue.DomainBefore.size() && Queue.DomainBefore[w + 1] > Queue.DomainBefore[w])
  {
    // The thresholds of the word's domain voxels: at most 64 doubles from its first slot.
    const double* first = Queue.Threshold.data() + Queue.DomainBefore[w];
    const double* last = Queue.Threshold.data() + Queue.DomainBefore[w + 1] - 1;
    for (const double* t = first; t <= last; t += 8)
    {
      __builtin_prefetch(t);
    }
    __builtin_prefetch(last);
  }
  for (std::size_t line = 0; line < 64; line += 16) // 16 four-byte values per 64-byte line
  {
    const std::size_t p = base + line;
    if (p + sz < n)
    {
      __builtin_prefetch(ids + p + sz);
      __builtin_prefetch(labels + p + sz);
    }
    if (p >= sz && p < n + sz)
    {
      __builtin_prefetch(ids + p - sz);
      __builtin_prefetch(labels + p - sz);
    }
    for (const std::size_t q : { p + sy, p - sy })
    {
      if (q < n)
      {
        __builtin_prefetch(ids + q);
        __builtin_prefetch(labels + q);
      }
    }
    if (line == 0) // the classes: a byte per voxel, 64 to a line
    {
      for (const std::size_t q : { p, p + sy, p - sy, p + sz, p - sz })
      {
        if (q < n)
        {
          __builtin_prefetch(VoxelClass.data() + q);
        }
      }
    }
    if (Density) // per domain voxel: the line of the first slot of q's word (no count)
    {
      for (const std::size_t q : { p, p + sy, p - sy, p + sz, p - sz })
      {
        if (q < n) // p - s wraps around below 0 to a large value
        {
          __builtin_prefetch(Density + Queue.DomainBefore[q >> 6] + (q & 48));
        }
      }
    }
  }
}

int CVDLevel::VisitWord(std::size_t w, std::uint64_t bits, int slab)
{
  // The voxels of one word of a queue; the bits they keep in Next and Deferred are gathered and
  // set with one atomic OR per word (another slab may set bits of the same word: OR commutes).
  std::uint64_t next = 0;
  std::uint64_t deferred = 0;
  int moves = 0;
  for (; bits != 0; bits &= bits - 1)
  {
    const int bit = std::countr_zero(bits);
    const int result = Visit(w * 64 + static_cast<std::size_t>(bit), slab);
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

int CVDLevel::Visit(std::size_t p, int slab)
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
  // unpredictable), then the slab and drift of those only.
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
  // A neighbour moved by another slab invalidates p's threshold before its new id is stored
  // (Move): if an id read above is new, the invalidation is seen below.
  std::atomic_thread_fence(std::memory_order_acquire);
  bool foreign = false;
  double drift = LoadRelaxed(Queue.Drift, static_cast<std::size_t>(ci));
  for (; others != 0; others &= others - 1)
  {
    const std::int32_t cq = ids[std::countr_zero(others)];
    foreign = foreign || (slab >= 0 && owner[cq] != slab);
    drift += LoadRelaxed(Queue.Drift, static_cast<std::size_t>(cq));
  }
  // A foreign cluster's drift may grow while it is read: a larger sum only evaluates p once more
  // (TryMoves then finds no move on the faces it may use), so the outcome does not depend on it.
  const std::size_t slot = Queue.Slot(p);
  if (drift > LoadRelaxed(Queue.Threshold, slot))
  {
    double slack = 0;
    if (TryMoves(p, slab, slack))
    {
      return VisitMoved | (foreign ? VisitDeferred : 0);
    }
    if (!foreign) // fully evaluated now (a deferred voxel is not yet)
    {
      // Rounding: a little less than the bound, less the rounding of the two sums of drifts.
      slack = std::max(0.0, slack * (1 - 1e-9) - MinimumDrift * Queue.MassScale - 1e-14 * drift);
      StoreRelaxed(Queue.Threshold, slot, drift + slack);
    }
  }
  return foreign ? VisitDeferred : VisitQueued;
}

bool CVDLevel::TryMoves(std::size_t p, int slab, double& slack)
{
  // For each graph edge (p, q) across clusters: the lowest of {as is, p -> C_j, q -> C_i}.
  // Interior voxels take the closed forms of EnergyModel::InteriorDelta (the same values as
  // Delta) from squared distances kept for the slack.
  const std::int32_t ci = LoadId(ClusterId, p);
  int ijk[3];
  VoxelNeighbours.IJK(p, ijk);
  const Element ep = MakeElement(p, ijk);
  const ClusterSums& Ci = Clusters[ci];
  const bool interior = ep.Class < 2;
  const double pi2 = interior ? SquaredDistance(ep.Gamma, Energy.InteriorSite(Ci)) : 0;
  const double infinity = std::numeric_limits<double>::infinity();
  const double eiWithoutP = Ci.Size <= 1 ? infinity
                            : interior   ? Energy.InteriorDelta(Ci, ep.Mass, pi2, -1)
                                         : Energy.Delta(Ci, ep, -1);
  const bool bounded = interior && Queue.Bounded;
  const double iScale = bounded ? 1 / (Ci.Mass * Queue.MassShrink) : 0;
  const double pi = bounded ? std::sqrt(pi2) : 0;
  slack = bounded ? Queue.MaximumSlack : 0;
  std::int32_t seen[6];
  double ejWithP[6], pj[6], jScale[6];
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
      const ClusterSums& Cj = Clusters[cj];
      const int slot = static_cast<int>(std::find(seen, seen + distinct, cj) - seen);
      if (slot == distinct) // E(C_j + p) once per neighbouring cluster
      {
        seen[distinct] = cj;
        pj[slot] = interior ? SquaredDistance(ep.Gamma, Energy.InteriorSite(Cj)) : 0;
        ejWithP[slot] =
          interior ? Energy.InteriorDelta(Cj, ep.Mass, pj[slot], 1) : Energy.Delta(Cj, ep, 1);
        pj[slot] = bounded ? std::sqrt(pj[slot]) : 0;
        jScale[slot] = bounded ? 1 / (Cj.Mass * Queue.MassShrink) : 0;
        ++distinct;
      }
      const Element eq = MakeElement(q, qijk);
      double moveQToI = 0;
      if (interior && eq.Class < 2)
      {
        const double qj2 = SquaredDistance(eq.Gamma, Energy.InteriorSite(Cj));
        const double qi2 = SquaredDistance(eq.Gamma, Energy.InteriorSite(Ci));
        moveQToI = Cj.Size > 1 ? Energy.InteriorDelta(Cj, eq.Mass, qj2, -1) +
                                   Energy.InteriorDelta(Ci, eq.Mass, qi2, 1)
                               : infinity;
        if (bounded && slack > 0)
        {
          slack = std::min({ slack,
            MoveSlack(pi, pj[slot], ep.Mass * iScale, ep.Mass * jScale[slot]),
            MoveSlack(std::sqrt(qj2), std::sqrt(qi2), eq.Mass * jScale[slot], eq.Mass * iScale) });
        }
      }
      else
      {
        moveQToI = Energy.MoveDelta(Cj, Ci, eq);
        slack = 0;
      }
      if (TryFace(slab, p, ep, ci, q, eq, cj, eiWithoutP + ejWithP[slot], moveQToI))
      {
        return true;
      }
    }
  }
  return false;
}

bool CVDLevel::TryFace(int slab,
  std::size_t p,
  const Element& ep,
  std::int32_t ci,
  std::size_t q,
  const Element& eq,
  std::int32_t cj,
  double movePToJ,
  double moveQToI)
{
  // The better of the two moves across the face first, each only if it gains beyond the
  // rounding noise (no cycling) and keeps the cluster it leaves connected.
  const double base = Clusters[ci].Energy + Clusters[cj].Energy;
  const double tolerance = 1e-11 * std::abs(base);
  const bool pFirst = movePToJ <= moveQToI;
  for (int option = 0; option < 2; ++option)
  {
    const bool moveP = (option == 0) == pFirst;
    const double delta = moveP ? movePToJ : moveQToI;
    if (delta < -tolerance && CanRemove(moveP ? p : q, slab))
    {
      if (moveP)
      {
        Move(p, ep, cj);
      }
      else
      {
        Move(q, eq, ci);
      }
      return true;
    }
  }
  return false;
}

void CVDLevel::Move(std::size_t p, const Element& e, std::int32_t to)
{
  const std::int32_t from = LoadId(ClusterId, p);
  ClusterSums& source = Clusters[from];
  ClusterSums& target = Clusters[to];
  const Vec3 sourceSite = Energy.InteriorSite(source), targetSite = Energy.InteriorSite(target);
  const double targetMass = target.Mass;
  source.Add(e, -1);
  target.Add(e, 1);
  Energy.Refresh(source);
  Energy.Refresh(target);
  // The drifts (SwapQueue): the site's displacement and the mass's relative change, at least
  // MinimumDrift, so that every move raises the summed drifts of the voxels around it above
  // their rounding (a slack of 0 then still means "evaluate at the next change").
  const double scale = Queue.MassScale;
  const double least = MinimumDrift * scale;
  StoreRelaxed(Queue.Drift,
    static_cast<std::size_t>(from),
    Queue.Drift[from] + std::max(least,
                          std::sqrt(SquaredDistance(Energy.InteriorSite(source), sourceSite)) +
                            scale * e.Mass / source.Mass));
  StoreRelaxed(Queue.Drift,
    static_cast<std::size_t>(to),
    Queue.Drift[to] + std::max(least,
                        std::sqrt(SquaredDistance(Energy.InteriorSite(target), targetSite)) +
                          scale * e.Mass / targetMass));
  // p's and its neighbours' sets of clusters change: their thresholds are void, and they are so
  // before the new id is visible to another slab (Visit's acquire fence).
  std::size_t nb[6];
  const int k = VoxelNeighbours.Neighbours(p, nb);
  StoreRelaxed(Queue.Threshold, Queue.Slot(p), -1.0);
  for (int t = 0; t < k; ++t)
  {
    if (Queue.InDomain(nb[t]))
    {
      StoreRelaxed(Queue.Threshold, Queue.Slot(nb[t]), -1.0);
    }
  }
  std::atomic_thread_fence(std::memory_order_release);
  StoreId(ClusterId, p, to);
  EnqueueAround(p);
}

bool CVDLevel::CanRemove(std::size_t p, int slab)
{
  // Removing p keeps C_i 6-connected iff p's 6-neighbours in C_i stay connected without p; a
  // move never empties a cluster. A refusal depends on C_i's voxels only, which change exactly
  // when its drift does: it is remembered (per slab, so that no two workers share a table) until
  // then, and the flood fill that proved it is not run again.
  const std::int32_t c = LoadId(ClusterId, p);
  if (Clusters[c].Size <= 1)
  {
    return false;
  }
  std::vector<SwapQueue::Refusal>& refused = Queue.Refused[static_cast<std::size_t>(slab + 1)];
  if (refused.empty())
  {
    refused.resize(std::size_t(1) << RefusalBits);
  }
  const double drift = LoadRelaxed(Queue.Drift, static_cast<std::size_t>(c));
  SwapQueue::Refusal& slot =
    refused[(static_cast<std::uint32_t>(p) * 2654435761u) >> (32 - RefusalBits)];
  if (slot.Cluster == c && slot.Voxel == p && slot.Drift == drift)
  {
    return false;
  }
  if (ConnectivityTest(VoxelNeighbours, ClusterId, Queue.Scratch[slab + 1]).CanRemove(p, c))
  {
    return true;
  }
  slot = { p, drift, c };
  return false;
}
} // namespace cvd
} // namespace voxeltet
