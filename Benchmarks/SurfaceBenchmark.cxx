// voxeltet-bench-surface: the sub-voxel surface benchmark of issue 13, side by side in one run.
// Sphere, torus and ellipsoid at 100^3 (exact surfaces known): VoxelTet with the surface fit,
// VoxelTet without it (FitSurface off: the voxel-face surface) and CGAL Mesh_3 (the peer
// voxeltet-peer-cgal, perturb + exude, at VoxelTet's vertex count). Measures: two-sided
// Hausdorff distance, RMS and mean signed distance of the boundary to the exact surface,
// volume error against the exact volume, the minimal dihedral angle and, on the sphere, the P1
// Poisson L2 error (FemPoisson.h), with u = 0 and with the exact u on the boundary vertices
// (the interior elements alone). The voxelised closed meshes are the "armadillo" and
// "bunny" shapes of ClosedSurfaces.h, 200 voxels long, at the vertex counts (11065,
// 20598), their reference surface written to OUT/NAME-reference.vtp (the meshes to OUT/NAME-*.vtu);
// their Hausdorff and RMS are also given in % of the bounding-box diagonal. Usage:
// voxeltet-bench-surface [OUT [N [SHAPE,SHAPE,... [VERTICES [SEED [voxeltet]]]]]] (default
// bench-surface 100 sphere,torus,ellipsoid; N is the analytic shapes' resolution; "tail", the
// synthetic ball with a thin rod whose tip is exact, at N 2000; VERTICES and SEED override the
// vertex count and the clustering's seed). Each row ends with the worst point (where the
// Hausdorff distance is attained) and the boundary vertices within 4 voxels of it. Not part of
// ctest.
#include "BenchmarkIO.h"
#include "ClosedSurfaces.h"
#include "FemPoisson.h"
#include "MeshMeasures.h"
#include "SurfaceAccuracy.h"

#include "Clustering/DiscreteCVD.h"
#include "Common/SyntheticVolumes.h"
#include "Common/TetQuality.h"
#include "Common/Vec3.h"
#include "Density/MedialAxisDensity.h"
#include "Dual/DualTetrahedralizer.h"
#include "Flips/FlipOptimizer.h"

#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkXMLImageDataWriter.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

namespace
{
using namespace voxeltet;

/// The ellipsoid of semi-axes (100, 70, 50) mm in the synthetic volumes' 220 mm cube.
LabelGrid Ellipsoid(int n)
{
  LabelGrid grid;
  const double s = 220.0 / n;
  grid.Geometry.Dims = { n, n, n };
  grid.Geometry.Spacing = { s, s, s };
  for (int a = 0; a < 3; ++a)
    grid.Geometry.Origin[a] = -0.5 * (n - 1) * s;
  std::vector<int> raw(grid.Geometry.NumberOfVoxels());
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
      {
        const Vec3 w = grid.Geometry.ToWorld(grid.Geometry.Centre(i, j, k));
        const double e = w[0] * w[0] / 1e4 + w[1] * w[1] / 4900.0 + w[2] * w[2] / 2500.0;
        raw[grid.Geometry.Index(i, j, k)] = e <= 1.0 ? 1 : 0;
      }
  grid.SetFromLabels(raw.data(), 0);
  return grid;
}

TetMesh RunVoxelTet(const LabelGrid& grid, int n, std::uint32_t seed, bool fit, double& seconds)
{
  const double start = Now();
  Progress progress;
  MedialAxisDensityParameters dp;
  dp.NumberOfVertices = n;
  const auto density = MedialAxisDensity(dp).Run(grid, {}, progress);
  ClusteringParameters cp;
  cp.NumberOfClusters = n;
  cp.Seed = seed;
  const auto clusters = DiscreteCVD(cp).Run(grid, density.Density, progress);
  const auto dual =
    DualTetrahedralizer(DualParameters{}).Run(grid, clusters.ClusterId, clusters.Sites, progress);
  std::vector<std::uint8_t> classes;
  for (auto v : dual.VertexClasses)
    classes.push_back(static_cast<std::uint8_t>(v));
  FlipOptimizerParameters fp;
  fp.FitSurface = fit;
  const auto optimized = FlipOptimizer(fp).Run(dual.Mesh, &classes, &grid, progress);
  seconds = Now() - start;
  return optimized.Mesh;
}

/// The value of "RESULT key value" in a log file, 0 if absent.
double ResultIn(const std::string& log, const std::string& key)
{
  std::ifstream in(log);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("RESULT " + key + " ", 0) == 0)
      return std::atof(line.substr(8 + key.size()).c_str());
  return 0;
}

