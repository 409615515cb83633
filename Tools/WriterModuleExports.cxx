// The C entry points of libvoxeltet_writers.so (WriterModule.h), looked up by LoadMeshWriter.
#include "WriterModule.h"

#ifdef VOXELTET_HAS_XDMF
#include "XdmfWriter.h"
#endif
#ifdef VOXELTET_HAS_EXODUS
#include "ExodusWriter.h"
#endif

#include <type_traits>

#define VOXELTET_WRITER_EXPORT extern "C" __attribute__((visibility("default")))

#ifdef VOXELTET_HAS_XDMF
VOXELTET_WRITER_EXPORT bool voxeltet_write_xdmf(const std::string& fileName,
  const voxeltet::TetMesh& mesh,
  const std::vector<long long>& labelValues,
  std::string& error)
{
  return voxeltet::WriteXdmfMesh(fileName, mesh, labelValues, error);
}
static_assert(std::is_same<decltype(&voxeltet_write_xdmf), voxeltet::MeshWriter>::value,
  "voxeltet_write_xdmf has the MeshWriter signature");
#endif

#ifdef VOXELTET_HAS_EXODUS
VOXELTET_WRITER_EXPORT bool voxeltet_write_exodus(const std::string& fileName,
  const voxeltet::TetMesh& mesh,
  const std::vector<long long>& labelValues,
  std::string& error)
{
  return voxeltet::WriteExodusMesh(fileName, mesh, labelValues, error);
}
static_assert(std::is_same<decltype(&voxeltet_write_exodus), voxeltet::MeshWriter>::value,
  "voxeltet_write_exodus has the MeshWriter signature");
#endif
