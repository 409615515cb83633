// voxeltet-bench-dual: meshing time and raw-mesh quality of the dual tetrahedralisation on the
// paper's three cases (sphere of diameter 200 mm, uniform density): 50^3 -> 500, 100^3 -> 4000,
// 200^3 -> 36000 vertices (paper meshing: 0.44 s, 4.3 s, 36.11 s; target under 2 s for 36000).
// The clustering (DiscreteCVD) is run first and timed apart; the table's time is the dual alone.
// Quality is that of the raw mesh, before any flip or smoothing. Every mesh goes through
// CheckTetMesh. Usage: voxeltet-bench-dual [--threads T] [--repeat R]
#include "Clustering/DiscreteCVD.h"
#include "Common/MeshValidity.h"
#include "Common/SyntheticVolumes.h"
#include "Common/TetQuality.h"
#include "Dual/DualTetrahedralizer.h"
#include "StageUsage.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>

namespace
{
struct Case
{
  int Size;
  int Vertices;
  double PaperSeconds;
};
const Case Cases[3] = { { 50, 500, 0.44 }, { 100, 4000, 4.3 }, { 200, 36000, 36.11 } };

double Seconds(std::chrono::steady_clock::time_point start)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Prints the table row of one case and its step figures; false when the mesh is invalid.
bool PrintRow(const Case& c,
  const voxeltet::DualResult& result,
  double clusteringSeconds,
  double best,
  double bestCpu)
{
  const voxeltet::ValidityReport validity = voxeltet::CheckTetMesh(result.Mesh);
  const voxeltet::QualitySummary q = voxeltet::SummarizeQuality(result.Mesh);
  const voxeltet::DualStatistics& st = result.Statistics;
  std::string volumeErrors;
  for (std::size_t m = 0; m < st.VoxelVolume.size(); ++m)
  {
    char text[32];
    std::snprintf(text,
      sizeof text,
      "%s%+.2f %%",
      m ? ", " : "",
      100.0 * (st.MaterialVolume[m] - st.VoxelVolume[m]) / st.VoxelVolume[m]);
    volumeErrors += text;
  }
  std::printf(
    "| %d^3 | %zu | %zu | %.2f | %.3f | %.3f | %.2f | %.1fx | %.2f | %.2f | %.3f | %zu | %zu | "
    "%zu | %.3f | %.3f | %.2f %% | %s | %s |\n",
    c.Size,
    result.Mesh.Points.size(),
    result.Mesh.Tets.size(),
    clusteringSeconds,
    best,
    bestCpu,
    c.PaperSeconds,
    c.PaperSeconds / best,
    q.Q1.Min,
    q.Q1.Mean,
    q.Q4.Mean,
    q.Below6,
    q.Below12,
    q.Below18,
    st.DualAgreement,
    st.DualCoverage,
    100.0 * st.MisplacedVoxelFraction,
    volumeErrors.c_str(),
    validity.Valid() ? "valid" : "INVALID");
  std::printf("  steps (s): triangulation %.3f, label vote %.3f, repair %.3f, figures %.3f; "
              "relabelled %zu, local repairs %zu, fallback %zu, peeled %zu, rescued %zu\n",
    st.TriangulationSeconds,
    st.LabellingSeconds,
    st.RepairSeconds,
    st.MeasureSeconds,
    st.RelabelledTets,
    st.LocalRepairs,
    st.FallbackRepairs,
    st.PeeledSlivers,
    st.RescuedSites);
  if (!validity.Valid())
  {
    std::printf("  %s\n", validity.Summary().c_str());
  }
  std::fflush(stdout);
  return validity.Valid();
}

// Runs one case; the meshing time is the best of `repeat` runs (the machine is shared).
bool RunCase(const Case& c, int threads, int repeat)
{
  const voxeltet::LabelGrid grid = voxeltet::MakeVolume("sphere", c.Size);
  voxeltet::ClusteringParameters cp;
  cp.NumberOfClusters = c.Vertices;
  cp.NumberOfThreads = threads;
  voxeltet::Progress progress;
  auto start = std::chrono::steady_clock::now();
  const voxeltet::ClusteringResult clustering = voxeltet::DiscreteCVD(cp).Run(grid, {}, progress);
  const double clusteringSeconds = Seconds(start);
  if (clustering.Reason == voxeltet::StopReason::Error)
  {
    std::fprintf(stderr, "clustering failed: %s\n", clustering.Message.c_str());
    return false;
  }
  voxeltet::DualParameters dp;
  dp.NumberOfThreads = threads;
  voxeltet::DualResult result;
  double best = 1e300, bestCpu = 1e300;
  for (int r = 0; r < std::max(1, repeat); ++r)
  {
    // CPU time of all threads next to the wall time: on a shared machine the wall time also
    // counts the waits for a core.
    const std::clock_t cpu = std::clock();
    start = std::chrono::steady_clock::now();
    result =
      voxeltet::DualTetrahedralizer(dp).Run(grid, clustering.ClusterId, clustering.Sites, progress);
    best = std::min(best, Seconds(start));
    bestCpu = std::min(bestCpu, static_cast<double>(std::clock() - cpu) / CLOCKS_PER_SEC);
  }
  if (result.Reason != voxeltet::StopReason::Converged)
  {
    std::fprintf(stderr, "dual failed: %s\n", result.Message.c_str());
    return false;
  }
  return PrintRow(c, result, clusteringSeconds, best, bestCpu);
}
} // namespace

int main(int argc, char** argv)
{
  const char* usage = "usage: voxeltet-bench-dual [--threads T] [--repeat R]\n"
                      "the dual of the paper's three sphere cases, R runs each (default 3)\n";
  if (voxeltet::AskedForHelp(argc, argv, usage))
  {
    return 0;
  }
  if (argc % 2 == 0)
  {
    return voxeltet::BadUsage(usage, "an option without its value", argv[argc - 1]);
  }
  int threads = 0, repeat = 3;
  for (int a = 1; a + 1 < argc; a += 2)
  {
    const std::string option = argv[a];
    if (option == "--threads")
    {
      threads = std::atoi(argv[a + 1]);
    }
    else if (option == "--repeat")
    {
      repeat = std::atoi(argv[a + 1]);
    }
    else
    {
      return voxeltet::BadUsage(usage, "unknown option", option.c_str());
    }
  }
  std::printf("| input | vertices | tets | clustering (s) | meshing (s) | meshing CPU (s) | paper "
              "(s) | speed-up | "
              "min Q1 | mean Q1 | mean Q4 | <6 | <12 | <18 | dual agreement | dual coverage | "
              "misplaced voxels | volume error | CheckTetMesh |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  bool ok = true;
  for (const Case& c : Cases)
  {
    ok = RunCase(c, threads, repeat) && ok;
  }
  return ok ? 0 : 1;
}
