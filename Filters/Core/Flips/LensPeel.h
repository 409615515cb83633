// The lens peel of the optimizer (Documentation/Algorithm.md section 5, "boundary slivers and
// lenses"): a thin lens of flat tets whose vertices all lie on the surface (the dual meshes it
// where a curved surface has few vertices, e.g. the torus' flat tops). No flip or move reaches
// inside it, and a single tet cannot go without pinching the surface at its apex, so the lens
// goes as a whole. This file finds it; FlipSession.cxx applies it.
#pragma once

#include "Flips/TetTopology.h"

#include <cstdint>
#include <vector>

namespace voxeltet
{
/// The tets to remove (sorted slots) and their vertices (sorted, unique); empty: none.
struct LensRemoval
{
  std::vector<int> Tets;
  std::vector<int> Vertices;
};

/// The lens around tet t: the connected tets of t's material flatter than flatAngle (minimal
/// dihedral, degrees) with their four vertices on the surface (classes[v] > 0), breadth-first
/// from t, at most 64. Returns its smallest prefix (of at least two tets) whose removal keeps
/// every material a 2-manifold and turns the surface little: each exposed face's new outward
/// normal within acos(peelCosine) of a removed boundary face's. Interface faces never become
/// domain boundary.
LensRemoval FindLensPeel(const TetTopology& topo,
  const std::vector<std::uint8_t>& classes,
  int t,
  double flatAngle,
  double peelCosine);
} // namespace voxeltet
