// voxeltet-peer-tetgen: the TetGen peer of the benchmark, meshing a labeled volume as a user
// would with VTK and TetGen: VTK's discrete flying-edges surface of the labels, smoothed by
// vtkWindowedSincPolyDataFilter (the settings of VTK's label-surface example) and decimated by
// vtkQuadricDecimation to the surface vertex count a uniform mesh of N vertices has, written as
// a TetGen .poly (one region point per material), meshed by `tetgen -pq1.2/18Ya<V>AQ` and read
// back from .node/.ele. The volume bound V (and, when even no bound gives too many vertices,
// the surface count) is searched by trial runs until the vertex count is within 5 % of N.
// TetGen is AGPL: it runs as a separate program (Debian's `tetgen`), it is never linked.
#include "BenchmarkIO.h"

#include "Common/TetQuality.h"

#include <vtkCellArray.h>
#include <vtkCleanPolyData.h>
#include <vtkDiscreteFlyingEdges3D.h>
#include <vtkIdList.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkQuadricDecimation.h>
#include <vtkSmartPointer.h>
#include <vtkTriangleFilter.h>
#include <vtkWindowedSincPolyDataFilter.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace
{
struct Options
{
  std::string Volume = "sphere";
  int Size = 100;
  long TargetVertices = 1000;
  std::string WorkPrefix = "tetgen-case"; // files <prefix>.poly, <prefix>.1.node, ...
  std::string Output;
  std::string TetGen = "tetgen";
  double SurfaceVertices = 0; // > 0: no search, this surface count and MaxVolume
  double MaxVolume = 0;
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
    else if (key == "--work")
      o.WorkPrefix = value;
    else if (key == "--output")
      o.Output = value;
    else if (key == "--tetgen")
      o.TetGen = value;
    else if (key == "--surface-vertices")
      o.SurfaceVertices = std::atof(value.c_str());
    else if (key == "--max-volume")
      o.MaxVolume = std::atof(value.c_str());
    else
      return false;
  }
  return argc % 2 == 1 && o.TargetVertices > 0;
}

/// The triangles of the label surfaces, points merged, each triangle once (an interface
/// between two labels comes out of flying edges once per label).
vtkSmartPointer<vtkPolyData> LabelSurface(const voxeltet::LabelGrid& grid)
{
  vtkNew<vtkImageData> image;
  voxeltet::ToLabelImage(grid, image);
  vtkNew<vtkDiscreteFlyingEdges3D> contour;
  contour->SetInputData(image);
  for (std::size_t k = 0; k < grid.LabelValues.size(); ++k)
  {
    contour->SetValue(static_cast<int>(k), static_cast<double>(grid.LabelValues[k]));
  }
  contour->ComputeScalarsOff();
  contour->ComputeNormalsOff();
  vtkNew<vtkCleanPolyData> clean;
  clean->SetInputConnection(contour->GetOutputPort());
  clean->Update();
  vtkPolyData* in = clean->GetOutput();
  vtkNew<vtkCellArray> triangles;
  std::set<std::array<vtkIdType, 3>> seen;
  vtkNew<vtkIdList> ids;
  for (vtkIdType c = 0; c < in->GetNumberOfCells(); ++c)
  {
    in->GetCellPoints(c, ids);
    if (ids->GetNumberOfIds() != 3)
      continue;
    std::array<vtkIdType, 3> key{ ids->GetId(0), ids->GetId(1), ids->GetId(2) };
    std::sort(key.begin(), key.end());
    if (seen.insert(key).second)
      triangles->InsertNextCell(ids);
  }
  auto surface = vtkSmartPointer<vtkPolyData>::New();
  surface->SetPoints(in->GetPoints());
  surface->SetPolys(triangles);
  return surface;
}

