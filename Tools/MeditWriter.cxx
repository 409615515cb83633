#include "MeditWriter.h"

#include "MeshSurfaces.h"

#include <fstream>
#include <limits>

namespace voxeltet
{
namespace
{
void WriteReferenceComments(std::ostream& out,
  const MeshSurfaces& surfaces,
  const std::vector<int>& tags,
  const std::vector<long long>& labelValues)
{
  out << "# Written by voxeltet. Tetrahedra references:\n";
  for (std::size_t m = 0; m < tags.size(); ++m)
  {
    out << "#   " << tags[m] << " material_" << MaterialLabel(labelValues, static_cast<int>(m))
        << "\n";
  }
  out << "# Triangles references:\n";
  for (std::size_t s = 0; s < surfaces.Names.size(); ++s)
  {
    out << "#   " << surfaces.Tags[s] << " " << surfaces.Names[s] << "\n";
  }
}

void WriteVertices(std::ostream& out, const TetMesh& mesh)
{
  out << "Vertices\n" << mesh.Points.size() << "\n";
  out.precision(std::numeric_limits<double>::max_digits10);
  for (const Vec3& p : mesh.Points)
  {
    out << p[0] << " " << p[1] << " " << p[2] << " 0\n";
  }
}

void WriteTriangles(std::ostream& out, const MeshSurfaces& surfaces)
{
  out << "Triangles\n" << surfaces.Triangles.size() << "\n";
  for (const SurfaceTriangle& tri : surfaces.Triangles)
  {
    out << tri.Vertices[0] + 1 << " " << tri.Vertices[1] + 1 << " " << tri.Vertices[2] + 1 << " "
        << surfaces.Tags[tri.Surface - 1] << "\n";
  }
}

void WriteTetrahedra(std::ostream& out, const TetMesh& mesh, const std::vector<int>& tags)
{
  out << "Tetrahedra\n" << mesh.Tets.size() << "\n";
  for (std::size_t t = 0; t < mesh.Tets.size(); ++t)
  {
    const auto& tet = mesh.Tets[t];
    out << tet[0] + 1 << " " << tet[1] + 1 << " " << tet[2] + 1 << " " << tet[3] + 1 << " "
        << tags[mesh.Material.empty() ? 0 : mesh.Material[t]] << "\n";
  }
}
} // namespace

bool WriteMeditMesh(const std::string& fileName,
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
  out << "MeshVersionFormatted 2\n";
  WriteReferenceComments(out, surfaces, tags, labelValues);
  out << "Dimension 3\n";
  WriteVertices(out, mesh);
  WriteTriangles(out, surfaces);
  WriteTetrahedra(out, mesh, tags);
  out << "End\n";
  out.flush();
  if (!out)
  {
    error = "error while writing " + fileName;
    return false;
  }
  return true;
}
} // namespace voxeltet
