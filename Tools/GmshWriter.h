// Writes a multi-material tet mesh as a Gmsh mesh file, format 2.2 ASCII, which Gmsh, FEniCS
// (meshio / dolfin-convert), Elmer (ElmerGrid 14), GetDP, Code_Aster and most FEM codes read.
#pragma once

#include "Common/TetMesh.h"

#include <string>
#include <vector>

namespace voxeltet
{
/// The file holds, with 1-based ids:
/// - $PhysicalNames: one 3D group per material, tag = the label, name "material_<label>"; one
///   2D group per surface of ExtractSurfaces(), tag = the surface's tag (the rule of
///   MeshSurfaces.h: boundary_L = L, interface_A_B = 100000 A + B), name "boundary_<L>" or
///   "interface_<A>_<B>".
/// - $Nodes: the mesh points (world coordinates, 17 significant digits).
/// - $Elements: first the surface triangles (type 2, oriented outward from the surface's first
///   material), then the tets (type 4, positively oriented: Gmsh's convention is VTK's).
///   Each element has two tags: physical group and elementary entity (the same number).
/// Returns false with a message when a label cannot be tagged or the file cannot be written.
bool WriteGmshMesh(const std::string& fileName,
  const TetMesh& mesh,
  const std::vector<long long>& labelValues,
  std::string& error);
} // namespace voxeltet
