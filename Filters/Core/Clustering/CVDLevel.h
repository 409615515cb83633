// One resolution level of the discrete CVD clustering (Documentation/Algorithm.md section 3,
// paper 4.1): the voxels' cluster ids and classes, the per-cluster sums that make a move O(1),
// and the steps DiscreteCVD::Run chains from the coarsest level down to the input grid. The
// concerns live in their own files:
//   ClusterEnergy.{h,cxx}        the energy model (eqs. 9-11): Element, ClusterSums, EnergyModel
//   VoxelGraph.{h,cxx}           the 6-neighbour graph, the one flood fill, the label sets
//   ClusterConnectivity.{h,cxx}  may a voxel leave its cluster (the local connectivity tests)
//   CVDLevel.cxx                 construction, Classify, MakeElement, ProjectFrom, Reset
//   ClusterRepair.cxx            SeedAndGrow, RepairConnectivity, EnsureMinimumClusters
//   LabelSites.cxx               SpreadLabelSites: the sites of each resolvable label component
//   SwapPasses.cxx               SwapPass: the parallel slab phases and the sequential rest
//   PassControl.cxx              RunPasses: a level's passes until a pass without moves, a
//   tolerance CoarseToFine.{h,cxx}         the clustering's density and the chain of coarser grids
//   LevelSteps.h, DiscreteCVD.cxx  Run's named steps (ValidateInput .. FillResult)
// Internal to the Clustering stage.
#pragma once

#include "Clustering/ClusterConnectivity.h"
#include "Clustering/ClusterEnergy.h"
#include "Clustering/DomainIndex.h"
#include "Clustering/VoxelGraph.h"
#include "Common/LabelGrid.h"
#include "Common/Vec3.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

namespace voxeltet
{
class StopFlag;
namespace cvd
{
/// One bit per voxel, for the sequential flood fills (a byte per voxel was 8 MB of the sphere
/// 200^3's peak).
class VoxelBits
{
public:
  explicit VoxelBits(std::size_t n)
    : Words(n / 64 + 1, 0)
  {
  }
  bool operator[](std::size_t p) const { return (Words[p >> 6] >> (p & 63)) & 1; }
  void Set(std::size_t p) { Words[p >> 6] |= std::uint64_t(1) << (p & 63); }
  void Reset(std::size_t p) { Words[p >> 6] &= ~(std::uint64_t(1) << (p & 63)); }
  /// Sets bit p; true when it was clear. Concurrent calls on the other bits of its word are safe
  /// (an atomic or); two threads must not set the same bit.
  bool SetConcurrently(std::size_t p)
  {
    const std::uint64_t bit = std::uint64_t(1) << (p & 63);
    return !(__atomic_fetch_or(&Words[p >> 6], bit, __ATOMIC_RELAXED) & bit);
  }
  void Clear() { std::fill(Words.begin(), Words.end(), 0); }

private:
  std::vector<std::uint64_t> Words;
};

/// ClusterId of a domain voxel that no cluster owns yet (outside the domain: -1).
constexpr std::int32_t Unassigned = -2;

/// The state of the swap passes (SwapPasses.cxx). The queue: bit sets of the cluster-boundary
/// voxels to visit in this pass and in the next (and of those deferred to the sequential phase).
/// Whether a queued voxel must be evaluated again (Documentation/Algorithm.md section 3): per
/// cluster its Drift, the length its site travelled plus MassScale times the relative changes of
/// its mass since the last Reset (monotone, each move at least MinimumDrift); per voxel a Threshold
/// on the summed drift of its cluster and its neighbours' clusters, up to which no move of the
/// voxel can gain (the drift at its last evaluation plus what its moves' gains allow, see
/// SwapPasses.cxx); -1 when it must be evaluated. The thresholds are kept for the domain voxels
/// only (Slot: their rank in voxel order), 8 bytes per domain voxel instead of per voxel of the
/// level's box (doubles: see Documentation/Algorithm.md section 3 on floats).
struct SwapQueue : DomainIndex // the level's domain voxels: the slots of their thresholds
{
  std::vector<std::uint64_t> Current;
  std::vector<std::uint64_t> Next;
  std::vector<std::uint64_t> Deferred;
  std::vector<double> Threshold; // per domain voxel, at its Slot
  std::vector<double> Drift;
  std::vector<std::uint8_t> Owner; // per cluster: its slab in this phase (<= 5: bytes stay cached)
  std::vector<int> SlabBounds;     // the first z layer of each slab, then the layer count
  double MassScale = 1;            // the length that a relative change of mass counts as
  double MaximumSlack = 0;         // the largest drift a threshold allows (MassScale / 4)
  double MassShrink = 1;           // exp(-MaximumSlack / MassScale): the smallest mass factor
  bool Bounded = false;            // the evaluations compute their slack (else 0)
  /// A voxel whose removal from its cluster was refused, with the cluster and its drift then
  /// (valid while the drift is the same); Cluster -1: an empty slot.
  struct Refusal
  {
    std::size_t Voxel = 0;
    double Drift = 0;
    std::int32_t Cluster = -1;
  };
  /// Per slab + 1: the refusals, a table indexed by a hash of the voxel (a new refusal replaces
  /// the one in its slot: a cache, which changes the work, not the answers); empty until used.
  std::array<std::vector<Refusal>, 7> Refused;
  /// Per slab + 1: the connectivity tests' flood queues.
  std::array<FloodScratch, 7> Scratch;

