// The tagged surfaces of a multi-material tet mesh, shared by every writer that stores facets
// (Gmsh, Medit, XDMF, Exodus side sets, the --surfaces file): the outer boundary of each
// material and each interface between two materials, with tags that follow one fixed rule.
#pragma once

#include "Common/TetMesh.h"

#include <array>
#include <string>
#include <vector>

namespace voxeltet
{
/// The tag rule, the same for every mesh (Documentation/UserGuide.md, "Feeding an FEM code"):
/// - the cells of label L: tag L;
/// - the outer boundary of label L (L against the outside of the mesh): tag L;
/// - the interface between labels A < B: tag InterfaceTagBase * A + B.
/// Labels must be in 1 .. MaximumTaggedLabel, so that every tag is a positive 32-bit integer
/// and an interface tag (>= 100001) never equals a boundary tag (<= 21474).
constexpr long long InterfaceTagBase = 100000;
constexpr long long MaximumTaggedLabel = 21474;
inline int BoundaryTag(long long label)
{
  return static_cast<int>(label);
}
inline int InterfaceTag(long long a, long long b)
{
  return static_cast<int>(InterfaceTagBase * (a < b ? a : b) + (a < b ? b : a));
}

/// One triangle of a tagged surface, oriented outward from the surface's first material.
struct SurfaceTriangle
{
  std::array<int, 3> Vertices{ 0, 0, 0 };
  int Surface = 0; // 1-based index into MeshSurfaces::Names / Tags
  int Tet = 0;     // the tet on the first material's side (its face is this triangle)
  int Face = 0;    // that face's index in TetFaces
};

struct MeshSurfaces
{
  std::vector<SurfaceTriangle> Triangles; // sorted by surface, then by vertices
  /// Name of surface s (at s - 1): "boundary_<L>" (material L against the outside) or
  /// "interface_<A>_<B>" (labels A < B, triangles oriented from A towards B).
  std::vector<std::string> Names;
  /// Tag of surface s (at s - 1): BoundaryTag(L) or InterfaceTag(A, B).
  std::vector<int> Tags;
};

/// Faces seen by exactly one tet are boundary faces; faces between two tets of different
/// materials are interface faces. Faces shared by more than two tets (an invalid mesh, which
/// CheckTetMesh reports) are skipped. Surfaces are in ascending (A, B) label order with the
/// outside last (boundary_L after every interface_L_B), so the order is deterministic.
MeshSurfaces ExtractSurfaces(const TetMesh& mesh, const std::vector<long long>& labelValues);

/// False with a message when a label of the mesh is outside 1 .. MaximumTaggedLabel: the
/// formats with tags (.msh, .mesh, .xdmf, .exo, --surfaces) cannot follow the rule then.
bool CheckTaggableLabels(const TetMesh& mesh,
  const std::vector<long long>& labelValues,
  std::string& error);

/// Tag of each material index: its label (CheckTaggableLabels must have passed). One tag per
/// material index used by the mesh or listed in labelValues.
std::vector<int> VolumeTags(const TetMesh& mesh, const std::vector<long long>& labelValues);

/// The label of material m (m itself when labelValues does not list it).
long long MaterialLabel(const std::vector<long long>& labelValues, int m);
} // namespace voxeltet
