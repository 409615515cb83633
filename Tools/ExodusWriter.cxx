#include "ExodusWriter.h"

#include "MeshSurfaces.h"

#include <vtk_exodusII.h>

#include <algorithm>
#include <map>

namespace voxeltet
{
namespace
{
/// Exodus side number (1-based) of each face of TetFaces: Exodus TETRA4 sides are
/// (1,2,4), (2,3,4), (1,4,3), (1,3,2) with 1-based nodes.
constexpr int ExodusSide[4] = { 2, 3, 1, 4 };

class ExodusFile
{
public:
  explicit ExodusFile(const std::string& path)
  {
    int cpuWordSize = 8, ioWordSize = 8;
    this->Id = ex_create(path.c_str(), EX_CLOBBER, &cpuWordSize, &ioWordSize);
  }
  ~ExodusFile()
  {
    if (this->Id >= 0)
    {
      ex_close(this->Id);
    }
  }
  ExodusFile(const ExodusFile&) = delete;
  ExodusFile& operator=(const ExodusFile&) = delete;
  int Id = -1;
};

/// ex_put_names takes char*[]: the names stay owned by the vector of strings.
int PutNames(int exoid, ex_entity_type type, std::vector<std::string>& names)
{
  std::vector<char*> pointers;
  for (std::string& n : names)
  {
    pointers.push_back(&n[0]);
  }
  return pointers.empty() ? 0 : ex_put_names(exoid, type, pointers.data());
}

using Blocks = std::map<int, std::vector<int>>; // label -> its tets, in ascending label order

/// The nodes' coordinates and their names.
int PutCoordinates(int exoid, const TetMesh& mesh)
{
  std::vector<double> x, y, z;
  for (const Vec3& p : mesh.Points)
  {
    x.push_back(p[0]);
    y.push_back(p[1]);
    z.push_back(p[2]);
  }
  int status = ex_put_coord(exoid, x.data(), y.data(), z.data());
  std::vector<std::string> coordinateNames{ "x", "y", "z" };
  std::vector<char*> coordinatePointers{
    &coordinateNames[0][0], &coordinateNames[1][0], &coordinateNames[2][0]
  };
  status = status ? status : ex_put_coord_names(exoid, coordinatePointers.data());
  return status;
}

/// One TETRA element block per material, named material_<label>.
int PutBlocks(int exoid, const TetMesh& mesh, const Blocks& blocks)
{
  int status = 0;
  std::vector<std::string> blockNames;
  for (const auto& [label, tets] : blocks)
  {
    std::vector<int> connectivity;
    for (int t : tets)
    {
      for (int v : mesh.Tets[t])
      {
        connectivity.push_back(v + 1);
      }
    }
    status =
      status
        ? status
        : ex_put_block(
            exoid, EX_ELEM_BLOCK, label, "TETRA", static_cast<int64_t>(tets.size()), 4, 0, 0, 0);
    status = status
               ? status
               : ex_put_conn(exoid, EX_ELEM_BLOCK, label, connectivity.data(), nullptr, nullptr);
    blockNames.push_back("material_" + std::to_string(label));
  }
  status = status ? status : PutNames(exoid, EX_ELEM_BLOCK, blockNames);
  return status;
}

/// A side set and a node set per surface (tags and names of MeshSurfaces); element: each tet's
/// 1-based Exodus element number.
int PutSurfaceSets(int exoid, const MeshSurfaces& surfaces, const std::vector<int>& element)
{
  int status = 0;
  const int numberOfSurfaces = static_cast<int>(surfaces.Names.size());
  std::vector<std::vector<int>> sideElements(numberOfSurfaces), sides(numberOfSurfaces),
    nodes(numberOfSurfaces);
  for (const SurfaceTriangle& tri : surfaces.Triangles)
  {
    sideElements[tri.Surface - 1].push_back(element[tri.Tet]);
    sides[tri.Surface - 1].push_back(ExodusSide[tri.Face]);
    for (int v : tri.Vertices)
    {
      nodes[tri.Surface - 1].push_back(v + 1);
    }
  }
  for (int s = 0; s < numberOfSurfaces; ++s)
  {
    const int id = surfaces.Tags[s];
    status = status
               ? status
               : ex_put_set_param(exoid, EX_SIDE_SET, id, static_cast<int64_t>(sides[s].size()), 0);
    status =
      status ? status : ex_put_set(exoid, EX_SIDE_SET, id, sideElements[s].data(), sides[s].data());
    std::sort(nodes[s].begin(), nodes[s].end());
    nodes[s].erase(std::unique(nodes[s].begin(), nodes[s].end()), nodes[s].end());
    status = status
               ? status
               : ex_put_set_param(exoid, EX_NODE_SET, id, static_cast<int64_t>(nodes[s].size()), 0);
    status = status ? status : ex_put_set(exoid, EX_NODE_SET, id, nodes[s].data(), nullptr);
  }
  std::vector<std::string> setNames = surfaces.Names;
  status = status ? status : PutNames(exoid, EX_SIDE_SET, setNames);
  status = status ? status : PutNames(exoid, EX_NODE_SET, setNames);
  return status;
}

/// MaterialId as an element variable at time 0, for viewers that colour by variables.
int PutMaterialVariable(int exoid, const Blocks& blocks)
{
  std::vector<std::string> variableNames{ "MaterialId" };
  std::vector<char*> variablePointers{ &variableNames[0][0] };
  int status = ex_put_variable_param(exoid, EX_ELEM_BLOCK, 1);
  status =
    status ? status : ex_put_variable_names(exoid, EX_ELEM_BLOCK, 1, variablePointers.data());
  const double time = 0.0;
  status = status ? status : ex_put_time(exoid, 1, &time);
  for (const auto& [label, tets] : blocks)
  {
    const std::vector<double> values(tets.size(), static_cast<double>(label));
    status =
      status
        ? status
        : ex_put_var(
            exoid, 1, EX_ELEM_BLOCK, 1, label, static_cast<int64_t>(tets.size()), values.data());
  }
  return status;
}
} // namespace

bool WriteExodusMesh(const std::string& fileName,
  const TetMesh& mesh,
  const std::vector<long long>& labelValues,
  std::string& error)
{
  if (!CheckTaggableLabels(mesh, labelValues, error))
  {
    return false;
  }
  const MeshSurfaces surfaces = ExtractSurfaces(mesh, labelValues);
  const std::vector<int> tags = VolumeTags(mesh, labelValues);
  // The blocks in ascending label order, and each tet's 1-based Exodus element number.
  Blocks blocks;
  for (std::size_t t = 0; t < mesh.Tets.size(); ++t)
  {
    blocks[tags[mesh.Material.empty() ? 0 : mesh.Material[t]]].push_back(static_cast<int>(t));
  }
  std::vector<int> element(mesh.Tets.size());
  int next = 1;
  for (const auto& [label, tets] : blocks)
  {
    for (int t : tets)
    {
      element[t] = next++;
    }
  }
  ExodusFile file(fileName);
  const int exoid = file.Id;
  if (exoid < 0)
  {
    error = "cannot create " + fileName;
    return false;
  }
  const int numberOfSurfaces = static_cast<int>(surfaces.Names.size());
  int status = ex_put_init(exoid,
    "voxeltet mesh",
    3,
    static_cast<int64_t>(mesh.Points.size()),
    static_cast<int64_t>(mesh.Tets.size()),
    static_cast<int64_t>(blocks.size()),
    numberOfSurfaces,
    numberOfSurfaces);
  status = status ? status : PutCoordinates(exoid, mesh);
  status = status ? status : PutBlocks(exoid, mesh, blocks);
  status = status ? status : PutSurfaceSets(exoid, surfaces, element);
  status = status ? status : PutMaterialVariable(exoid, blocks);
  if (status != 0)
  {
    error = "error while writing " + fileName + " (Exodus status " + std::to_string(status) + ")";
    return false;
  }
  return true;
}
} // namespace voxeltet
