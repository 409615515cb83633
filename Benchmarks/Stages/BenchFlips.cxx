// voxeltet-bench-flips: times the flip optimiser (flips only; flips + smoothing with the
// curved-surface vertices fixed, "fixed"; and with them sliding on the surface, "slide") on the
// raw dual meshes of the paper's sphere cases (and two-materials, torus) and on deliberately
// bad meshes, and prints the before/after quality table (paper Table 3 columns). Only the
// optimisation is timed; the dual meshes are made first with the default parameters.
// Usage: voxeltet-bench-flips [--mode flips|fixed|slide] [--threads N] [--cache DIR]
//        [--set Parameter=value ...] [--diagnose] [case ...]
//        (default: every case, the three modes, one thread)
#include "Clustering/DiscreteCVD.h"
#include "Common/MeshValidity.h"
#include "Common/SyntheticVolumes.h"
#include "Common/TetQuality.h"
#include "Density/MedialAxisDensity.h"
#include "Dual/DualTetrahedralizer.h"
#include "Flips/FlipOptimizer.h"
#include "SampleMeshes.h" // Testing/Common
#include "StageUsage.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <functional>
#include <map>
#include <string>
#include <vector>

using namespace voxeltet;

namespace
{
/// A benchmark input: the mesh, and for tetrahedralizer meshes the vertex classes and labels.
struct Input
{
  TetMesh Mesh;
  std::vector<std::uint8_t> Classes;
  LabelGrid Labels;
  bool FromPipeline = false;
};

struct Case
{
  const char* Name;
  std::function<Input()> Make;
};

Input Sample(TetMesh mesh)
{
  Input in;
  in.Mesh = std::move(mesh);
  return in;
}

/// --cache DIR: the dual meshes are kept there between runs (the pipeline dominates the run).
std::string CacheDirectory;

template<typename T>
bool ReadVector(std::FILE* f, std::vector<T>& v)
{
  std::uint64_t n = 0;
  if (std::fread(&n, sizeof(n), 1, f) != 1)
  {
    return false;
  }
  v.resize(n);
  return std::fread(v.data(), sizeof(T), n, f) == n;
}
template<typename T>
void WriteVector(std::FILE* f, const std::vector<T>& v)
{
  const std::uint64_t n = v.size();
  std::fwrite(&n, sizeof(n), 1, f);
  std::fwrite(v.data(), sizeof(T), n, f);
}

/// The raw dual mesh of a synthetic volume: density, clustering, dual (default parameters).
Input Pipeline(const char* volume, int n, int vertices)
{
  Input in;
  in.Labels = MakeVolume(volume, n);
  in.FromPipeline = true;
  const std::string cache = CacheDirectory.empty()
                              ? std::string()
                              : CacheDirectory + "/" + volume + "-" + std::to_string(n) + "-" +
                                  std::to_string(vertices) + ".bin";
  if (std::FILE* f = cache.empty() ? nullptr : std::fopen(cache.c_str(), "rb"))
  {
    const bool ok = ReadVector(f, in.Mesh.Points) && ReadVector(f, in.Mesh.Tets) &&
                    ReadVector(f, in.Mesh.Material) && ReadVector(f, in.Classes);
    std::fclose(f);
    if (ok)
    {
      return in;
    }
  }
  Progress progress;
  MedialAxisDensityParameters dp;
  dp.NumberOfVertices = vertices;
  const auto density = MedialAxisDensity(dp).Run(in.Labels, {}, progress);
  ClusteringParameters cp;
  cp.NumberOfClusters = vertices;
  const auto clusters = DiscreteCVD(cp).Run(in.Labels, density.Density, progress);
  const auto dual = DualTetrahedralizer(DualParameters{})
                      .Run(in.Labels, clusters.ClusterId, clusters.Sites, progress);
  in.Mesh = dual.Mesh;
  for (VertexClass c : dual.VertexClasses)
  {
    in.Classes.push_back(static_cast<std::uint8_t>(c));
  }
  if (std::FILE* f = cache.empty() ? nullptr : std::fopen(cache.c_str(), "wb"))
  {
    WriteVector(f, in.Mesh.Points);
    WriteVector(f, in.Mesh.Tets);
    WriteVector(f, in.Mesh.Material);
    WriteVector(f, in.Classes);
    std::fclose(f);
  }
  return in;
}

std::vector<Case> Cases()
{
  return {
    // The paper's three sphere cases (Table 1 / Documentation/Algorithm.md section 6).
    { "sphere-500", [] { return Pipeline("sphere", 50, 500); } },
    { "sphere-4k", [] { return Pipeline("sphere", 100, 4000); } },
    { "sphere-36k", [] { return Pipeline("sphere", 200, 36000); } },
    { "two-materials-4k", [] { return Pipeline("two-materials", 100, 4000); } },
    { "torus-4k", [] { return Pipeline("torus", 100, 4000); } },
    { "torus-2k", [] { return Pipeline("torus", 50, 2000); } }, // the test suite's torus
    // Deliberately bad meshes.
    { "kuhn-36k", [] { return Sample(MakeKuhnGrid(32, 0.45, 1)); } }, // 35937 vertices
    { "delaunay-ball-4k", [] { return Sample(MakeDelaunayBall(4000, 1)); } },
    { "delaunay-ball-36k", [] { return Sample(MakeDelaunayBall(36000, 1)); } },
  };
}

void PrintRow(const char* name,
  const char* mode,
  std::size_t vertices,
  const FlipOptimizerResult& r,
  double seconds,
  double cpu,
  bool valid)
{
  std::size_t flips = 0;
  for (std::size_t n : r.Flips)
  {
    flips += n;
  }
  std::printf("| %-17s | %-7s | %6zu | %7zu | %6.2f -> %6.2f | %5.2f -> %5.2f | %5.3f -> %5.3f | "
              "%zu/%zu/%zu -> %zu/%zu/%zu | %7zu | %7zu | %6.2f s | %6.2f s | %s |\n",
    name,
    mode,
    vertices,
    r.After.NumberOfTets,
    r.Before.Q1.Min,
    r.After.Q1.Min,
    r.Before.Q1.Mean,
    r.After.Q1.Mean,
    r.Before.Q4.Mean,
    r.After.Q4.Mean,
    r.Before.Below6,
    r.Before.Below12,
    r.Before.Below18,
    r.After.Below6,
    r.After.Below12,
    r.After.Below18,
    flips,
    r.VertexMoves,
    seconds,
    cpu,
    valid ? "valid" : "INVALID");
}

void PrintFlipKinds(const char* name, const FlipOptimizerResult& r)
{
  std::printf("  %s flips:", name);
  for (int k = 0; k < NumberOfFlipKinds; ++k)
  {
    std::printf(" %s %zu", ToString(static_cast<FlipKind>(k)), r.Flips[k]);
  }
  // A digest of the output mesh: equal across thread counts (the optimiser promises it).
  std::uint64_t hash = 1469598103934665603ull;
  auto mix = [&hash](const void* data, std::size_t bytes)
  {
    for (std::size_t i = 0; i < bytes; ++i)
    {
      hash = (hash ^ static_cast<const unsigned char*>(data)[i]) * 1099511628211ull;
    }
  };
  mix(r.Mesh.Points.data(), r.Mesh.Points.size() * sizeof(Vec3));
  mix(r.Mesh.Tets.data(), r.Mesh.Tets.size() * sizeof(r.Mesh.Tets[0]));
  mix(r.Mesh.Material.data(), r.Mesh.Material.size() * sizeof(std::int32_t));
  std::printf(" | stop: %s, rounds %d | mesh digest %016llx\n",
    ToString(r.Reason),
    r.Rounds,
    static_cast<unsigned long long>(hash));
}
/// --diagnose: the tets still below 25 degrees (the goal) after the run, with what pins them (the
/// classes of their vertices, their surface faces): to see why the optimiser stalls.
void Diagnose(const FlipOptimizerResult& r)
{
  const TetMesh& m = r.Mesh;
  std::map<std::array<int, 3>, std::vector<int>> faces;
  for (std::size_t t = 0; t < m.Tets.size(); ++t)
  {
    for (const auto& f : TetFaces)
    {
      std::array<int, 3> k{ m.Tets[t][f[0]], m.Tets[t][f[1]], m.Tets[t][f[2]] };
      std::sort(k.begin(), k.end());
      faces[k].push_back(static_cast<int>(t));
    }
  }
  int shown = 0;
  for (std::size_t t = 0; t < m.Tets.size() && shown < 40; ++t)
  {
    const auto& v = m.Tets[t];
    const double q = ComputeQuality(
      QualityMeasure::MinDihedral, m.Points[v[0]], m.Points[v[1]], m.Points[v[2]], m.Points[v[3]]);
    if (q >= 25)
    {
      continue;
    }
    ++shown;
    int boundary = 0, iface = 0;
    for (const auto& f : TetFaces)
    {
      std::array<int, 3> k{ v[f[0]], v[f[1]], v[f[2]] };
      std::sort(k.begin(), k.end());
      const auto& l = faces[k];
      boundary += l.size() == 1;
      iface += l.size() == 2 && m.Material[l[0]] != m.Material[l[1]];
    }
    std::printf("    tet %zu q %.2f classes %d%d%d%d boundary faces %d interface faces %d\n",
      t,
      q,
      r.VertexClasses[v[0]],
      r.VertexClasses[v[1]],
      r.VertexClasses[v[2]],
      r.VertexClasses[v[3]],
      boundary,
      iface);
    if (std::getenv("DIAG_POINTS"))
    {
      for (int i : v)
      {
        std::printf(
          "      v%d (%.2f %.2f %.2f)\n", i, m.Points[i][0], m.Points[i][1], m.Points[i][2]);
      }
    }
  }
}

/// The summed volume of the tets (the domain's volume).
double TotalVolume(const TetMesh& mesh)
{
  double volume = 0;
  for (const auto& t : mesh.Tets)
  {
    volume +=
      SignedVolume(mesh.Points[t[0]], mesh.Points[t[1]], mesh.Points[t[2]], mesh.Points[t[3]]);
  }
  return volume;
}
/// --set Name=value: the parameters other than the default; false on an unknown name.
bool ApplySettings(const std::vector<std::string>& settings, FlipOptimizerParameters& p)
{
  for (const std::string& setting : settings)
  {
    const auto eq = setting.find('=');
    const std::string key = setting.substr(0, eq);
    const double value = eq == std::string::npos ? 1.0 : std::atof(setting.c_str() + eq + 1);
    if (key == "CoplanarityTolerance")
    {
      p.CoplanarityTolerance = value;
    }
    else if (key == "BoundarySliverAngle")
    {
      p.BoundarySliverAngle = value;
    }
    else if (key == "MaximumRingSize")
    {
      p.MaximumRingSize = static_cast<int>(value);
    }
    else if (key == "NumberOfSmoothingPasses")
    {
      p.NumberOfSmoothingPasses = static_cast<int>(value);
    }
    else if (key == "TargetQuality")
    {
      p.TargetQuality = value;
    }
    else
    {
      std::fprintf(stderr, "unknown setting %s\n", key.c_str());
      return false;
    }
  }
  return true;
}

/// One optimizer run on a case's input, its table row and figures.
void RunMode(const Case& c,
  const Input& in,
  const char* mode,
  const FlipOptimizerParameters& p,
  bool diagnose)
{
  Progress progress;
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpuStart = std::clock();
  const FlipOptimizerResult r = FlipOptimizer(p).Run(in.Mesh,
    in.FromPipeline ? &in.Classes : nullptr,
    in.FromPipeline ? &in.Labels : nullptr,
    progress);
  const double seconds =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double cpu = static_cast<double>(std::clock() - cpuStart) / CLOCKS_PER_SEC;
  ValidityOptions options;
  options.CheckOverlap = in.Mesh.Tets.size() < 400000;
  const bool valid = r.Reason != StopReason::Error && CheckTetMesh(r.Mesh, options).Valid();
  PrintRow(c.Name, mode, in.Mesh.Points.size(), r, seconds, cpu, valid);
  PrintFlipKinds(c.Name, r);
  if (diagnose)
  {
    Diagnose(r);
  }
  std::printf("  %s volume change: %.3g (relative)\n",
    c.Name,
    TotalVolume(r.Mesh) / TotalVolume(in.Mesh) - 1.0);
  if (in.FromPipeline)
  {
    std::printf("  %s enhancement: %zu changes, misassigned voxels %zu -> %zu\n",
      c.Name,
      r.EnhancementFlips,
      r.MisassignedVoxelsBefore,
      r.MisassignedVoxelsAfter);
  }
}
/// The first of names that is no case's, or nullptr.
const std::string* FirstUnknownCase(const std::vector<std::string>& names)
{
  const std::vector<Case> all = Cases();
  for (const std::string& name : names)
  {
    if (std::none_of(all.begin(), all.end(), [&](const Case& c) { return c.Name == name; }))
    {
      return &name;
    }
  }
  return nullptr;
}
} // namespace