/// CGAL Mesh_3 (perturb + exude) at about `vertices` vertices through the peer; false when it
/// is not available.
bool RunCgal(const std::string& tools,
  const std::string& out,
  const std::string& name,
  const LabelGrid& grid,
  int vertices,
  TetMesh& mesh,
  double& seconds)
{
  const std::string vti = out + "/" + name + ".vti", vtu = out + "/" + name + "-cgal.vtu";
  vtkNew<vtkImageData> image;
  ToLabelImage(grid, image);
  vtkNew<vtkXMLImageDataWriter> writer;
  writer->SetInputData(image);
  writer->SetFileName(vti.c_str());
  writer->Write();
  const std::string peer = tools + "/voxeltet-peer-cgal --volume " + vti + " --size " +
                           std::to_string(grid.Geometry.Dims[0]);
  const std::string searchLog = out + "/" + name + "-cgal-search.log";
  if (std::system(
        (peer + " --target-vertices " + std::to_string(vertices) + " > " + searchLog + " 2>&1")
          .c_str()) != 0)
    return false;
  char size[64];
  std::snprintf(size, sizeof(size), "%.9g", ResultIn(searchLog, "mesh_size"));
  const std::string log = out + "/" + name + "-cgal.log";
  if (std::system(
        (peer + " --mesh-size " + size + " --optimize on --output " + vtu + " > " + log + " 2>&1")
          .c_str()) != 0)
    return false;
  seconds = ResultIn(log, "time_mesh");
  std::vector<long long> labels;
  std::string error;
  return ReadTetMesh(vtu, mesh, labels, error);
}

/// The bounding-box diagonal of the reference samples.
double Diagonal(const std::vector<Vec3>& samples)
{
  Vec3 lo = samples.front(), hi = samples.front();
  for (const Vec3& p : samples)
    for (int a = 0; a < 3; ++a)
    {
      lo[a] = std::min(lo[a], p[a]);
      hi[a] = std::max(hi[a], p[a]);
    }
  return std::hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
}

void Row(const std::string& shape,
  const std::string& mesher,
  const TetMesh& mesh,
  const ExactShape& exact,
  double voxel,
  double seconds,
  bool fem)
{
  const SurfaceAccuracy a = MeasureSurfaceAccuracy(mesh, exact, 0.25 * voxel);
  // The boundary vertices within 4 voxels of the worst point: how finely the mesh samples
  // the surface where it is farthest from it.
  std::vector<char> onBoundary(mesh.Points.size(), 0);
  for (const auto& f : DomainBoundaryFaces(mesh))
    for (const int v : f)
      onBoundary[v] = 1;
  int near = 0;
  for (std::size_t v = 0; v < mesh.Points.size(); ++v)
    near += onBoundary[v] && Distance(mesh.Points[v], a.Worst) <= 4 * voxel;
  const QualitySummary q = SummarizeQuality(mesh);
  const double diagonal = 0.01 * Diagonal(exact.Samples); // 1 % of it
  std::string l2[2] = { "-", "-" }; // u = 0 on the boundary; the exact u there
  for (int exactValues = 0; exactValues < 2 && fem; ++exactValues)
  {
    PoissonParameters parameters;
    parameters.ExactBoundaryValues = exactValues != 0;
    const PoissonResult p = SolvePoisson(mesh, parameters);
    char text[32];
    std::snprintf(text, sizeof(text), "%.3e", p.RelativeL2Error);
    l2[exactValues] = p.Converged ? text : "not converged";
  }
  std::printf(
    "| %s | %s | %zu | %.3f (%.2f; %.3f %%) | %.3f (%.3f; %.4f %%) | %+.3f | %+.3f | %.2f | %s | %s"
    " | (%.1f, %.1f, %.1f) %s, %d | %.1f |\n",
    shape.c_str(),
    mesher.c_str(),
    mesh.Points.size(),
    a.Hausdorff,
    a.Hausdorff / voxel,
    a.Hausdorff / diagonal,
    a.Rms,
    a.Rms / voxel,
    a.Rms / diagonal,
    a.MeanSigned / voxel,
    a.VolumeErrorPercent,
    q.Q1.Min,
    l2[0].c_str(),
    l2[1].c_str(),
    a.Worst[0],
    a.Worst[1],
    a.Worst[2],
    a.WorstOnMesh ? "mesh" : "surface",
    near,
    seconds);
  std::fflush(stdout);
}
/// The usage message: on stdout for --help (exit 0), else on stderr (exit 2).
int Usage(bool help)
{
  std::fprintf(help ? stdout : stderr,
    "usage: voxeltet-bench-surface [OUT [N [SHAPES [VERTICES [SEED [voxeltet]]]]]]\n"
    "  OUT: output folder (default bench-surface); N: the analytic shapes' resolution, at\n"
    "  least 8 (default 100); shapes: sphere, torus, ellipsoid, tail, armadillo, bunny\n"
    "  (default sphere,torus,ellipsoid); VERTICES: the vertex count (0, the default: each\n"
    "  shape's own); SEED: the clustering's seed (default 0); voxeltet: VoxelTet with the fit\n"
    "  only (no fit-off run, no CGAL)\n");
  return help ? 0 : 2;
}