  /// Empties the queue for the domain voxels and clusters: every voxel to evaluate, no drift.
  void Clear(std::size_t clusters);
  /// Queues p for the next pass (atomic: the workers of a phase share the bit set; OR commutes).
  void Enqueue(std::size_t p);
};

class CVDLevel
{
public:
  /// density: per domain voxel in voxel order (SwapQueue::Slot; LevelChain), or nullptr for
  /// uniform; values are floored at densityFloor (> 0) so that every cluster has a positive mass.
  /// unit: the length unit of the level's coordinates (scale-free sums: spacing / unit is about 1);
  /// shift: gamma_p = (i,j,k) * spacing / unit + shift.
  CVDLevel(const LabelGrid& grid,
    const float* density,
    float densityFloor,
    double unit,
    const Vec3& shift,
    bool constrain,
    int threads);

  const LabelGrid& Grid() const { return LevelGrid; }
  const VoxelGraph& Graph() const { return VoxelNeighbours; }
  const EnergyModel& Model() const { return Energy; }
  /// The voxel size in the level's length unit.
  const Vec3& Spacing() const { return LevelSpacing; }
  const Vec3& Shift() const { return GridShift; }
  std::size_t NumberOfDomainVoxels() const { return DomainVoxels; }

  /// Voxel classes: the number of distinct labels of the voxel's label set (VoxelGraph::LabelSet),
  /// at most 4.
  void Classify();
  /// Random seeds weighted by rho^(3/5) (one seeded engine), then simultaneous BFS growth.
  void SeedAndGrow(int numberOfClusters, std::uint32_t seed);
  /// Takes each domain voxel's cluster from its parent voxel on the coarser level.
  void ProjectFrom(const CVDLevel& coarse);
  /// Makes every cluster non-empty and 6-connected (see ClusterRepair.cxx). Returns the number of
  /// voxels that changed cluster, or -1 when the domain has more components than clusters. With
  /// sumsAreCurrent (after passes), nothing is recomputed when nothing had to change.
  long long RepairConnectivity(bool sumsAreCurrent = false);
  /// Gives each domain component (component: per voxel, its index or -1) at least minimum[c]
  /// clusters, taking the ids from the lightest clusters of the components above their minimum
  /// (merged into a neighbour) and splitting the worst clusters of the components below it.
  /// Needs current sums (after RepairConnectivity); returns the number of clusters moved.
  int EnsureMinimumClusters(const std::vector<std::int32_t>& component,
    const std::vector<int>& minimum);
  /// Splits, for each resolvable component of a label (at least 8 mean clusters) whose sites are
  /// flat in it, its cluster holding most of its voxels, the id taken from the lightest cluster
  /// of a domain component above its minimum (component, minimum: as for
  /// EnsureMinimumClusters) and of no such label component (see LabelSites.cxx). Needs current
  /// sums; returns the number of clusters split (0: nothing changed).
  int SpreadLabelSites(const std::vector<std::int32_t>& component, const std::vector<int>& minimum);
  /// Recomputes all cluster sums and energies from the voxels, and queues all boundary voxels.
  void Reset();
  /// One ACVD pass over the queued cluster-boundary voxels; returns the number of moves. The
  /// workers poll stop (may be null) and leave the pass unfinished once it is set.
  long long SwapPass(StopFlag* stop);
  double TotalEnergy() const;
  /// The sites' motion since `sites` (the sites of an earlier call, replaced by the current
  /// ones): the mean over the clusters of the squared displacement over the squared edge of a
  /// cube of the cluster's volume. 0 when `sites` does not hold one site per cluster.
  double SiteMotion(std::vector<Vec3>& sites) const;