/// Smoothing as in VTK's discrete-surface example, then decimation to `vertices` points.
vtkSmartPointer<vtkPolyData> SmoothAndDecimate(vtkPolyData* surface, double vertices)
{
  vtkNew<vtkWindowedSincPolyDataFilter> smoother;
  smoother->SetInputData(surface);
  smoother->SetNumberOfIterations(15);
  smoother->SetPassBand(0.001);
  smoother->SetFeatureAngle(120.0);
  smoother->BoundarySmoothingOff();
  smoother->FeatureEdgeSmoothingOff();
  smoother->NonManifoldSmoothingOn();
  smoother->NormalizeCoordinatesOn();
  vtkNew<vtkQuadricDecimation> decimate;
  decimate->SetInputConnection(smoother->GetOutputPort());
  const double reduction = 1.0 - vertices / std::max<double>(1, surface->GetNumberOfPoints());
  decimate->SetTargetReduction(std::clamp(reduction, 0.0, 0.999));
  decimate->VolumePreservationOn();
  vtkNew<vtkTriangleFilter> triangulate;
  triangulate->SetInputConnection(decimate->GetOutputPort());
  vtkNew<vtkCleanPolyData> clean;
  clean->SetInputConnection(triangulate->GetOutputPort());
  clean->Update();
  auto out = vtkSmartPointer<vtkPolyData>::New();
  out->ShallowCopy(clean->GetOutput());
  return out;
}

double SurfaceArea(vtkPolyData* surface)
{
  double area = 0;
  vtkNew<vtkIdList> ids;
  for (vtkIdType c = 0; c < surface->GetNumberOfCells(); ++c)
  {
    surface->GetCellPoints(c, ids);
    double p[3][3];
    for (int k = 0; k < 3; ++k)
      surface->GetPoint(ids->GetId(k), p[k]);
    const double u[3] = { p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2] };
    const double v[3] = { p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2] };
    const double n[3] = {
      u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]
    };
    area += 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  }
  return area;
}

/// The voxel of each material farthest from the other labels (two-pass 3-4-5 chamfer
/// distance, the lowest index on ties): TetGen's region point of that material, in world.
std::vector<voxeltet::Vec3> RegionPoints(const voxeltet::LabelGrid& grid)
{
  const auto& g = grid.Geometry;
  const int nx = g.Dims[0], ny = g.Dims[1], nz = g.Dims[2];
  std::vector<voxeltet::Vec3> points;
  std::vector<int> d(g.NumberOfVoxels());
  for (int m = 0; m < grid.NumberOfMaterials(); ++m)
  {
    for (std::size_t p = 0; p < d.size(); ++p)
      d[p] = grid.Material[p] == m ? 1 << 29 : 0;
    auto relax = [&](int i, int j, int k, int sign)
    {
      int& here = d[g.Index(i, j, k)];
      for (int dk = -1; dk <= 0; ++dk)
        for (int dj = -1; dj <= 1; ++dj)
          for (int di = -1; di <= 1; ++di)
          {
            if ((dk == 0 && (dj > 0 || (dj == 0 && di >= 0))))
              continue; // only neighbours already visited in this scan order
            const int a = i + sign * di, b = j + sign * dj, c = k + sign * dk;
            const int axes = (di != 0) + (dj != 0) + (dk != 0);
            const int w = 2 + axes; // 3-4-5 chamfer: face, edge, corner neighbours
            const bool out = a < 0 || b < 0 || c < 0 || a >= nx || b >= ny || c >= nz;
            here = std::min(here, (out ? 0 : d[g.Index(a, b, c)]) + w);
          }
    };
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i)
          if (d[g.Index(i, j, k)] > 0)
            relax(i, j, k, 1);
    for (int k = nz - 1; k >= 0; --k)
      for (int j = ny - 1; j >= 0; --j)
        for (int i = nx - 1; i >= 0; --i)
          if (d[g.Index(i, j, k)] > 0)
            relax(i, j, k, -1);
    const std::size_t best = std::max_element(d.begin(), d.end()) - d.begin();
    int i, j, k;
    g.IJK(best, i, j, k);
    points.push_back(g.ToWorld(g.Centre(i, j, k)));
  }
  return points;
}

