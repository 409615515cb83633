// voxeltet-bench-clustering: the clustering time of the paper's three cases (sphere of diameter
// 200 mm, uniform density): 50^3 -> 500, 100^3 -> 4000, 200^3 -> 36000 clusters (paper:
// 2.42 s, 34.13 s, 271.96 s). Each case runs in its own process (this program re-executes
// itself with --case), so that its peak RSS (VmHWM) is its own. Time is wall-clock time of
// DiscreteCVD::Run, CPU its user + system time over all threads (a loaded machine shows in the
// gap between the two).
// Usage: voxeltet-bench-clustering [--threads T] [--passes P] [--seed S]
#include "Clustering/DiscreteCVD.h"
#include "Common/SyntheticVolumes.h"
#include "StageUsage.h"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

namespace
{
struct Case
{
  int Size;
  int Clusters;
  double PaperSeconds;
};
const Case Cases[3] = { { 50, 500, 2.42 }, { 100, 4000, 34.13 }, { 200, 36000, 271.96 } };

// Peak resident set size of this process in bytes (VmHWM of /proc/self/status).
double PeakRss()
{
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
  {
    if (line.rfind("VmHWM:", 0) == 0)
    {
      return std::atof(line.c_str() + 6) * 1024.0;
    }
  }
  return 0;
}

int RunCase(int index, const voxeltet::ClusteringParameters& base)
{
  const Case& c = Cases[index];
  const voxeltet::LabelGrid grid = voxeltet::MakeVolume("sphere", c.Size);
  voxeltet::ClusteringParameters parameters = base;
  parameters.NumberOfClusters = c.Clusters;
  voxeltet::Progress progress;
  rusage before{};
  getrusage(RUSAGE_SELF, &before);
  const double cpuBefore = before.ru_utime.tv_sec + before.ru_stime.tv_sec +
                           1e-6 * (before.ru_utime.tv_usec + before.ru_stime.tv_usec);
  const auto start = std::chrono::steady_clock::now();
  const voxeltet::ClusteringResult result =
    voxeltet::DiscreteCVD(parameters).Run(grid, {}, progress);
  const double seconds =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double rss = PeakRss();
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const double cpu = usage.ru_utime.tv_sec + usage.ru_stime.tv_sec +
                     1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec) - cpuBefore;
  const double voxels = static_cast<double>(grid.Geometry.NumberOfVoxels());
  std::printf(
    "| %d^3 | %zu | %d | %zu | %.2f | %.2f | %.2f | %.1fx | %d | %s | %.6g | %.1f | %.1f |\n",
    c.Size,
    grid.NumberOfDomainVoxels(),
    c.Clusters,
    result.Sites.size(),
    seconds,
    cpu,
    c.PaperSeconds,
    c.PaperSeconds / seconds,
    result.NumberOfPasses,
    voxeltet::ToString(result.Reason),
    result.EnergyPerPass.empty() ? 0.0 : result.EnergyPerPass.back(),
    rss / (1024.0 * 1024.0),
    rss / voxels);
  std::fflush(stdout);
  return result.Reason == voxeltet::StopReason::Error ? 1 : 0;
}
} // namespace

int main(int argc, char** argv)
{
  const char* usage = "usage: voxeltet-bench-clustering [--threads T] [--passes P] [--seed S]\n"
                      "the clustering of the paper's three sphere cases (50^3, 100^3, 200^3)\n";
  if (voxeltet::AskedForHelp(argc, argv, usage))
  {
    return 0;
  }
  if (argc % 2 == 0)
  {
    return voxeltet::BadUsage(usage, "an option without its value", argv[argc - 1]);
  }
  voxeltet::ClusteringParameters parameters;
  int onlyCase = -1;
  std::vector<std::string> forwarded;
  for (int a = 1; a + 1 < argc; a += 2)
  {
    const std::string option = argv[a];
    const std::string value = argv[a + 1];
    if (option == "--threads")
    {
      parameters.NumberOfThreads = std::atoi(value.c_str());
    }
    else if (option == "--passes")
    {
      parameters.MaximumNumberOfPasses = std::atoi(value.c_str());
    }
    else if (option == "--seed")
    {
      parameters.Seed = static_cast<std::uint32_t>(std::strtoul(value.c_str(), nullptr, 10));
    }
    else if (option == "--case")
    {
      onlyCase = std::atoi(value.c_str());
      continue;
    }
    else
    {
      return voxeltet::BadUsage(usage, "unknown option", option.c_str());
    }
    forwarded.push_back(option);
    forwarded.push_back(value);
  }
  if (onlyCase >= 0 && onlyCase < 3)
  {
    return RunCase(onlyCase, parameters);
  }
  std::printf("| input | domain voxels | N | sites | time (s) | CPU (s) | paper (s) | speed-up | "
              "passes | stop | final energy (mm^5) | peak RSS (MiB) | bytes/voxel |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::fflush(stdout);
  int failures = 0;
  for (int index = 0; index < 3; ++index)
  {
    const pid_t pid = fork();
    if (pid == 0)
    {
      std::vector<std::string> args{ argv[0], "--case", std::to_string(index) };
      args.insert(args.end(), forwarded.begin(), forwarded.end());
      std::vector<char*> raw;
      for (std::string& s : args)
      {
        raw.push_back(s.data());
      }
      raw.push_back(nullptr);
      execv("/proc/self/exe", raw.data());
      std::perror("execv");
      _exit(127);
    }
    int status = 0;
    waitpid(pid, &status, 0);
    failures += !(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  }
  return failures == 0 ? 0 : 1;
}