int main(int argc, char** argv)
{
  const char* usage =
    "usage: voxeltet-bench-flips [--mode flips|fixed|slide] [--threads N] [--cache DIR]\n"
    "       [--set Parameter=value ...] [--diagnose] [case ...]\n"
    "default: every case, the three modes, one thread\n";
  if (voxeltet::AskedForHelp(argc, argv, usage))
  {
    return 0;
  }
  std::vector<std::string> wanted;
  std::vector<int> modeList{ 0, 1, 2 };
  int threads = 1;
  bool diagnose = false;
  std::vector<std::string> settings; // --set Name=value: a parameter other than the default
  const char* modes[] = { "flips", "fixed", "slide" };
  for (int i = 1; i < argc; ++i)
  {
    const std::string a = argv[i];
    if (a == "--mode" && i + 1 < argc)
    {
      const std::string m = argv[++i];
      if (m != "flips" && m != "fixed" && m != "slide")
      {
        return voxeltet::BadUsage(usage, "unknown mode", m.c_str());
      }
      modeList = { m == "flips" ? 0 : m == "fixed" ? 1 : 2 };
    }
    else if (a == "--set" && i + 1 < argc)
    {
      settings.push_back(argv[++i]);
    }
    else if (a == "--diagnose")
    {
      diagnose = true;
    }
    else if (a == "--cache" && i + 1 < argc)
    {
      CacheDirectory = argv[++i];
    }
    else if (a == "--threads" && i + 1 < argc)
    {
      threads = std::atoi(argv[++i]);
    }
    else
    {
      wanted.push_back(a);
    }
  }
  if (const std::string* unknown = FirstUnknownCase(wanted))
  {
    return voxeltet::BadUsage(usage, "unknown case or option", unknown->c_str());
  }
  std::printf("| case | mode | vertices | tets | min Q1 | mean Q1 | mean Q4 | <6/12/18 deg | "
              "flips | moves | wall time | cpu time | check |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Case& c : Cases())
  {
    if (!wanted.empty() && std::find(wanted.begin(), wanted.end(), c.Name) == wanted.end())
    {
      continue;
    }
    const Input in = c.Make();
    // flips only; smoothing with the curved-surface vertices fixed; smoothing with them sliding.
    for (int mode : modeList)
    {
      FlipOptimizerParameters p;
      p.NumberOfThreads = threads;
      if (!ApplySettings(settings, p))
      {
        return 1;
      }
      p.Smoothing = mode > 0;
      p.SmoothBoundaryVertices = mode == 2;
      RunMode(c, in, modes[mode], p, diagnose);
    }
  }
  return 0;
}