/// The .poly file: nodes, one triangle per facet, no hole, one region per material whose
/// attribute is the label value (tetgen -A).
bool WritePoly(const std::string& path,
  vtkPolyData* surface,
  const std::vector<voxeltet::Vec3>& regions,
  const voxeltet::LabelGrid& grid)
{
  std::ofstream out(path);
  out.precision(17);
  out << surface->GetNumberOfPoints() << " 3 0 0\n";
  for (vtkIdType p = 0; p < surface->GetNumberOfPoints(); ++p)
  {
    const double* x = surface->GetPoint(p);
    out << p << " " << x[0] << " " << x[1] << " " << x[2] << "\n";
  }
  out << surface->GetNumberOfCells() << " 0\n";
  vtkNew<vtkIdList> ids;
  for (vtkIdType c = 0; c < surface->GetNumberOfCells(); ++c)
  {
    surface->GetCellPoints(c, ids);
    out << "1\n3 " << ids->GetId(0) << " " << ids->GetId(1) << " " << ids->GetId(2) << "\n";
  }
  out << "0\n" << regions.size() << "\n";
  for (std::size_t r = 0; r < regions.size(); ++r)
  {
    out << r << " " << regions[r][0] << " " << regions[r][1] << " " << regions[r][2] << " "
        << grid.LabelValues[r] << " -1\n";
  }
  return static_cast<bool>(out);
}

struct TetGenRun
{
  bool Ok = false;
  double Seconds = 0;
  long PeakKiB = 0;
};

