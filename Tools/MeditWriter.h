// Writes a multi-material tet mesh as a Medit / INRIA Gamma mesh (.mesh, ASCII, version 2),
// the format of MMG, FreeFEM, Medit, TetGen (-g) and meshio.
#pragma once

#include "Common/TetMesh.h"

#include <string>
#include <vector>

namespace voxeltet
{
/// The file holds, with 1-based vertex ids (MeshVersionFormatted 2: double coordinates):
/// - comment lines (#) naming each reference: "material_<label>" for tets, and
///   "boundary_<L>" / "interface_<A>_<B>" for triangles (see ExtractSurfaces());
/// - Vertices: x y z with reference 0;
/// - Triangles: the tagged surfaces, reference = the surface's tag (MeshSurfaces.h), oriented
///   outward from the surface's first material;
/// - Tetrahedra: positively oriented (MMG's convention, which is VTK's), reference = the label.
/// Returns false with a message when a label cannot be tagged or the file cannot be written.
bool WriteMeditMesh(const std::string& fileName,
  const TetMesh& mesh,
  const std::vector<long long>& labelValues,
  std::string& error);
} // namespace voxeltet
