// The interface relabel of the optimizer (Documentation/Algorithm.md section 5, "interface
// slivers"): a flat tet between materials whose four vertices lie on junction curves or corners
// cannot move and no flip applies (every face is an interface); given to the neighbouring
// material it shares the most face area with, it lies (mostly) inside that material, its
// vertices' classes drop and the interior flips and smoothing can remove it. This file finds
// the relabel; FlipSession.cxx applies it.
#pragma once

#include "Common/LabelGrid.h"
#include "Flips/Flips.h"
#include "Flips/TetTopology.h"

#include <cstdint>
#include <optional>

namespace voxeltet
{
/// The material interface tet t may take instead of its own A: t must be flatter than
/// flatAngle (minimal dihedral, degrees) with no domain-boundary face; the choice is the
/// neighbouring material B with the largest shared face area (ties: the smaller label). The
/// relabel must keep every material a 2-manifold at t's vertices, keep A face-connected (t's
/// neighbours of A reach each other without t; t is never A's last tet of a component), and
/// t's volume must fit the budget of A and B. std::nullopt when any of that fails.
/// With `image` (a rescued tet that covers no voxel centre of A, section 5, the rescue): B is
/// the neighbouring material of the largest shared area among those of which t covers a voxel
/// centre, and no budget applies (the relabel misclassifies fewer voxels, so it never cycles).
std::optional<std::int32_t> FindInterfaceRelabel(const TetTopology& topo,
  const MaterialVolumeBudget& budget,
  int t,
  double flatAngle,
  const LabelGrid* image = nullptr);
} // namespace voxeltet