  Element MakeElement(std::size_t p) const
  {
    int ijk[3];
    VoxelNeighbours.IJK(p, ijk);
    return MakeElement(p, ijk);
  }
  /// Inline: the swap passes build the elements of interior voxels at every evaluation.
  Element MakeElement(std::size_t p, const int ijk[3]) const
  {
    Element e;
    e.Gamma = Gamma(ijk);
    e.Mass = Mass(p);
    e.Inertia = e.Mass * Dot(e.Gamma, e.Gamma);
    e.Class = VoxelClass[p];
    if (e.Class >= 2)
    {
      AddBoundaryTerms(p, ijk, e);
    }
    return e;
  }
  /// gamma_p of the voxel (i, j, k).
  Vec3 Gamma(const int ijk[3]) const
  {
    return { ijk[0] * LevelSpacing[0] + GridShift[0],
      ijk[1] * LevelSpacing[1] + GridShift[1],
      ijk[2] * LevelSpacing[2] + GridShift[2] };
  }

  std::vector<std::int32_t> ClusterId;
  std::vector<std::uint8_t> VoxelClass;
  std::vector<ClusterSums> Clusters;

private:
  double Mass(std::size_t p) const
  {
    return Density ? std::max(Density[Queue.Slot(p)], DensityFloor) * VoxelVolume : VoxelVolume;
  }
  double SeedWeight(std::size_t p) const;
  void AddBoundaryTerms(std::size_t p, const int ijk[3], Element& e) const;

  // Seeding and repair (ClusterRepair.cxx).
  std::vector<std::size_t> CollectCluster(std::size_t start);
  void GrowInto(std::vector<std::size_t> front);
  std::vector<std::size_t> ReleaseDetachedPieces(long long& changed);
  /// ReleaseDetachedPieces' common case in parallel: true when every cluster is one 6-connected
  /// piece; then first holds per cluster its first voxel (None when empty) and unassigned the
  /// number of Unassigned voxels. False: some cluster has several pieces (first, unassigned
  /// unset). Visited is left clear.
  bool ClustersConnected(std::vector<std::size_t>& first, long long& unassigned);
  /// Returns the number of islands that took an id, or -1 when no id could be freed.
  int AssignOrphanComponents(std::vector<std::int32_t>& freeIds);
  /// eligible: per cluster, may it be merged away (nullptr: all).
  bool MergeSmallestCluster(std::vector<std::int32_t>& freeIds,
    std::vector<char>& merged,
    const std::vector<char>* eligible = nullptr);
  /// eligible: per cluster, may it be split (nullptr: all).
  void SplitWorstClusters(std::vector<std::int32_t>& freeIds,
    const std::vector<char>* eligible = nullptr);
  /// from: the voxel of c the split starts from (default: the one farthest from the site).
  void SplitCluster(std::int32_t c,
    std::int32_t id,
    std::size_t from = std::numeric_limits<std::size_t>::max());

  // The swap passes (SwapPasses.cxx).
  void EnqueueAround(std::size_t p);
  void AssignOwners(bool shifted);
  long long ParallelPhase(const std::vector<std::uint64_t>& queue, bool shifted, StopFlag* stop);
  /// Prefetches the cache lines that the visits of queue word w will load (result-neutral).
  void Prefetch(std::size_t w) const;
  /// Prefetch of the word PrefetchWords ahead of w in queue, if it holds voxels to visit.
  void PrefetchAhead(const std::vector<std::uint64_t>& queue, std::size_t w) const;
  int VisitWord(std::size_t w, std::uint64_t bits, int slab);
  int Visit(std::size_t p, int slab);
  /// slack: when no move was found, how far p's clusters may drift before one could gain.
  bool TryMoves(std::size_t p, int slab, double& slack);
  bool TryFace(int slab,
    std::size_t p,
    const Element& ep,
    std::int32_t ci,
    std::size_t q,
    const Element& eq,
    std::int32_t cj,
    double movePToJ,
    double moveQToI);
  void Move(std::size_t p, const Element& e, std::int32_t to);
  /// slab: the worker's slab (-1: the sequential phase), whose refusals it remembers.
  bool CanRemove(std::size_t p, int slab);

  const LabelGrid& LevelGrid;
  const float* Density; // per domain voxel, at its Slot
  float DensityFloor;
  Vec3 LevelSpacing;
  Vec3 GridShift;
  EnergyModel Energy;
  int Threads;
  double VoxelVolume;
  std::size_t DomainVoxels = 0;
  VoxelGraph VoxelNeighbours;
  VoxelBits Visited; // per voxel: scratch of the repair's flood fills, clear between them
  SwapQueue Queue;
  std::vector<std::size_t> Anchor; // per cluster: one of its voxels (valid after Reset)
};
} // namespace cvd
} // namespace voxeltet
