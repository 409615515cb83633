#include "SampleMeshes.h"

#include "Clustering/DiscreteCVD.h"
#include "Common/MeshValidity.h"
#include "Common/TetQuality.h"
#include "Common/Vec3.h"
#include "Density/MedialAxisDensity.h"
#include "Flips/TetTopology.h"

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <algorithm>
#include <random>

namespace voxeltet
{
namespace
{
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Triangulation_vertex_base_with_info_3<int, Kernel>;
using Tds = CGAL::Triangulation_data_structure_3<VertexBase>;
using Delaunay = CGAL::Delaunay_triangulation_3<Kernel, Tds>;

/// Centroid labelling can pinch a material at a vertex; such vertices get all their tets in
/// material 0 until every material region is a 2-manifold (material 0 only grows: it ends).
void RepairPinches(TetMesh& mesh)
{
  for (bool changed = true; changed;)
  {
    changed = false;
    const TetTopology topo(mesh);
    for (int v = 0; v < topo.NumberOfPoints(); ++v)
    {
      if (!topo.MaterialsManifoldAt(v))
      {
        for (int t : topo.VertexTets(v))
        {
          changed = changed || mesh.Material[t] != 0;
          mesh.Material[t] = 0;
        }
      }
    }
  }
}

/// The Delaunay tets of the points, materials from the centroid.
template<typename MaterialOf>
TetMesh DelaunayMesh(const std::vector<Vec3>& points, MaterialOf materialOf)
{
  std::vector<std::pair<Kernel::Point_3, int>> input;
  for (std::size_t i = 0; i < points.size(); ++i)
  {
    input.push_back({ { points[i][0], points[i][1], points[i][2] }, static_cast<int>(i) });
  }
  Delaunay dt(input.begin(), input.end());
  TetMesh mesh;
  mesh.Points = points;
  for (auto c = dt.finite_cells_begin(); c != dt.finite_cells_end(); ++c)
  {
    std::array<int, 4> t;
    Vec3 centroid{ 0, 0, 0 };
    for (int i = 0; i < 4; ++i)
    {
      t[i] = c->vertex(i)->info();
      for (int k = 0; k < 3; ++k)
      {
        centroid[k] += 0.25 * points[t[i]][k];
      }
    }
    mesh.Tets.push_back(t); // CGAL cells are positively oriented
    mesh.Material.push_back(materialOf(centroid));
  }
  RepairPinches(mesh);
  return mesh;
}
} // namespace

TetMesh MakeKuhnGrid(int n, double perturbation, std::uint32_t seed)
{
  n = std::max(2, n + n % 2);
  const double h = 2.0 / n;
  TetMesh mesh;
  auto id = [n](int i, int j, int k) { return (k * (n + 1) + j) * (n + 1) + i; };
  for (int k = 0; k <= n; ++k)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i)
        mesh.Points.push_back({ -1 + 2.0 * i / n, -1 + 2.0 * j / n, -1 + 2.0 * k / n });
  const int axes[6][3] = {
    { 0, 1, 2 }, { 0, 2, 1 }, { 1, 0, 2 }, { 1, 2, 0 }, { 2, 0, 1 }, { 2, 1, 0 }
  };
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        for (const auto& a : axes)
        {
          // Kuhn path from corner (i,j,k) to the opposite corner along the axes in order a.
          std::array<int, 3> c{ i, j, k };
          std::array<int, 4> t;
          t[0] = id(c[0], c[1], c[2]);
          for (int s = 0; s < 3; ++s)
          {
            ++c[a[s]];
            t[s + 1] = id(c[0], c[1], c[2]);
          }
          const auto& p = mesh.Points;
          if (SignedVolume(p[t[0]], p[t[1]], p[t[2]], p[t[3]]) < 0)
          {
            std::swap(t[2], t[3]);
          }
          mesh.Tets.push_back(t);
          mesh.Material.push_back(i < n / 2 ? 0 : 1);
        }
  std::vector<std::vector<int>> incident(mesh.Points.size());
  for (std::size_t t = 0; t < mesh.Tets.size(); ++t)
    for (int v : mesh.Tets[t])
      incident[v].push_back(static_cast<int>(t));
  std::mt19937 engine(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (std::size_t v = 0; v < mesh.Points.size(); ++v)
  {
    Vec3 p = mesh.Points[v];
    for (int k = 0; k < 3; ++k)
    {
      const double r = unit(engine);
      // Coordinates on a cube face or the interface x = 0 stay: the planes remain exact.
      const bool onPlane = std::abs(std::abs(p[k]) - 1) < 1e-12 || (k == 0 && p[0] == 0.0);
      p[k] = onPlane ? p[k] : p[k] + perturbation * h * r;
    }
    const Vec3 old = mesh.Points[v];
    mesh.Points[v] = p;
    for (int t : incident[v])
    {
      const auto& q = mesh.Tets[t];
      if (ExactOrientation(
            mesh.Points[q[0]], mesh.Points[q[1]], mesh.Points[q[2]], mesh.Points[q[3]]) <= 0)
      {
        mesh.Points[v] = old; // keep the mesh valid
        break;
      }
    }
  }
  return mesh;
}

TetMesh MakeDelaunayBall(int n, std::uint32_t seed)
{
  std::mt19937 engine(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<Vec3> points;
  while (static_cast<int>(points.size()) < n)
  {
    const Vec3 p{ unit(engine), unit(engine), unit(engine) };
    if (p[0] * p[0] + p[1] * p[1] + p[2] * p[2] <= 1.0)
    {
      points.push_back(p);
    }
  }
  return DelaunayMesh(
    points, [](const Vec3& c) { return c[0] * c[0] + c[1] * c[1] + c[2] * c[2] < 0.25 ? 1 : 0; });
}

TetMesh MakeDelaunayCube(int n, std::uint32_t seed)
{
  std::mt19937 engine(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<Vec3> points;
  for (int c = 0; c < 8; ++c)
  {
    points.push_back({ c & 1 ? 1.0 : -1.0, c & 2 ? 1.0 : -1.0, c & 4 ? 1.0 : -1.0 });
  }
  const int perFace = std::max(4, n / 10);
  for (int face = 0; face < 6; ++face)
  {
    for (int i = 0; i < perFace; ++i)
    {
      Vec3 p{ unit(engine), unit(engine), unit(engine) };
      p[face / 2] = face % 2 ? 1.0 : -1.0;
      points.push_back(p);
    }
  }
  while (static_cast<int>(points.size()) < n + 8 + 6 * perFace)
  {
    points.push_back({ unit(engine), unit(engine), unit(engine) });
  }
  return DelaunayMesh(points, [](const Vec3& c) { return c[0] > 0.1 ? 1 : 0; });
}

LabelGrid MakeCentredGrid(const std::array<int, 3>& dims,
  const std::function<long long(double, double, double)>& label)
{
  LabelGrid grid;
  grid.Geometry.Dims = dims;
  grid.Geometry.Spacing = { 1, 1, 1 };
  for (int a = 0; a < 3; ++a)
  {
    grid.Geometry.Origin[a] = -0.5 * (dims[a] - 1);
  }
  std::vector<long long> raw(grid.Geometry.NumberOfVoxels());
  for (int k = 0; k < dims[2]; ++k)
    for (int j = 0; j < dims[1]; ++j)
      for (int i = 0; i < dims[0]; ++i)
      {
        const Vec3& o = grid.Geometry.Origin;
        raw[grid.Geometry.Index(i, j, k)] = label(o[0] + i, o[1] + j, o[2] + k);
      }
  grid.SetFromLabels(raw.data(), 0);
  return grid;
}

LabelGrid MakeTaperedRod(const std::array<int, 3>& dims,
  const Vec3& root,
  const Vec3& axis,
  double length,
  double rootRadius,
  double endRadius,
  double ballRadius)
{
  LabelGrid grid;
  grid.Geometry.Dims = dims;
  const GridGeometry& g = grid.Geometry;
  std::vector<int> raw(g.NumberOfVoxels(), 0);
  for (int k = 0; k < dims[2]; ++k)
    for (int j = 0; j < dims[1]; ++j)
      for (int i = 0; i < dims[0]; ++i)
      {
        const Vec3 p{ double(i), double(j), double(k) };
        const double t = std::clamp(Dot(Sub(p, root), axis), 0.0, length);
        const double r = rootRadius + (endRadius - rootRadius) * t / length;
        raw[g.Index(i, j, k)] =
          Distance(p, Axpy(t, axis, root)) <= r || Distance(p, root) <= ballRadius ? 1 : 0;
      }
  grid.SetFromLabels(raw.data(), 0);
  return grid;
}

DualResult MakeDualMesh(const LabelGrid& grid, int n)
{
  Progress progress;
  MedialAxisDensityParameters dp;
  dp.NumberOfVertices = n;
  dp.NumberOfThreads = 1;
  const MedialAxisDensityResult density = MedialAxisDensity(dp).Run(grid, {}, progress);
  ClusteringParameters cp;
  cp.NumberOfClusters = n;
  cp.NumberOfThreads = 1;
  const ClusteringResult clusters = DiscreteCVD(cp).Run(grid, density.Density, progress);
  DualParameters up;
  up.NumberOfThreads = 1;
  return DualTetrahedralizer(up).Run(grid, clusters.ClusterId, clusters.Sites, progress);
}

FlipOptimizerResult OptimiseDual(const DualResult& dual,
  const LabelGrid& grid,
  const FlipOptimizerParameters& p)
{
  std::vector<std::uint8_t> classes;
  for (VertexClass v : dual.VertexClasses)
  {
    classes.push_back(static_cast<std::uint8_t>(v));
  }
  Progress progress;
  return FlipOptimizer(p).Run(dual.Mesh, &classes, &grid, progress);
}
} // namespace voxeltet
