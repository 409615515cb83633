#include "MeshSurfaces.h"

#include <algorithm>
#include <limits>
#include <map>
#include <utility>

namespace voxeltet
{
namespace
{
struct FaceRecord
{
  std::array<int, 3> Key; // sorted vertex ids: equal for the two sides of a face
  int Tet;
  int Face;
};

std::vector<FaceRecord> CollectFaces(const TetMesh& mesh)
{
  std::vector<FaceRecord> faces;
  faces.reserve(4 * mesh.Tets.size());
  for (std::size_t t = 0; t < mesh.Tets.size(); ++t)
  {
    for (int f = 0; f < 4; ++f)
    {
      std::array<int, 3> key;
      for (int v = 0; v < 3; ++v)
      {
        key[v] = mesh.Tets[t][TetFaces[f][v]];
      }
      std::sort(key.begin(), key.end());
      faces.push_back({ key, static_cast<int>(t), f });
    }
  }
  std::sort(faces.begin(),
    faces.end(),
    [](const FaceRecord& a, const FaceRecord& b)
    { return a.Key != b.Key ? a.Key < b.Key : a.Tet < b.Tet; });
  return faces;
}

std::array<int, 3> OrientedFace(const TetMesh& mesh, const FaceRecord& r)
{
  const auto& tet = mesh.Tets[r.Tet];
  return { tet[TetFaces[r.Face][0]], tet[TetFaces[r.Face][1]], tet[TetFaces[r.Face][2]] };
}

int MaterialOf(const TetMesh& mesh, int tet)
{
  return mesh.Material.empty() ? 0 : mesh.Material[tet];
}
} // namespace

long long MaterialLabel(const std::vector<long long>& labelValues, int m)
{
  return m >= 0 && m < static_cast<int>(labelValues.size()) ? labelValues[m] : m;
}

std::vector<int> VolumeTags(const TetMesh& mesh, const std::vector<long long>& labelValues)
{
  int numberOfMaterials = static_cast<int>(labelValues.size());
  for (std::size_t t = 0; t < mesh.Tets.size(); ++t)
  {
    numberOfMaterials = std::max(numberOfMaterials, MaterialOf(mesh, static_cast<int>(t)) + 1);
  }
  bool labelsAreTags = static_cast<int>(labelValues.size()) == numberOfMaterials;
  for (long long v : labelValues)
  {
    labelsAreTags = labelsAreTags && v >= 1 && v <= std::numeric_limits<int>::max();
  }
  std::vector<int> tags(numberOfMaterials);
  for (int m = 0; m < numberOfMaterials; ++m)
  {
    tags[m] = labelsAreTags ? static_cast<int>(labelValues[m]) : m + 1;
  }
  return tags;
}

MeshSurfaces ExtractSurfaces(const TetMesh& mesh, const std::vector<long long>& labelValues)
{
  // Key of a surface: (first material, second material or INT_MAX for the outside).
  using SurfaceKey = std::pair<int, int>;
  constexpr int outside = std::numeric_limits<int>::max();
  std::vector<std::pair<SurfaceKey, std::array<int, 3>>> found;
  const auto faces = CollectFaces(mesh);
  for (std::size_t i = 0; i < faces.size();)
  {
    std::size_t j = i + 1;
    while (j < faces.size() && faces[j].Key == faces[i].Key)
    {
      ++j;
    }
    if (j - i == 1)
    {
      found.push_back(
        { { MaterialOf(mesh, faces[i].Tet), outside }, OrientedFace(mesh, faces[i]) });
    }
    else if (j - i == 2)
    {
      const int a = MaterialOf(mesh, faces[i].Tet), b = MaterialOf(mesh, faces[i + 1].Tet);
      if (a != b)
      {
        // Oriented outward from the smaller material: take that tet's own (outward) face.
        const FaceRecord& from = a < b ? faces[i] : faces[i + 1];
        found.push_back({ { std::min(a, b), std::max(a, b) }, OrientedFace(mesh, from) });
      }
    }
    i = j;
  }
  std::sort(found.begin(), found.end());
  MeshSurfaces surfaces;
  std::map<SurfaceKey, int> index;
  for (const auto& [key, triangle] : found)
  {
    auto it = index.find(key);
    if (it == index.end())
    {
      const std::string a = std::to_string(MaterialLabel(labelValues, key.first));
      surfaces.Names.push_back(
        key.second == outside
          ? "boundary_" + a
          : "interface_" + a + "_" + std::to_string(MaterialLabel(labelValues, key.second)));
      it = index.emplace(key, static_cast<int>(surfaces.Names.size())).first;
    }
    surfaces.Triangles.push_back({ triangle, it->second });
  }
  return surfaces;
}
} // namespace voxeltet