bool MakeFolder(const std::string& out)
{
  std::error_code created;
  std::filesystem::create_directories(out, created);
  if (created)
  {
    std::fprintf(stderr,
      "voxeltet-bench-surface: cannot create %s: %s\n",
      out.c_str(),
      created.message().c_str());
  }
  return !created;
}
} // namespace

int main(int argc, char* argv[])
{
  const std::string self = argv[0];
  const std::string tools =
    self.find('/') == std::string::npos ? "." : self.substr(0, self.rfind('/'));
  const std::string out = argc > 1 ? argv[1] : "bench-surface";
  const int n = argc > 2 ? std::atoi(argv[2]) : 100;
  const std::string cases = argc > 3 ? argv[3] : "sphere,torus,ellipsoid";
  const int count = argc > 4 ? std::atoi(argv[4]) : 0;
  const std::uint32_t seed = argc > 5 ? static_cast<std::uint32_t>(std::atoll(argv[5])) : 0;
  const bool only = argc > 6 && std::string(argv[6]) == "voxeltet";
  if (argc > 7 || (argc > 6 && !only) || out.empty() || out[0] == '-' || n < 8 || count < 0)
  {
    return Usage(argc > 1 && (out == "-h" || out == "--help"));
  }
  if (!MakeFolder(out))
    return 1;
  std::printf("| shape | mesher | vertices | Hausdorff mm (voxel; %% of bbox diagonal) | RMS mm"
              " (voxel; %% of diagonal) | mean signed (voxel) | volume error %% | Q1 min deg |"
              " FEM L2 (rel.) | FEM L2, exact boundary values | worst point (mm; on the mesh or"
              " the surface), boundary vertices within 4 voxels | time s |\n"
              "|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::stringstream list(cases);
  std::string name;
  while (std::getline(list, name, ','))
  {
    double voxel = 220.0 / n;
    int vertices = 3000;
    LabelGrid grid;
    ExactShape exact;
    if (name == "tail") // a protrusion with an exact tip (SyntheticVolumes.h)
    {
      grid = MakeVolume(name, n);
      exact = ExactTail(0.25 * voxel);
      vertices = 2000;
    }
    else if (name == "sphere" || name == "torus" || name == "ellipsoid")
    {
      grid = name == "ellipsoid" ? Ellipsoid(n) : MakeVolume(name, n);
      exact = name == "sphere"  ? ExactSphere(100, 0.25 * voxel)
              : name == "torus" ? ExactTorus(60, 28, 0.25 * voxel)
                                : ExactEllipsoid({ 100, 70, 50 }, 0.25 * voxel);
      vertices = name == "sphere" ? 4000 : 3000;
    }
    else // the closed-mesh cases: 200 voxels long (1 mm), the vertex counts
    {
      voxel = 1.0;
      ClosedSurfaceCase c =
        MakeClosedSurface(name, 200, 0.25 * voxel, out + "/" + name + "-reference.vtp");
      if (c.Grid.Material.empty())
      {
        std::fprintf(stderr, "voxeltet-bench-surface: unknown shape %s\n", name.c_str());
        return 1;
      }
      grid = std::move(c.Grid);
      exact = std::move(c.Exact);
      vertices = name == "armadillo" ? 11065 : 20598;
    }
    vertices = count > 0 ? count : vertices;
    double seconds = 0;
    const bool fem = name == "sphere";
    const TetMesh fitted = RunVoxelTet(grid, vertices, seed, true, seconds);
    Row(name, "voxeltet", fitted, exact, voxel, seconds, fem);
    std::string error;
    WriteTetMesh(out + "/" + name + "-voxeltet.vtu", fitted, grid.LabelValues, error);
    if (only)
      continue;
    const TetMesh staircase = RunVoxelTet(grid, vertices, seed, false, seconds);
    WriteTetMesh(out + "/" + name + "-voxeltet-fit-off.vtu", staircase, grid.LabelValues, error);
    Row(name, "voxeltet, FitSurface off", staircase, exact, voxel, seconds, fem);
    TetMesh cgal;
    if (RunCgal(tools, out, name, grid, static_cast<int>(fitted.Points.size()), cgal, seconds))
      Row(name, "CGAL Mesh_3 (perturb + exude)", cgal, exact, voxel, seconds, fem);
    else
      std::printf("| %s | CGAL Mesh_3 | n/a (voxeltet-peer-cgal failed, see %s) |\n",
        name.c_str(),
        out.c_str());
  }
  return 0;
}
