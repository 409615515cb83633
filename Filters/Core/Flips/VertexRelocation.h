// The optimizer's relocation (Documentation/Algorithm.md section 5, "relocation"): where many
// materials meet, nearly every vertex lies on a junction curve or is a corner, so a flat tet
// there has no vertex its constraint lets move far enough, and no flip, peel or relabel
// removes it. Its last resort moves one of its constrained vertices freely in space
// (VertexSmoother::Relocate): the connectivity stays, so the mesh stays valid and every
// material a 2-manifold, but the material volumes and interface areas around the vertex change.
// RelocationBudget bounds the volume change against the dual's volumes, per material, and with
// the image keeps it from adding to the materials' voxel-volume errors; or, with KeepVoxels
// (the optimizer's choice since session 12), from misclassifying a voxel more.
#pragma once

#include "Common/LabelGrid.h"
#include "Common/TetQuality.h"
#include "Common/Vec3.h"
#include "Flips/TetTopology.h"

#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <utility>
#include <vector>

namespace voxeltet
{
/// The voxel test's counts of a tet (OwnAndOutside: the voxel centres of its material and of
/// the background), remembered by its corners and material, of which they are a pure function.
/// A trial move re-counts the whole star before and after, and most of those tets, unmoved or
/// at the place an earlier trial tried, were counted before (section 5, the voxel test).
class TetCoverMemo
{
public:
  std::array<int, 2> Count(const LabelGrid& labels,
    const std::array<const Vec3*, 4>& corners,
    std::int32_t material);

private:
  struct Entry
  {
    std::array<Vec3, 4> Corners;
    std::int32_t Material = 0;
    bool Filled = false;
    std::array<int, 2> Counts{ 0, 0 };
  };
  static constexpr std::size_t Size = std::size_t(1) << 14; // direct-mapped, 1.8 MB when full
  std::vector<Entry> Entries;
};

/// The relocation's wider search (VertexSmoother::Relocate, after the ideal apex and the worst
/// tet's gradient; Documentation/Algorithm.md section 5, relocation): trial steps for v, each a
/// sixth of its star's mean edge long. First the steepest ascent of the star's minimum, the
/// least-norm point of the convex hull of the gradients of its tets within a quarter of the
/// worst's gap to the target (the worst tet's own gradient alone lowers a tet next to it:
/// half the worst tets' corner and curve vertices found no improving position); then the 26
/// directions of a voxel's neighbours, a pattern search for the stars whose minimum has no
/// ascent direction in the gradients' sense (several tets at the minimum, facing each other).
/// quality: the ranks of the tet slots (FastQuality.h); target: the rank aimed at.
std::vector<Vec3> RelocationSteps(const TetTopology& topo,
  QualityMeasure measure,
  const std::vector<double>& quality,
  double target,
  int v);

class RelocationBudget
{
public:
  /// Over the run, the sum of |dV| of the moves charged to a material is at most this fraction
  /// of its volume in the mesh the budget was made from (the dual). With the image, the
  /// voxel-volume test below decides the direction; the label pairs' areas and the net change
  /// are not bounded (Documentation/Algorithm.md section 5, relocation: both bounds refused
  /// most moves, the net one those toward the voxels' volumes too).
  static constexpr double VolumeFraction = 0.005;
  /// With the image: a vertex ends at most this many voxels from where its first relocation
  /// found it (a one-material surface has a large volume budget, not a large reach).
  static constexpr double MaximumOffset = 2.0;
  /// And at most this fraction of its star's mean edge there, if that is more: a coarse tet's
  /// vertex needs room in proportion to its edges (jhu189 N 5000: edges of 12-54 voxels, most
  /// of its improving relocations beyond 2 voxels); the voxel test bounds what it may cost.
  static constexpr double EdgeReach = 0.125;
  explicit RelocationBudget(const TetTopology& topo);
  /// With the image: a move must also not take the star's materials, summed, further from
  /// their voxels' volumes (the relocations then never add to the volume error), and a vertex
  /// may end at most `reach` voxels from its anchor.
  void SetImage(const LabelGrid& labels, double reach = MaximumOffset);
  /// The materials' current volumes (call it when other changes moved them: the fit, peels).
  void Refresh(const TetTopology& topo);
  /// A vertex and where it goes.
  using Move = std::pair<int, Vec3>;
  /// Whether moving v to p fits what is left; the changes are kept for Charge.
  bool Allows(const TetTopology& topo, int v, const Vec3& p)
  {
    return this->Allows(topo, std::vector<Move>{ { v, p } });
  }
  /// The same for vertices moved together (a contraction onto a point between the edge's
  /// ends moves both to it): the changes of the tets around any of them, all moved.
  bool Allows(const TetTopology& topo, const std::vector<Move>& moves);
  /// Charges the changes of the last move Allows accepted.
  void Charge();
  /// Forgets v's anchor: v was taken out and put back elsewhere (a contraction's
  /// re-insertion), so its next relocation anchors where it is then.
  void Forget(int v);
  /// With the image, from now on the test against it is the star's voxels instead of the
  /// volumes: its tets must cover at least as many voxel centres of their own material as
  /// before the move (no foreground voxel more misclassified), and at most as many more of the
  /// background as they gained of their own (the mesh grows out only where it gains more of its
  /// labels than of the background). The reach stays; the volume fraction does not bound these
  /// moves (Documentation/Algorithm.md section 5, the voxel test).
  void KeepVoxels() { this->Voxels = true; }
  /// The rescue of a very bad tet (Documentation/Algorithm.md section 5, the rescue's
  /// allowance): until reset to 0, the voxel test lets a move lose up to `voxels` voxel centres
  /// (own ones lost, or background ones gained beyond the own ones gained).
  void AllowVoxelLoss(int voxels) { this->Slack = voxels; }
  /// The voxels the last move Allows accepted lost that way (0 without a loss).
  int LastVoxelLoss() const { return this->Loss; }

private:
  std::map<std::int32_t, std::array<double, 2>> Volumes; // per material: start, spent
  std::map<std::int32_t, std::array<double, 2>> Image;   // per material: voxels', current
  std::vector<Vec3> Anchors;   // per vertex: where its first relocation found it (NaN: none)
  std::vector<double> Reaches; // per vertex: its reach from there (with Anchors)
  double Reach = std::numeric_limits<double>::infinity(); // MaximumOffset voxels
  bool Voxels = false;                                    // KeepVoxels
  const LabelGrid* Labels = nullptr;                      // the image (SetImage)
  TetCoverMemo Covers;                                    // KeepVoxels' counts
  std::vector<Move> From;        // the vertices of the last Allows, and where they were
  std::vector<double> FromReach; // and their reaches
  std::vector<std::pair<std::int32_t, double>> VolumeChange; // of the last allowed move
  int Slack = 0;                                             // AllowVoxelLoss
  int Loss = 0;                                              // LastVoxelLoss
};
} // namespace voxeltet
