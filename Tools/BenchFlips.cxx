// voxeltet-bench-flips: times the flip optimiser (flips only, then flips + smoothing) on the
// benchmark meshes and prints the before/after quality table (paper Table 3 columns).
// Usage: voxeltet-bench-flips [case ...]   (default: every case)
#include "Common/MeshValidity.h"
#include "Common/TetQuality.h"
#include "Flips/FlipOptimizer.h"
#include "Flips/SampleMeshes.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

using namespace voxeltet;

namespace
{
struct Case
{
  const char* Name;
  std::function<TetMesh()> Make;
};

std::vector<Case> Cases()
{
  return {
    { "kuhn-4k", [] { return MakeKuhnGrid(16, 0.45, 1); } },  // 4913 vertices
    { "kuhn-36k", [] { return MakeKuhnGrid(32, 0.45, 1); } }, // 35937 vertices
    { "delaunay-ball-4k", [] { return MakeDelaunayBall(4000, 1); } },
    { "delaunay-ball-36k", [] { return MakeDelaunayBall(36000, 1); } },
    { "delaunay-cube-4k", [] { return MakeDelaunayCube(4000, 1); } },
  };
}

void PrintRow(const char* name,
  const char* mode,
  std::size_t vertices,
  const FlipOptimizerResult& r,
  double seconds,
  bool valid)
{
  std::size_t flips = 0;
  for (std::size_t n : r.Flips)
  {
    flips += n;
  }
  std::printf("| %-17s | %-7s | %6zu | %7zu | %6.2f -> %6.2f | %5.2f -> %5.2f | %5.3f -> %5.3f | "
              "%zu/%zu/%zu -> %zu/%zu/%zu | %7zu | %7zu | %6.2f s | %s |\n",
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
    valid ? "valid" : "INVALID");
}

void PrintFlipKinds(const char* name, const FlipOptimizerResult& r)
{
  std::printf("  %s flips:", name);
  for (int k = 0; k < NumberOfFlipKinds; ++k)
  {
    std::printf(" %s %zu", ToString(static_cast<FlipKind>(k)), r.Flips[k]);
  }
  std::printf(" | stop: %s, rounds %d\n", ToString(r.Reason), r.Rounds);
}
} // namespace

int main(int argc, char** argv)
{
  std::vector<std::string> wanted(argv + 1, argv + argc);
  std::printf("| case | mode | vertices | tets | min Q1 | mean Q1 | mean Q4 | <6/12/18 deg | "
              "flips | moves | time | check |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::vector<std::string> kinds;
  for (const Case& c : Cases())
  {
    if (!wanted.empty() && std::find(wanted.begin(), wanted.end(), c.Name) == wanted.end())
    {
      continue;
    }
    const TetMesh mesh = c.Make();
    for (bool smoothing : { false, true })
    {
      FlipOptimizerParameters p;
      p.Smoothing = smoothing;
      Progress progress;
      const auto start = std::chrono::steady_clock::now();
      const FlipOptimizerResult r = FlipOptimizer(p).Run(mesh, nullptr, nullptr, progress);
      const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      ValidityOptions options;
      options.CheckOverlap = mesh.Tets.size() < 400000;
      const bool valid = r.Reason != StopReason::Error && CheckTetMesh(r.Mesh, options).Valid();
      PrintRow(c.Name, smoothing ? "smooth" : "flips", mesh.Points.size(), r, seconds, valid);
      PrintFlipKinds(c.Name, r);
    }
  }
  return 0;
}
