// The tagged surfaces of a multi-material tet mesh, shared by the Gmsh and Medit writers:
// the outer boundary of each material and each interface between two materials.
#pragma once

#include "Common/TetMesh.h"

#include <array>
#include <string>
#include <vector>

namespace voxeltet
{
/// One triangle of a tagged surface, oriented outward from the surface's first material.
struct SurfaceTriangle
{
  std::array<int, 3> Vertices{ 0, 0, 0 };
  int Surface = 0; // 1-based index into MeshSurfaces::Names
};

struct MeshSurfaces
{
  std::vector<SurfaceTriangle> Triangles; // sorted by surface, then by vertices
  /// Name of surface s (at s - 1): "boundary_<L>" (material L against the outside) or
  /// "interface_<A>_<B>" (A < B, triangles oriented from A towards B). L, A, B are labels.
  std::vector<std::string> Names;
};

/// Faces seen by exactly one tet are boundary faces; faces between two tets of different
/// materials are interface faces. Faces shared by more than two tets (an invalid mesh, which
/// CheckTetMesh reports) are skipped. Surfaces are numbered in ascending (A, B) order with the
/// outside last, so the numbering is deterministic.
MeshSurfaces ExtractSurfaces(const TetMesh& mesh, const std::vector<long long>& labelValues);

/// Positive tag of each material for formats that need one (Gmsh physical groups, Medit
/// references): the label itself when every label is >= 1, else material index + 1. One tag
/// per material index used by the mesh or listed in labelValues.
std::vector<int> VolumeTags(const TetMesh& mesh, const std::vector<long long>& labelValues);

/// The label of material m (m itself when labelValues does not list it).
long long MaterialLabel(const std::vector<long long>& labelValues, int m);
} // namespace voxeltet
