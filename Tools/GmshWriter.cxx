#include "GmshWriter.h"

#include "MeshSurfaces.h"

#include <fstream>
#include <limits>

namespace voxeltet
{
namespace
{
void WritePhysicalNames(std::ostream& out,
  const MeshSurfaces& surfaces,
  const std::vector<int>& tags,
  const std::vector<long long>& labelValues)
{
  out << "$PhysicalNames\n" << surfaces.Names.size() + tags.size() << "\n";
  for (std::size_t s = 0; s < surfaces.Names.size(); ++s)
  {
    out << "2 " << surfaces.Tags[s] << " \"" << surfaces.Names[s] << "\"\n";
  }
  for (std::size_t m = 0; m < tags.size(); ++m)
  {
    out << "3 " << tags[m] << " \"material_" << MaterialLabel(labelValues, static_cast<int>(m))
        << "\"\n";
  }
  out << "$EndPhysicalNames\n";
}

void WriteNodes(std::ostream& out, const TetMesh& mesh)
{
  out << "$Nodes\n" << mesh.Points.size() << "\n";
  out.precision(std::numeric_limits<double>::max_digits10);
  for (std::size_t i = 0; i < mesh.Points.size(); ++i)
  {
    const Vec3& p = mesh.Points[i];
    out << i + 1 << " " << p[0] << " " << p[1] << " " << p[2] << "\n";
  }
  out << "$EndNodes\n";
}

void WriteElements(std::ostream& out,
  const TetMesh& mesh,
  const MeshSurfaces& surfaces,
  const std::vector<int>& tags)
{
  out << "$Elements\n" << surfaces.Triangles.size() + mesh.Tets.size() << "\n";
  std::size_t id = 1;
  for (const SurfaceTriangle& tri : surfaces.Triangles)
  {
    const int tag = surfaces.Tags[tri.Surface - 1];
    out << id++ << " 2 2 " << tag << " " << tag;
    for (int v : tri.Vertices)
    {
      out << " " << v + 1;
    }
    out << "\n";
  }
  for (std::size_t t = 0; t < mesh.Tets.size(); ++t)
  {
    const int tag = tags[mesh.Material.empty() ? 0 : mesh.Material[t]];
    out << id++ << " 4 2 " << tag << " " << tag;
    for (int v : mesh.Tets[t])
    {
      out << " " << v + 1;
    }
    out << "\n";
  }
  out << "$EndElements\n";
}
} // namespace

bool WriteGmshMesh(const std::string& fileName,
  const TetMesh& mesh,
  const std::vector<long long>& labelValues,
  std::string& error)
{
  if (!CheckTaggableLabels(mesh, labelValues, error))
  {
    return false;
  }
  std::ofstream out(fileName);
  if (!out)
  {
    error = "cannot open " + fileName + " for writing";
    return false;
  }
  const MeshSurfaces surfaces = ExtractSurfaces(mesh, labelValues);
  const std::vector<int> tags = VolumeTags(mesh, labelValues);
  out << "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n";
  WritePhysicalNames(out, surfaces, tags, labelValues);
  WriteNodes(out, mesh);
  WriteElements(out, mesh, surfaces, tags);
  out.flush();
  if (!out)
  {
    error = "error while writing " + fileName;
    return false;
  }
  return true;
}
} // namespace voxeltet
