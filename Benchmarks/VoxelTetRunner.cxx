// voxeltet-bench-pipeline: the VoxelTet side of the benchmark, the four cores chained through
// their public APIs (MedialAxisDensity -> DiscreteCVD -> DualTetrahedralizer -> FlipOptimizer)
// with their default parameters and the vertex budget N, each stage timed. Run by
// voxeltet-benchmark in a process of its own, so that its peak memory is the pipeline's.
#include "BenchmarkIO.h"

#include "Clustering/DiscreteCVD.h"
#include "Density/MedialAxisDensity.h"
#include "Dual/DualTetrahedralizer.h"
#include "Flips/FlipOptimizer.h"

#include <malloc.h>

#include <cstdlib>
#include <iostream>
#include <string>
#include <utility>

namespace
{
struct Options
{
  std::string Volume = "sphere";
  int Size = 100;
  int TargetVertices = 0;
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
      o.TargetVertices = std::atoi(value.c_str());
    else if (key == "--output")
      o.Output = value;
    else
      return false;
  }
  return argc % 2 == 1 && o.TargetVertices > 0;
}

/// Prints the stage's time; false (with the message) when the stage failed.
bool Finish(const char* stage,
  double start,
  voxeltet::StopReason reason,
  const std::string& message)
{
  voxeltet::PrintResult(std::string("time_") + stage, voxeltet::Now() - start);
  if (reason == voxeltet::StopReason::Error || reason == voxeltet::StopReason::Aborted)
  {
    std::cerr << "voxeltet-bench-pipeline: " << stage << ": " << message << "\n";
    return false;
  }
  return true;
}
} // namespace

int main(int argc, char* argv[])
{
  // As the CLI (Tools/voxeltet.cxx): per-voxel arrays in their own mappings, returned to the
  // system when freed, so that the peak is the stages' largest and not their sum.
  mallopt(M_MMAP_THRESHOLD, 1 << 20);
  Options o;
  const bool parsed = ParseOptions(argc, argv, o);
  voxeltet::LabelGrid grid;
  if (const int code = voxeltet::StartProgram("voxeltet-bench-pipeline",
        parsed,
        "--volume NAME|FILE.vti --size N "
        "--target-vertices N [--output FILE.vtu]",
        o.Volume,
        o.Size,
        grid))
  {
    return code;
  }
  std::string error;
  voxeltet::Progress progress;
  double start = voxeltet::Now();
  voxeltet::MedialAxisDensityParameters dp;
  dp.NumberOfVertices = o.TargetVertices;
  // As the density filter without OutputFeatureArrays: the feature arrays (Distance, MedialAxis,
  // LocalFeatureSize, Size: 13 bytes per voxel) are freed inside the stage, not kept through
  // the clustering.
  dp.KeepFeatureArrays = false;
  auto density = voxeltet::MedialAxisDensity(dp).Run(grid, {}, progress);
  if (!Finish("density", start, density.Reason, density.Message))
    return 1;
  start = voxeltet::Now();
  voxeltet::ClusteringParameters cp;
  cp.NumberOfClusters = o.TargetVertices;
  // The density is given away: the clustering's point density is computed in its storage.
  // Each stage's per-voxel output is freed once the next stage has what it needs, as the CLI
  // does, so that the peak is the pipeline's and not the sum of the stages'.
  std::vector<float> rho = std::move(density.Density);
  density = {};
  auto clusters = voxeltet::DiscreteCVD(cp).Run(grid, std::move(rho), progress);
  if (!Finish("clustering", start, clusters.Reason, clusters.Message))
    return 1;
  start = voxeltet::Now();
  const auto dual = voxeltet::DualTetrahedralizer(voxeltet::DualParameters{})
                      .Run(grid, clusters.ClusterId, clusters.Sites, progress);
  if (!Finish("dual", start, dual.Reason, dual.Message))
    return 1;
  clusters = {};
  start = voxeltet::Now();
  std::vector<std::uint8_t> classes(dual.VertexClasses.size());
  for (std::size_t v = 0; v < classes.size(); ++v)
    classes[v] = static_cast<std::uint8_t>(dual.VertexClasses[v]);
  const auto flips = voxeltet::FlipOptimizer(voxeltet::FlipOptimizerParameters{})
                       .Run(dual.Mesh, &classes, &grid, progress);
  if (!Finish("flips", start, flips.Reason, flips.Message))
    return 1;
  voxeltet::PrintResult("vertices", static_cast<double>(flips.Mesh.Points.size()));
  voxeltet::PrintResult("tets", static_cast<double>(flips.Mesh.Tets.size()));
  voxeltet::PrintResult("peak_kib", static_cast<double>(voxeltet::PeakMemoryKiB()));
  voxeltet::PrintMeshSummary(flips.Mesh);
  if (!o.Output.empty() && !voxeltet::WriteTetMesh(o.Output, flips.Mesh, grid.LabelValues, error))
  {
    std::cerr << "voxeltet-bench-pipeline: " << error << "\n";
    return 1;
  }
  return 0;
}
