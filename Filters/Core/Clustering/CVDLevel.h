// One resolution level of the discrete CVD clustering (Documentation/Algorithm.md section 3,
// paper 4.1): the voxel graph (6-connectivity), the voxel classes, the per-cluster sums that make a
// move O(1), and the steps Seed, Grow, SwapPass and RepairConnectivity that DiscreteCVD::Run chains
// from the coarsest level down to the input grid. Internal to the Clustering stage.
#pragma once

#include "Common/LabelGrid.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace voxeltet
{
namespace cvd
{
/// ClusterId of a domain voxel that no cluster owns yet (outside the domain: -1).
constexpr std::int32_t Unassigned = -2;
/// The six sides of the image as labels of the voxel classes and label sets (-8 .. -3, below
/// Outside): the image border is the domain's boundary, and where two or three sides meet (the
/// box's edges and corners) a voxel is a junction curve or point, so sites are held there and the
/// hull of the sites does not cut the image's edges and corners off.
inline std::int32_t ImageSide(int axis, int direction)
{
  return -8 + 2 * axis + (direction > 0 ? 1 : 0);
}

/// One voxel p as an element of the energy: m_p, gamma_p, m_p |gamma_p|^2, class, beta_p, and
/// for a boundary voxel (class >= 2) the key of its label set (its and its 6 neighbours').
struct Element
{
  double m = 0;
  Vec3 g{ 0, 0, 0 };
  double q = 0;
  int cls = 1;          // 1 interior .. 4 junction point
  Vec3 beta{ 0, 0, 0 }; // mean of the voxel's faces on dO (class >= 2 only)
  std::uint64_t key = 0;
};

/// The boundary voxels of one cluster that share one label set (one interface, junction curve
/// or junction point): their count, mass and sum of m_p beta_p (paper eq. 11).
struct BoundarySums
{
  std::uint64_t Key = 0;
  int Class = 2;
  std::int32_t Count = 0;
  double M = 0;
  Vec3 B{ 0, 0, 0 };
};

/// The sums of one cluster C_i: M_i, S_i, Q_i = sum m_p |gamma_p|^2, the boundary sums per
/// label set, and the cached energy E_i.
struct ClusterSums
{
  double M = 0;
  Vec3 S{ 0, 0, 0 };
  double Q = 0;
  std::int32_t Size = 0;
  double E = 0;
  bool Constrained = false; // the site is on a label set (eq. 11), at Z
  Vec3 Z{ 0, 0, 0 };
  Vec3 G{ 0, 0, 0 }; // the centroid S / M, cached by Refresh for Delta
  std::vector<BoundarySums> Boundary;

  void Add(const Element& e, int sign);
};

class CVDLevel
{
public:
  /// density: per voxel, or nullptr for uniform; values are floored at densityFloor (> 0) so
  /// that every cluster has a positive mass. unit: the length unit of the level's coordinates
  /// (scale-free sums: spacing / unit is about 1); shift: gamma_p = (i,j,k) * spacing / unit +
  /// shift.
  CVDLevel(const LabelGrid& grid,
    const float* density,
    float densityFloor,
    double unit,
    const Vec3& shift,
    bool constrain,
    int threads);

  const LabelGrid& Grid() const { return LevelGrid; }
  /// The voxel size in the level's length unit.
  const Vec3& Spacing() const { return LevelSpacing; }
  const Vec3& Shift() const { return GridShift; }
  std::size_t NumberOfDomainVoxels() const { return DomainVoxels; }

  /// Voxel classes from the distinct labels among a voxel and its 6 neighbours (outside the
  /// image, each side of the image counts as a label of its own: ImageSide).
  void Classify();
  /// Random seeds weighted by rho^(3/5) (one seeded engine), then simultaneous BFS growth.
  void SeedAndGrow(int numberOfClusters, std::uint32_t seed);
  /// Takes each domain voxel's cluster from its parent voxel on the coarser level.
  void ProjectFrom(const CVDLevel& coarse);
  /// Makes every cluster non-empty and 6-connected (see the .cxx). Returns the number of voxels
  /// that changed cluster, or -1 when the domain has more components than clusters. With
  /// sumsAreCurrent (after passes), nothing is recomputed when nothing had to change.
  long long RepairConnectivity(bool sumsAreCurrent = false);
  /// Gives each domain component (component: per voxel, its index or -1) at least minimum[c]
  /// clusters, taking the ids from the lightest clusters of the components above their minimum
  /// (merged into a neighbour) and splitting the worst clusters of the components below it.
  /// Needs current sums (after RepairConnectivity); returns the number of clusters moved.
  int EnsureMinimumClusters(const std::vector<std::int32_t>& component,
    const std::vector<int>& minimum);
  /// Recomputes all cluster sums and energies from the voxels, and queues all boundary voxels.
  void Reset();
  /// One ACVD pass over the queued cluster-boundary voxels; returns the number of moves.
  long long SwapPass(int pass);
  double TotalEnergy() const;

  Element MakeElement(std::size_t p) const;
  Element MakeElement(std::size_t p, const int ijk[3]) const;
  Vec3 Site(const ClusterSums& c) const;
  /// The highest voxel class present in the cluster (1 interior .. 4 junction point).
  int TopClass(const ClusterSums& c) const;
  /// The key of the label set the site is constrained to (0 for an interior cluster).
  std::uint64_t SiteKey(const ClusterSums& c) const;
  /// The sorted distinct labels of voxel p and its 6 neighbours (outside the image: ImageSide).
  int NeighbourhoodLabels(std::size_t p, const int ijk[3], std::int32_t labels[7]) const;
  double Energy(const ClusterSums& c, const Element* e, int sign) const;
  /// E(c with e added (sign 1) or removed (sign -1)) - E(c).
  double Delta(const ClusterSums& c, const Element& e, int sign) const;
  /// Recomputes the cached site choice and energy of a cluster after its sums changed.
  void Refresh(ClusterSums& c) const;

  std::vector<std::int32_t> ClusterId;
  std::vector<std::uint8_t> VoxelClass;
  std::vector<ClusterSums> Clusters;

private:
  // ClusterId as the swap passes read and write it: in a parallel phase a slab reads the ids of
  // voxels that another slab may be moving between that slab's own clusters (it only needs to
  // see that they are foreign), so these are relaxed atomic accesses (plain moves on x86), not
  // data races.
  std::int32_t IdOf(std::size_t p) const
  {
    return __atomic_load_n(&ClusterId[p], __ATOMIC_RELAXED);
  }
  void SetId(std::size_t p, std::int32_t c)
  {
    __atomic_store_n(&ClusterId[p], c, __ATOMIC_RELAXED);
  }
  int Neighbours(std::size_t p, std::size_t out[6]) const;
  void IJK(std::size_t p, int ijk[3]) const;
  void AddBoundaryTerms(std::size_t p, const int ijk[3], Element& e) const;
  double Mass(std::size_t p) const;
  double SeedWeight(std::size_t p) const;
  void Enqueue(std::size_t p);
  void EnqueueAround(std::size_t p);
  void AssignOwners(bool shifted);
  long long ParallelPhase(const std::vector<std::uint64_t>& queue, bool shifted);
  int VisitWord(std::size_t w, std::uint64_t bits, int slab, std::uint64_t& counter);
  int Visit(std::size_t p, int slab, std::uint64_t& counter);
  bool TryMoves(std::size_t p, int slab, std::uint64_t& counter);
  void Move(std::size_t p, const Element& e, std::int32_t to, std::uint64_t stamp);
  bool CanRemove(std::size_t p);
  bool LocallyConnected(std::size_t p, std::int32_t c, int radius) const;
  bool BlockConnected(std::size_t p, std::int32_t c) const;
  bool GloballyConnected(std::size_t p, std::int32_t c, const std::size_t* targets, int n);
  std::vector<std::size_t> CollectCluster(std::size_t start);
  void GrowInto(std::vector<std::size_t> front);
  bool AssignOrphanComponents(std::vector<std::int32_t>& freeIds);
  /// eligible: per cluster, may it be merged away (nullptr: all).
  bool MergeSmallestCluster(std::vector<std::int32_t>& freeIds,
    std::vector<char>& merged,
    const std::vector<char>* eligible = nullptr);
  /// eligible: per cluster, may it be split (nullptr: all).
  void SplitWorstClusters(std::vector<std::int32_t>& freeIds,
    const std::vector<char>* eligible = nullptr);

  const LabelGrid& LevelGrid;
  const float* Density;
  float DensityFloor;
  Vec3 LevelSpacing;
  Vec3 GridShift;
  bool Constrain;
  int Threads;
  double VoxelVolume;
  std::size_t DomainVoxels = 0;
  std::array<std::ptrdiff_t, 3> Stride{ 1, 1, 1 };

  std::vector<std::uint8_t> Flags; // per voxel: Queued, Visited bits
  // The queue: bit sets of the cluster-boundary voxels to visit in this pass and in the next
  // (and of those deferred to the sequential phase); per voxel the time of its last full
  // evaluation, per cluster the time it last changed. A time is (phase << 32) + the count of
  // moves of one worker in that phase: within a phase only one worker touches a cluster.
  std::vector<std::uint64_t> Current;
  std::vector<std::uint64_t> Next;
  std::vector<std::uint64_t> Deferred;
  std::vector<std::uint64_t> LastEvaluation;
  std::vector<std::uint64_t> Changed;
  std::vector<std::uint8_t> Owner; // per cluster: its slab in this phase (<= 5: bytes stay cached)
  std::vector<int> SlabBounds;     // the first z layer of each slab, then the layer count
  std::uint64_t Phase = 0;
  std::uint64_t MoveCount = 0;
  std::vector<std::size_t> Anchor; // per cluster: one of its voxels (valid after Reset)
};
} // namespace cvd
} // namespace voxeltet
