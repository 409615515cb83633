// Writes a multi-material tet mesh as XDMF 3 + HDF5 (mesh.xdmf + mesh.h5 beside it), the form
// DOLFINx's XDMFFile reads natively (read_mesh, read_meshtags); ParaView opens it too.
#pragma once

#include "Common/TetMesh.h"

#include <string>
#include <vector>

namespace voxeltet
{
/// The HDF5 file that goes with an .xdmf file: the same path with the extension .h5. Inline: the
/// tool lists it among its outputs without loading the writers' module (WriterModule.h).
inline std::string XdmfHeavyDataPath(const std::string& xdmfFileName)
{
  const auto dot = xdmfFileName.find_last_of('.');
  const auto slash = xdmfFileName.find_last_of('/');
  const bool hasExtension = dot != std::string::npos && (slash == std::string::npos || dot > slash);
  return (hasExtension ? xdmfFileName.substr(0, dot) : xdmfFileName) + ".h5";
}

/// The .xdmf file holds three grids, whose data are in the .h5 file (0-based vertex ids):
/// - "mesh": the tets (Tetrahedron, positively oriented; /Mesh/topology) and the points (XYZ;
///   /Mesh/geometry);
/// - "cell_tags": the same tets with the cell attribute "cell_tags" = the label of each tet
///   (/CellTags/values);
/// - "facet_tags": the boundary and interface triangles of ExtractSurfaces() (Triangle;
///   /FacetTags/topology) with the cell attribute "facet_tags" = their tag (MeshSurfaces.h;
///   /FacetTags/values).
/// Returns false with a message when a label cannot be tagged or a file cannot be written.
bool WriteXdmfMesh(const std::string& fileName,
  const TetMesh& mesh,
  const std::vector<long long>& labelValues,
  std::string& error);
} // namespace voxeltet
