// voxeltet-peer-cgal: the CGAL 5.5 Mesh_3 peer of the benchmark. Meshes a labeled volume with
// Labeled_mesh_domain_3::create_labeled_image_mesh_domain, as CGAL's mesh_3D_image example
// does, with or without perturb/exude. Two modes:
//   --target-vertices N   searches the mesh size S (facet_size = cell_size = S) whose mesh has
//                         N vertices within 5 %, by a few deterministic trial runs, and prints
//                         "RESULT mesh_size S";
//   --mesh-size S         meshes once, writes --output (.vtu, MaterialId = labels) and prints
//                         the vertex and tet counts, the meshing time, the peak memory, then
//                         the quality summary and validity of the mesh.
// The driver runs the search, then the final run in a fresh process so that its time and peak
// memory are those of one meshing. CGAL Mesh_3 is GPL-3, as this project.
#include "BenchmarkIO.h"

#include "Common/SyntheticVolumes.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Image_3.h>
#include <CGAL/Labeled_mesh_domain_3.h>
#include <CGAL/Mesh_complex_3_in_triangulation_3.h>
#include <CGAL/Mesh_criteria_3.h>
#include <CGAL/Mesh_triangulation_3.h>
#include <CGAL/make_mesh_3.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <map>
#include <set>
#include <string>

namespace
{
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Domain = CGAL::Labeled_mesh_domain_3<K>;
using Tr = CGAL::Mesh_triangulation_3<Domain, CGAL::Default, CGAL::Sequential_tag>::type;
using C3t3 = CGAL::Mesh_complex_3_in_triangulation_3<Tr>;
using Criteria = CGAL::Mesh_criteria_3<Tr>;

struct Options
{
  std::string Volume = "sphere";
  int Size = 100;
  long TargetVertices = 0;
  double MeshSize = 0;
  bool Optimize = false;
  std::string Output;
};

bool ParseOptions(int argc, char* argv[], Options& o)
{
  for (int a = 1; a + 1 < argc; a += 2)
  {
    const std::string key = argv[a], value = argv[a + 1];
    if (key == "--volume")
      o.Volume = value;
    else if (key == "--size")
      o.Size = std::atoi(value.c_str());
    else if (key == "--target-vertices")
      o.TargetVertices = std::atol(value.c_str());
    else if (key == "--mesh-size")
      o.MeshSize = std::atof(value.c_str());
    else if (key == "--optimize")
      o.Optimize = value == "on";
    else if (key == "--output")
      o.Output = value;
    else
      return false;
  }
  return argc % 2 == 1 && (o.TargetVertices > 0) != (o.MeshSize > 0);
}

/// The labels as an 8-bit CGAL::Image_3 whose voxel (i,j,k) sits at Origin + (i,j,k) spacing.
CGAL::Image_3 ToImage(const voxeltet::LabelGrid& grid)
{
  const auto& g = grid.Geometry;
  _image* image = _createImage(g.Dims[0],
    g.Dims[1],
    g.Dims[2],
    1,
    g.Spacing[0],
    g.Spacing[1],
    g.Spacing[2],
    1,
    WK_FIXED,
    SGN_UNSIGNED);
  image->tx = static_cast<float>(g.Origin[0]);
  image->ty = static_cast<float>(g.Origin[1]);
  image->tz = static_cast<float>(g.Origin[2]);
  const auto raw = voxeltet::RawLabels(grid);
  auto* data = static_cast<unsigned char*>(image->data);
  for (std::size_t p = 0; p < raw.size(); ++p)
  {
    data[p] = static_cast<unsigned char>(raw[p]);
  }
  return CGAL::Image_3(image);
}

/// Mesh_3 with the criteria of CGAL's image example scaled by S; the facet distance S/4 stays
/// at about a voxel or more, so the mesher does not chase the voxel staircase.
C3t3 Mesh(const Domain& domain, double S, bool optimize)
{
  namespace params = CGAL::parameters;
  const Criteria criteria(params::facet_angle = 30,
    params::facet_size = S,
    params::facet_distance = S / 4,
    params::cell_radius_edge_ratio = 3,
    params::cell_size = S);
  if (optimize)
  {
    return CGAL::make_mesh_3<C3t3>(domain, criteria, params::perturb(), params::exude());
  }
  return CGAL::make_mesh_3<C3t3>(domain, criteria, params::no_perturb(), params::no_exude());
}

/// The cells of the complex as a TetMesh: used vertices only, subdomain index = label.
voxeltet::TetMesh ToTetMesh(const C3t3& c3t3, const voxeltet::LabelGrid& grid)
{
  voxeltet::TetMesh mesh;
  std::map<Tr::Vertex_handle, int> index;
  for (auto c = c3t3.cells_in_complex_begin(); c != c3t3.cells_in_complex_end(); ++c)
  {
    std::array<int, 4> tet;
    for (int k = 0; k < 4; ++k)
    {
      const auto v = c->vertex(k);
      auto it = index.find(v);
      if (it == index.end())
      {
        const auto& p = v->point().point();
        it = index.emplace(v, static_cast<int>(mesh.Points.size())).first;
        mesh.Points.push_back({ p.x(), p.y(), p.z() });
      }
      tet[k] = it->second;
    }
    mesh.Tets.push_back(tet); // CGAL cells are positively oriented
    const auto label = static_cast<long long>(c3t3.subdomain_index(c));
    const auto m = std::lower_bound(grid.LabelValues.begin(), grid.LabelValues.end(), label);
    mesh.Material.push_back(static_cast<std::int32_t>(m - grid.LabelValues.begin()));
  }
  return mesh;
}

std::size_t CountVertices(const C3t3& c3t3)
{
  std::set<Tr::Vertex_handle> used;
  for (auto c = c3t3.cells_in_complex_begin(); c != c3t3.cells_in_complex_end(); ++c)
    for (int k = 0; k < 4; ++k)
    {
      used.insert(c->vertex(k));
    }
  return used.size();
}

/// Secant search on log(count) = a - alpha log(S), starting from a uniform-density guess.
double SearchMeshSize(const Domain& domain, const voxeltet::LabelGrid& grid, long target)
{
  const double volume =
    static_cast<double>(grid.NumberOfDomainVoxels()) * grid.Geometry.VoxelVolume();
  double S = std::cbrt(std::sqrt(2.0) * volume / static_cast<double>(target)) * 1.5;
  double alpha = 3.0, previousS = 0, previousCount = 0, best = S, bestError = 1e300;
  for (int trial = 0; trial < 10; ++trial)
  {
    const double count = static_cast<double>(CountVertices(Mesh(domain, S, false)));
    voxeltet::PrintResult("trial", std::to_string(S) + " " + std::to_string(count));
    const double error = std::abs(count - target) / target;
    if (error < bestError)
    {
      bestError = error;
      best = S;
    }
    if (error <= 0.05)
    {
      break;
    }
    if (previousS > 0 && std::abs(std::log(S / previousS)) > 1e-6)
    {
      alpha = std::clamp(-std::log(count / previousCount) / std::log(S / previousS), 1.5, 4.0);
    }
    previousS = S;
    previousCount = count;
    S *= std::pow(count / target, 1.0 / alpha);
  }
  return best;
}
} // namespace

