// The paper's boundary enhancement (section 4.2.3, Documentation/Algorithm.md section 5): a tet
// whose voxels carry several labels is a spike; the flip (or relabelling) that most reduces the
// voxels of non-dominant labels is applied, the new tets taking their dominant label. A change is
// kept only if the material boundaries stay 2-manifolds around it and the worst quality stays at or
// above the floor.
#pragma once

#include "Common/LabelGrid.h"
#include "Common/Progress.h"
#include "Flips/Flips.h"

#include <cstddef>
#include <cstdint>
#include <span>
#include <unordered_map>
#include <utility>
#include <vector>

namespace voxeltet
{
/// Voxel centres inside a tet, counted per material index (Outside for the background).
using VoxelCover = std::vector<std::pair<std::int32_t, int>>;
VoxelCover CoverOf(const LabelGrid& labels, const TetTopology& topo, const std::array<int, 4>& tet);
/// The corners of a tet (world coordinates), as pointers: a trial position in place of one.
using TetCorners = std::array<const Vec3*, 4>;
TetCorners CornersOf(const TetTopology& topo, const std::array<int, 4>& tet);
/// The same for a tet given by its corners.
VoxelCover CoverOf(const LabelGrid& labels, const TetCorners& corners);
/// The voxel centres inside a tet (the same test as CoverOf) of the material index m and of the
/// background: the voxel test's counts, without a per-label list.
std::array<int, 2> OwnAndOutside(const LabelGrid& labels,
  const TetCorners& corners,
  std::int32_t m);
/// Whether some voxel centre inside the tet has the material index m (the same test as
/// CoverOf, stopping at the first such voxel).
bool CoversVoxelOf(const LabelGrid& labels,
  const TetTopology& topo,
  const std::array<int, 4>& tet,
  std::int32_t m);

class BoundaryEnhancement
{
public:
  /// threads: for the first count of every tet's voxels (as ResolveThreads; the result does
  /// not depend on it). progress (optional): its workers stop when it asks to (then Aborted()
  /// is true and Run does nothing).
  BoundaryEnhancement(TetTopology& topo,
    std::vector<double>& quality,
    const FlipContext& context,
    const LabelGrid& labels,
    int threads = 1,
    Progress* progress = nullptr);

  /// Voxels covered by a tet of another material (background voxels included), summed.
  std::size_t MisassignedVoxels() const;
  /// Applies improving changes, worst tet first; returns how many. progress (optional): asked
  /// every 256 tets whether to stop (then Aborted() is true).
  std::size_t Run(double qualityFloor, Progress* progress = nullptr);
  bool Aborted() const { return this->Stopped; }

private:
  using Cover = VoxelCover;
  /// A cover's entries, in place (in Pool, or in a Cover): valid until the next cover is filed.
  using CoverView = std::span<const std::pair<std::int32_t, int>>;
  /// The cover of a tet by its vertices in this order (no vertex moves during the enhancement,
  /// so a tet proposed again, by a later pop of its tet or a neighbour's, is looked up).
  CoverView CoverOf(const std::array<int, 4>& tet) const
  {
    const auto [at, fresh] = this->Covers.try_emplace(tet, 0);
    if (fresh)
    {
      at->second = this->File(voxeltet::CoverOf(this->Labels, this->Topo, tet));
    }
    return this->View(at->second);
  }
  /// A cover's entries appended to Pool; returns its place (first entry << 24 | count).
  std::uint64_t File(const Cover& cover) const
  {
    const std::uint64_t first = this->Pool.size();
    this->Pool.insert(this->Pool.end(), cover.begin(), cover.end());
    return first << 24 | cover.size();
  }
  CoverView View(std::uint64_t place) const
  {
    return CoverView(this->Pool.data() + (place >> 24), place & 0xFFFFFF);
  }
  struct TetHash
  {
    std::size_t operator()(const std::array<int, 4>& v) const
    {
      std::uint64_t h = 0x9E3779B97F4A7C15ull;
      for (int x : v)
      {
        h = (h ^ static_cast<std::uint32_t>(x)) * 0x100000001B3ull;
      }
      return static_cast<std::size_t>(h ^ (h >> 29));
    }
  };
  static int Misassigned(CoverView cover, std::int32_t material);
  /// Tet t's candidates: its relabelling first, then the interior flips around it.
  std::vector<FlipCandidate> Candidates(int t) const;
  std::int32_t Dominant(CoverView cover, const std::vector<std::int32_t>& allowed) const;
  bool ImproveTet(int t, double floor, std::vector<int>& touched);
  struct ScoredChange
  {
    int Gain;          // misassigned voxels removed
    double Worst;      // worst quality of the new tets
    std::size_t Index; // of the candidate
  };
  std::vector<ScoredChange> Score(std::vector<FlipCandidate>& candidates,
    double floor,
    std::vector<std::vector<int>>& newWrong) const;
  /// Score with the covers from coverOf (a tet's vertices -> its Cover).
  template<typename CoverFn>
  std::vector<ScoredChange> ScoreWith(std::vector<FlipCandidate>& candidates,
    double floor,
    std::vector<std::vector<int>>& newWrong,
    CoverFn&& coverOf) const;
  /// With more than one thread: the covers the pops of `tets` would look up on the mesh as it
  /// is, found in parallel and filed in Covers (a cover depends on its tet's vertices only,
  /// and no vertex moves here, so a pop then finds the cover it would compute). Its workers
  /// poll progress (optional); false when it asked to stop.
  bool Prefetch(const std::vector<int>& tets, double floor, Progress* progress);
  bool Apply(const FlipCandidate& cand,
    const std::vector<int>& newWrong,
    std::vector<int>& touched);
  void Store(const std::vector<int>& slots, const std::vector<int>& wrong);

  TetTopology& Topo;
  std::vector<double>& Quality;
  FlipContext Context;
  const LabelGrid& Labels;
  std::vector<int> Wrong; // per slot: misassigned voxels of the tet
  // CoverOf's memo: each tet's place in Pool, the covers' entries one after the other (a map of
  // vectors took 96 bytes per cover beside the entries: aal N 20000's largest item, 28.6 MB).
  mutable std::unordered_map<std::array<int, 4>, std::uint64_t, TetHash> Covers;
  mutable std::vector<std::pair<std::int32_t, int>> Pool;
  int Threads = 1; // ResolveThreads's
  bool Stopped = false;
};
} // namespace voxeltet
