// The optimizer's relocation (Documentation/Algorithm.md section 5, "relocation"): where many
// materials meet, nearly every vertex lies on a junction curve or is a corner, so a flat tet
// there has no vertex its constraint lets move far enough, and no flip, peel or relabel
// removes it. Its last resort moves one of its constrained vertices freely in space
// (VertexSmoother::Relocate): the connectivity stays, so the mesh stays valid and every
// material a 2-manifold, but the material volumes and interface areas around the vertex change.
// RelocationBudget bounds that change against the dual's, per material and per label pair.
#pragma once

#include "Common/LabelGrid.h"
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
class RelocationBudget
{
public:
  /// Over the run, the sum of |dV| of the relocations charged to a material is at most this
  /// fraction of its volume in the mesh the budget was made from (the dual), and the sum of
  /// |dA| charged to a label pair at most this fraction of the pair's area there (Outside for
  /// the domain boundary). Together with the flips' and peels' budgets (0.5 % each, Flips.h)
  /// no material or interface drifts by more than 1 % through the optimizer's own changes.
  static constexpr double VolumeFraction = 0.005;
  static constexpr double AreaFraction = 0.005;
  /// And the net (signed) change of a material's volume at most this fraction of it: the
  /// relocations move volume back and forth, they do not grow or shrink a material.
  static constexpr double NetVolumeFraction = 0.001;
  /// With the image: a vertex ends at most this many voxels from where its first relocation
  /// found it (a one-material surface has a large volume budget, not a large reach).
  static constexpr double MaximumOffset = 2.0;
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
  /// From now on only the per-material sum of |dV|, the voxel-volume test and the reach bound
  /// a move, not the label pairs' areas nor the net volume change: the mean-quality sweep's
  /// corner moves (Documentation/Algorithm.md section 5, mean quality), on a budget of their own.
  void BoundVolumesOnly() { this->VolumesOnly = true; }

private:
  using Pair = std::pair<std::int32_t, std::int32_t>;    // (lower, higher) label
  std::map<std::int32_t, std::array<double, 3>> Volumes; // per material: start, spent, net
  std::map<Pair, std::array<double, 2>> Areas;           // per pair: start, spent
  std::map<std::int32_t, std::array<double, 2>> Image;   // per material: voxels', current
  std::vector<Vec3> Anchors; // per vertex: where its first relocation found it (NaN: none)
  double Reach = std::numeric_limits<double>::infinity(); // MaximumOffset voxels
  bool VolumesOnly = false;                               // BoundVolumesOnly
  std::vector<Move> From; // the vertices of the last Allows, and where they were
  std::vector<std::pair<std::int32_t, double>> VolumeChange; // of the last allowed move
  std::vector<std::pair<Pair, double>> AreaChange;
};
} // namespace voxeltet