int main(int argc, char* argv[])
{
  Options o;
  const bool parsed = ParseOptions(argc, argv, o);
  voxeltet::LabelGrid grid;
  if (const int code = voxeltet::StartProgram("voxeltet-peer-cgal",
        parsed,
        "--volume NAME|FILE.vti --size N "
        "(--target-vertices N | --mesh-size S --output FILE.vtu) [--optimize on|off]",
        o.Volume,
        o.Size,
        grid))
  {
    return code;
  }
  std::string error;
  const CGAL::Image_3 image = ToImage(grid);
  CGAL::Random random(0);
  const Domain domain = Domain::create_labeled_image_mesh_domain(
    image, CGAL::parameters::p_rng = &random, CGAL::parameters::relative_error_bound = 1e-6);
  if (o.TargetVertices > 0)
  {
    voxeltet::PrintResult("mesh_size", SearchMeshSize(domain, grid, o.TargetVertices));
    return 0;
  }
  const double start = voxeltet::Now();
  const C3t3 c3t3 = Mesh(domain, o.MeshSize, o.Optimize);
  const double seconds = voxeltet::Now() - start;
  const voxeltet::TetMesh mesh = ToTetMesh(c3t3, grid);
  voxeltet::PrintResult("time_mesh", seconds);
  voxeltet::PrintResult("vertices", static_cast<double>(mesh.Points.size()));
  voxeltet::PrintResult("tets", static_cast<double>(mesh.Tets.size()));
  voxeltet::PrintResult("peak_kib", static_cast<double>(voxeltet::PeakMemoryKiB()));
  voxeltet::PrintMeshSummary(mesh);
  if (!o.Output.empty() && !voxeltet::WriteTetMesh(o.Output, mesh, grid.LabelValues, error))
  {
    std::cerr << "voxeltet-peer-cgal: " << error << "\n";
    return 1;
  }
  return 0;
}
