// Step 3 of the dual tetrahedralisation: relabel Delaunay cells until the boundary of every
// material is a closed 2-manifold and every site is a vertex of a kept tet
// (Documentation/Algorithm.md section 4, "non-manifold spots repaired").
//
// The test is local: material m is manifold at vertex v iff, in the star of v (infinite cells
// included, so that its link is a sphere), the cells of m and the other cells each form one
// face-connected set (or one of them is empty): then the m cells form a disk in the link. This
// is exactly what CheckTetMesh asks for the edges and vertices of each material boundary.
#pragma once

#include "Common/Parallel.h"
#include "Common/Progress.h"
#include "Dual/CellComplex.h"

#include <cstddef>
#include <cstdint>
#include <deque>
#include <vector>

namespace voxeltet
{
namespace dual
{
enum class RepairOutcome
{
  Done,
  Aborted,
  Failed // a vertex is still pinched after the last resort: never expected, reported if so
};

struct RepairCounts
{
  std::size_t RelabelledTets = 0;
  std::size_t LocalRepairs = 0;
  std::size_t FallbackRepairs = 0; // SettledStars + ClearedStars
  std::size_t SettledStars = 0;    // stars given their cheapest uniform or removal relabelling
  std::size_t ClearedStars = 0;    // stars fixed by removals only (the terminating last resort)
  std::size_t RescuedSites = 0;
  std::size_t AbandonedSites = 0; // sites left out: no rescue, or stranded by a local repair
};

class ManifoldRepair
{
public:
  /// labels: per cell (infinite cells Outside, never changed), updated in place.
  /// siteMaterial: per vertex, the material its cluster's voxels mostly have; siteVoxels: the
  /// number of voxels of its cluster (a rescue may cost at most that many voxels).
  ManifoldRepair(const CellComplex& complex,
    const CellCoverage& coverage,
    const std::vector<std::int32_t>& siteMaterial,
    const std::vector<double>& siteVoxels,
    int maximumVisits,
    std::vector<std::int32_t>& labels);
  /// Reports progress through its part of the stage (and asks it to stop) every 8192 vertices.
  /// Every material is then manifold at every vertex. A vertex left without a labelled cell
  /// (Usage 0, see IsUsed) is to be left out of the mesh: a site no cell could take at an
  /// acceptable cost (Rescue), one whose last cell a local repair dropped because keeping it
  /// cost more than the site is worth (AddRemoval), or one of the removal-only last resort.
  RepairOutcome Run(const ProgressRange& progress, RepairCounts& counts);
  /// After Run: drops the flat tets lying on the domain boundary (minimal dihedral angle below
  /// maximumAngle degrees, no more voxels of their material than of the background) when the
  /// boundary stays manifold and every vertex stays used. Returns how many were dropped.
  /// onBackground: per vertex, whether one of its cluster's background faces is near it
  /// (SitePlacement.h, ClustersOnBackground); a peel never makes another vertex a boundary one.
  std::size_t PeelBoundarySlivers(double maximumAngle, const std::vector<char>& onBackground);
  /// After Run and the peel: a vertex with no background face of its cluster near it
  /// (onBackground 0) that lies on the domain boundary, the bottom of a pit, gets the background
  /// cells of its star filled, each with its best material (AlternativeLabel), when that costs
  /// at most what the site is worth (SiteWorth) and every material stays manifold at the filled
  /// cells' vertices. Returns how many cells were filled (PitFill.cxx).
  std::size_t FillPits(const std::vector<char>& onBackground);
  /// After Run: whether vertex v is a vertex of a labelled cell.
  bool IsUsed(int v) const { return Usage[v] > 0; }

private:
  // Prefer fewer label changes among repairs that misplace the same number of voxels.
  static constexpr double ChangePenalty = 0.01;

  struct Star
  {
    std::vector<int> Cells;              // ascending cell ids
    std::vector<std::array<int, 3>> Adj; // local neighbours across the faces holding v
    std::vector<std::int32_t> Labels;    // current label of each cell
  };
  struct Change
  {
    int Cell;
    std::int32_t Label;
  };
  struct Option
  {
    std::vector<Change> Changes;
    double Cost = 0;
  };

  void BuildStar(int v, Star& star) const;
  int Components(const Star& star, const std::vector<char>& inSet, std::vector<int>& comp) const;
  bool IsManifold(const Star& star, std::int32_t m) const;
  /// The first material that is not manifold at the star's vertex, or Outside if none.
  std::int32_t FirstPinchedMaterial(const Star& star) const;
  /// True when all finite cells around v have one label: then every material is manifold at v.
  bool HasUniformStar(int v) const;
  bool IsVertexGood(int v);
  void ProcessVertex(int v, RepairCounts& counts);
  void Rescue(int v, RepairCounts& counts);
  void RepairLocally(const Star& star, std::int32_t m, RepairCounts& counts);
  bool Settle(const Star& star, std::int32_t m, RepairCounts& counts);
  void Clear(const Star& star, std::int32_t m, RepairCounts& counts);
  std::vector<Option> RemovalOptions(const Star& star, std::int32_t m) const;
  bool FixesVertex(const Star& star, const Option& option) const;
  bool Strands(const Option& option) const;
  Option KeepAndFill(const Star& star, std::int32_t m, const std::vector<char>& keep);
  /// The options of RepairLocally for m, priced by their own changes only.
  std::vector<Option> CandidateOptions(const Star& star, std::int32_t m);
  static Star After(const Star& star, const Option& option);
  double FinishCost(Star star, int steps);
  void AddRemoval(Option& option, int cell, std::int32_t m, std::vector<std::pair<int, int>>& lost);
  std::int32_t AlternativeLabel(int cell, std::int32_t m, bool allowOutside) const;
  double RelabelCost(int cell, std::int32_t from, std::int32_t to) const;
  /// The voxels a repair may spend to keep site v a vertex (as much as its rescue may).
  double SiteWorth(int v) const;
  void Apply(const std::vector<Change>& changes, RepairCounts& counts);
  void Enqueue(int v);
  bool IsPeelable(int cell, double maximumAngle, const std::vector<char>& onBackground) const;
  /// The background cells of v's star and their best materials, and the voxels that costs;
  /// false when there are none or v is on the hull (an infinite cell in its star).
  bool PitCells(int v, std::vector<Change>& fill, double& cost) const;
  bool ProcessQueue(const ProgressRange& progress, RepairCounts& counts);

  const CellComplex& Complex;
  const CellCoverage& Coverage;
  const std::vector<std::int32_t>& SiteMaterial;
  const std::vector<double>& SiteVoxels;
  const int MaximumVisits;
  std::vector<std::int32_t>& Labels;
  std::vector<int> Usage;        // per vertex: incident cells with a material
  std::vector<int> Visits;       // per vertex: local repairs made there
  std::vector<int> TimesChanged; // per cell: label changes so far
  std::vector<char> Frozen;      // per cell: set by a settlement, never settled again
  std::vector<char> Queued;
  std::vector<char> Abandoned; // per vertex: no cell could take it at an acceptable cost
  std::deque<int> Queue;
  bool RemovalOnly = false; // the last resort: only labelled -> background changes, terminates
};
} // namespace dual
} // namespace voxeltet