/// Runs tetgen as a child process (never linked: AGPL) and measures its time and peak memory.
TetGenRun RunTetGen(const std::string& tetgen, const std::string& switches, const std::string& poly)
{
  TetGenRun run;
  const double start = voxeltet::Now();
  const pid_t pid = fork();
  if (pid == 0)
  {
    execlp(
      tetgen.c_str(), tetgen.c_str(), switches.c_str(), poly.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Poll tetgen's VmHWM until it exits (it only grows; the last reading misses at most the
  // last 2 ms): wait4's ru_maxrss would count this process's pages too (fork).
  int status = 0;
  struct rusage usage;
  pid_t done = 0;
  while (pid > 0 && (done = wait4(pid, &status, WNOHANG, &usage)) == 0)
  {
    run.PeakKiB = std::max(run.PeakKiB, voxeltet::PeakMemoryKiBOf(pid));
    usleep(2000);
  }
  if (done != pid)
    return run;
  run.Seconds = voxeltet::Now() - start;
  run.Ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  return run;
}

/// Reads <prefix>.1.node / .1.ele; tets reoriented to positive volume, attribute = label.
bool ReadTetGen(const std::string& prefix, const voxeltet::LabelGrid& grid, voxeltet::TetMesh& mesh)
{
  std::ifstream node(prefix + ".1.node"), ele(prefix + ".1.ele");
  long n = 0, dim = 0, attributes = 0, markers = 0, t = 0, corners = 0, regionAttributes = 0;
  if (!(node >> n >> dim >> attributes >> markers) || !(ele >> t >> corners >> regionAttributes))
    return false;
  mesh = voxeltet::TetMesh{};
  long first = 0;
  for (long v = 0; v < n; ++v)
  {
    long id;
    voxeltet::Vec3 x;
    node >> id >> x[0] >> x[1] >> x[2];
    for (long s = 0; s < attributes + markers; ++s)
    {
      double skip;
      node >> skip;
    }
    first = v == 0 ? id : first;
    mesh.Points.push_back(x);
  }
  for (long e = 0; e < t; ++e)
  {
    long id;
    std::array<int, 4> tet;
    ele >> id >> tet[0] >> tet[1] >> tet[2] >> tet[3];
    double label = grid.LabelValues.empty() ? 0 : static_cast<double>(grid.LabelValues[0]);
    if (regionAttributes > 0)
      ele >> label;
    for (int& v : tet)
      v -= static_cast<int>(first);
    const auto& P = mesh.Points;
    if (voxeltet::SignedVolume(P[tet[0]], P[tet[1]], P[tet[2]], P[tet[3]]) < 0)
      std::swap(tet[2], tet[3]);
    mesh.Tets.push_back(tet);
    const auto m = std::lower_bound(
      grid.LabelValues.begin(), grid.LabelValues.end(), static_cast<long long>(std::lround(label)));
    mesh.Material.push_back(static_cast<std::int32_t>(m - grid.LabelValues.begin()));
  }
  return static_cast<bool>(ele) && static_cast<bool>(node);
}
} // namespace

namespace
{
struct Attempt
{
  double SurfaceVertices = 0; // decimation target
  double MaxVolume = 0;       // tetgen -a bound, 0: none
  long Vertices = 0;
  TetGenRun Run;
  double SurfaceSeconds = 0; // smoothing and decimation
};

/// The extracted surface, its decimation for the current surface count and the .poly file.
struct SurfaceCache
{
  vtkSmartPointer<vtkPolyData> Extracted;
  std::vector<voxeltet::Vec3> Regions;
  double Count = -1, Seconds = 0;
  bool Written = false;
};

/// Surface (smoothed and decimated to surfaceVertices, once per count), tetgen, vertex count.
Attempt Try(const Options& o,
  const voxeltet::LabelGrid& grid,
  SurfaceCache& cache,
  double surfaceVertices,
  double maxVolume,
  voxeltet::TetMesh& mesh)
{
  Attempt a;
  a.SurfaceVertices = surfaceVertices;
  a.MaxVolume = maxVolume;
  const std::string poly = o.WorkPrefix + ".poly";
  if (cache.Count != surfaceVertices)
  {
    const double start = voxeltet::Now();
    const auto decimated = SmoothAndDecimate(cache.Extracted, surfaceVertices);
    cache.Seconds = voxeltet::Now() - start;
    cache.Count = surfaceVertices;
    cache.Written = WritePoly(poly, decimated, cache.Regions, grid);
  }
  a.SurfaceSeconds = cache.Seconds;
  if (!cache.Written)
    return a;
  std::ostringstream switches;
  switches.precision(9);
  // -Y keeps the surface: without it the quality bound refines the decimated surface's small
  // angles without end (117062 vertices for a 305-vertex sphere surface, -pq1.2/18).
  switches << "-pq1.2/18Y" << (grid.NumberOfMaterials() > 1 ? "A" : "") << "Q";
  if (maxVolume > 0)
    switches << "a" << maxVolume;
  a.Run = RunTetGen(o.TetGen, switches.str(), poly);
  if (a.Run.Ok && ReadTetGen(o.WorkPrefix, grid, mesh))
    a.Vertices = static_cast<long>(mesh.Points.size());
  voxeltet::PrintResult("trial",
    switches.str() + " surface " + std::to_string(surfaceVertices) + " vertices " +
      std::to_string(a.Vertices));
  return a;
}

/// The surface vertex count of a uniform mesh of N vertices with edge h: N = sqrt(2) V / h^3
/// (FCC packing), surface 2 A / (sqrt(3) h^2) (triangular lattice).
double SurfaceTarget(double volume, double area, long N)
{
  const double h = std::cbrt(std::sqrt(2.0) * volume / static_cast<double>(N));
  return 2.0 * area / (std::sqrt(3.0) * h * h);
}

/// Searches the surface count (without a volume bound the count is the fewest this surface
/// allows), then the volume bound by bisection in log V (the count is not monotonic in V,
/// so no secant), until within 5 % of the target; returns the closest attempt.
Attempt Search(const Options& o,
  const voxeltet::LabelGrid& grid,
  SurfaceCache& cache,
  voxeltet::TetMesh& mesh)
{
  const double volume =
    static_cast<double>(grid.NumberOfDomainVoxels()) * grid.Geometry.VoxelVolume();
  const double N = static_cast<double>(o.TargetVertices);
  double Ns = SurfaceTarget(volume, SurfaceArea(cache.Extracted), o.TargetVertices);
  Attempt best;
  auto close = [&](const Attempt& a)
  {
    if (a.Vertices > 0 &&
        (best.Vertices == 0 || std::abs(a.Vertices - N) < std::abs(best.Vertices - N)))
      best = a;
    return a.Vertices > 0 && std::abs(a.Vertices - N) <= 0.05 * N;
  };
  Attempt free;
  for (int trial = 0; trial < 6; ++trial)
  {
    free = Try(o, grid, cache, Ns, 0, mesh);
    if (close(free) || (free.Vertices > 0 && free.Vertices < N))
      break;
    Ns *= free.Vertices > 0 ? 0.8 * N / free.Vertices : 0.5;
  }
  if (close(best) || free.Vertices <= 0 || free.Vertices > N)
    return best;
  double tooFew = 0, tooMany = 0; // volume bounds giving fewer / more vertices than N
  double V = 2.0 * volume / N;
  for (int trial = 0; trial < 14; ++trial)
  {
    const Attempt a = Try(o, grid, cache, Ns, V, mesh);
    if (close(a) || a.Vertices <= 0)
      break;
    (a.Vertices < N ? tooFew : tooMany) = V;
    V = tooFew > 0 && tooMany > 0 ? std::sqrt(tooFew * tooMany) : (tooMany > 0 ? 4 * V : V / 4);
  }
  return best;
}
} // namespace

int main(int argc, char* argv[])
{
  Options o;
  const bool parsed = ParseOptions(argc, argv, o);
  voxeltet::LabelGrid grid;
  if (const int code = voxeltet::StartProgram("voxeltet-peer-tetgen",
        parsed,
        "--volume NAME|FILE.vti --size N --target-vertices N"
        " --work PREFIX --output FILE.vtu [--tetgen PATH]",
        o.Volume,
        o.Size,
        grid))
  {
    return code;
  }
  std::string error;
  voxeltet::TetMesh mesh;
  SurfaceCache cache;
  cache.Extracted = LabelSurface(grid);
  cache.Regions = RegionPoints(grid);
  Attempt best;
  if (o.SurfaceVertices > 0)
  {
    best.SurfaceVertices = o.SurfaceVertices;
    best.MaxVolume = o.MaxVolume;
    best.Vertices = 1;
  }
  else
  {
    best = Search(o, grid, cache, mesh);
  }
  if (best.Vertices <= 0)
  {
    std::cerr << "voxeltet-peer-tetgen: tetgen produced no mesh\n";
    return 1;
  }
  // The final run: the best attempt again, timed alone (the search's runs are not counted).
  const double start = voxeltet::Now();
  cache.Extracted = LabelSurface(grid);
  const double extraction = voxeltet::Now() - start;
  cache.Count = -1;
  const Attempt final = Try(o, grid, cache, best.SurfaceVertices, best.MaxVolume, mesh);
  voxeltet::PrintResult("time_surface", extraction + final.SurfaceSeconds);
  voxeltet::PrintResult("time_tetgen", final.Run.Seconds);
  voxeltet::PrintResult("vertices", static_cast<double>(mesh.Points.size()));
  voxeltet::PrintResult("tets", static_cast<double>(mesh.Tets.size()));
  voxeltet::PrintResult(
    "peak_kib", static_cast<double>(std::max(voxeltet::PeakMemoryKiB(), final.Run.PeakKiB)));
  voxeltet::PrintMeshSummary(mesh);
  if (!o.Output.empty() && !voxeltet::WriteTetMesh(o.Output, mesh, grid.LabelValues, error))
  {
    std::cerr << "voxeltet-peer-tetgen: " << error << "\n";
    return 1;
  }
  return 0;
}
