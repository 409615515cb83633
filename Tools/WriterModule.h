// The Exodus II and XDMF + HDF5 writers are built into a module of their own
// (libvoxeltet_writers.so, beside libvoxeltetFilters.so), loaded only by a run that writes one of
// those formats. Linked into the tool, their libraries (VTK's exodusII with netCDF, the MPI build
// of HDF5 it pulls, curl, TLS, Kerberos, ICU; the serial HDF5 of the XDMF writer) were loaded by
// every run and held about 8 MiB of resident pages, a tenth of the peak on a 0.9 M-voxel image.
#pragma once

#include "Common/TetMesh.h"

#include <string>
#include <vector>

namespace voxeltet
{
/// The signature of WriteXdmfMesh and WriteExodusMesh.
using MeshWriter = bool (*)(const std::string& fileName,
  const TetMesh& mesh,
  const std::vector<long long>& labelValues,
  std::string& error);

/// The module's C entry points (WriterModuleExports.cxx).
constexpr const char* XdmfWriterSymbol = "voxeltet_write_xdmf";
constexpr const char* ExodusWriterSymbol = "voxeltet_write_exodus";

/// The writer named `symbol`, from the module found at VOXELTET_WRITERS_MODULE relative to the
/// running executable's folder (the build and install trees both keep bin/ and lib/ side by side),
/// else by the module's name alone (the executable's run path). The module stays loaded. Returns
/// nullptr with a message when the module or the symbol is missing.
MeshWriter LoadMeshWriter(const char* symbol, std::string& error);
} // namespace voxeltet
