// Writes a multi-material tet mesh as Exodus II (through VTK's bundled exodusII library), the
// format of MOOSE, Sierra, Cubit and ParaView's Exodus reader.
#pragma once

#include "Common/TetMesh.h"

#include <string>
#include <vector>

namespace voxeltet
{
/// The file holds:
/// - one TETRA element block (4 nodes) per material: block id = the label, name "material_<label>"
///   (elements numbered block after block, in ascending label order);
/// - one side set per surface of ExtractSurfaces(): id = its tag (MeshSurfaces.h), name
///   "boundary_<L>" / "interface_<A>_<B>", sides given as (element of the first material,
///   Exodus side number);
/// - one node set per surface: the same id and name, the surface's nodes;
/// - the element variable MaterialId at time 0 (the label; Exodus variables are real).
/// Returns false with a message when a label cannot be tagged or the file cannot be written.
bool WriteExodusMesh(const std::string& fileName,
  const TetMesh& mesh,
  const std::vector<long long>& labelValues,
  std::string& error);
} // namespace voxeltet
