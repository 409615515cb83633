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

int NumberOfMaterials(const TetMesh& mesh, const std::vector<long long>& labelValues)
{
  int count = static_cast<int>(labelValues.size());
  for (std::size_t t = 0; t < mesh.Tets.size(); ++t)
  {
    count = std::max(count, MaterialOf(mesh, static_cast<int>(t)) + 1);
  }
  return count;
}
} // namespace

long long MaterialLabel(const std::vector<long long>& labelValues, int m)
{
  return m >= 0 && m < static_cast<int>(labelValues.size()) ? labelValues[m] : m;
}

bool CheckTaggableLabels(const TetMesh& mesh,
  const std::vector<long long>& labelValues,
  std::string& error)
{
  std::vector<bool> used(NumberOfMaterials(mesh, labelValues), false);
  for (std::size_t t = 0; t < mesh.Tets.size(); ++t)
  {
    used[MaterialOf(mesh, static_cast<int>(t))] = true;
  }
  for (std::size_t m = 0; m < used.size(); ++m)
  {
    const long long label = MaterialLabel(labelValues, static_cast<int>(m));
    if (used[m] && (label < 1 || label > MaximumTaggedLabel))
    {
      error = "label " + std::to_string(label) + " is outside 1.." +
              std::to_string(MaximumTaggedLabel) + ": the facet tags (boundary L, interface " +
              std::to_string(InterfaceTagBase) +
              " * A + B) need labels in that range; relabel the image";
      return false;
    }
  }
  return true;
}

std::vector<int> VolumeTags(const TetMesh& mesh, const std::vector<long long>& labelValues)
{
  std::vector<int> tags(NumberOfMaterials(mesh, labelValues));
  for (std::size_t m = 0; m < tags.size(); ++m)
  {
    tags[m] = static_cast<int>(MaterialLabel(labelValues, static_cast<int>(m)));
  }
  return tags;
}

MeshSurfaces ExtractSurfaces(const TetMesh& mesh, const std::vector<long long>& labelValues)
{
  // Key of a surface: (first label, second label or LLONG_MAX for the outside).
  using SurfaceKey = std::pair<long long, long long>;
  constexpr long long outside = std::numeric_limits<long long>::max();
  struct Found
  {
    SurfaceKey Key;
    std::array<int, 3> Vertices;
    int Tet, Face;
    bool operator<(const Found& o) const
    {
      return Key != o.Key ? Key < o.Key : Vertices < o.Vertices;
    }
  };
  std::vector<Found> found;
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
      const long long a = MaterialLabel(labelValues, MaterialOf(mesh, faces[i].Tet));
      found.push_back(
        { { a, outside }, OrientedFace(mesh, faces[i]), faces[i].Tet, faces[i].Face });
    }
    else if (j - i == 2)
    {
      const long long a = MaterialLabel(labelValues, MaterialOf(mesh, faces[i].Tet));
      const long long b = MaterialLabel(labelValues, MaterialOf(mesh, faces[i + 1].Tet));
      if (a != b)
      {
        // Oriented outward from the smaller label: take that tet's own (outward) face.
        const FaceRecord& from = a < b ? faces[i] : faces[i + 1];
        found.push_back(
          { { std::min(a, b), std::max(a, b) }, OrientedFace(mesh, from), from.Tet, from.Face });
      }
    }
    i = j;
  }
  std::sort(found.begin(), found.end());
  MeshSurfaces surfaces;
  std::map<SurfaceKey, int> index;
  for (const Found& f : found)
  {
    auto it = index.find(f.Key);
    if (it == index.end())
    {
      const std::string a = std::to_string(f.Key.first);
      if (f.Key.second == outside)
      {
        surfaces.Names.push_back("boundary_" + a);
        surfaces.Tags.push_back(BoundaryTag(f.Key.first));
      }
      else
      {
        surfaces.Names.push_back("interface_" + a + "_" + std::to_string(f.Key.second));
        surfaces.Tags.push_back(InterfaceTag(f.Key.first, f.Key.second));
      }
      it = index.emplace(f.Key, static_cast<int>(surfaces.Names.size())).first;
    }
    surfaces.Triangles.push_back({ f.Vertices, it->second, f.Tet, f.Face });
  }
  return surfaces;
}
} // namespace voxeltet
