// voxeltet-bench-density: time and peak memory of the Density stage core (distance
// transform, medial axis, local feature size, sizing field, density) on synthetic volumes,
// then of vtkVoxelMedialAxisDensity through the pipeline (the adapter's conversion and copies
// on top of the core). Usage: voxeltet-bench-density [threads] [volume n ...]; default: sphere
// and dumbbell at 100 and 200. Each case runs in its own child process so that VmHWM is that
// case's peak. The timed region is the core's Run (the filter's Update) only: building the
// synthetic volume is not in it. Per-phase times and page faults go to stderr.
#include "Common/SyntheticVolumes.h"
#include "Density/MedialAxisDensity.h"
#include "StageUsage.h"
#include "vtkVoxelMedialAxisDensity.h"

#include <vtkImageData.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

namespace
{
/// CPU time (user + system, all threads) of this process so far, in seconds.
double CpuSeconds()
{
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_utime.tv_sec + usage.ru_stime.tv_sec +
         1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

/// A line of /proc/self/status in MiB: VmHWM (peak resident memory) or VmRSS (resident now).
double StatusMiB(const char* key)
{
  std::ifstream status("/proc/self/status");
  std::string line;
  const std::string prefix = std::string(key) + ":";
  while (std::getline(status, line))
  {
    if (line.rfind(prefix, 0) == 0)
    {
      return std::atof(line.c_str() + prefix.size()) / 1024.0;
    }
  }
  return -1;
}

/// Memory the run added on top of what was resident before it, in bytes per voxel.
double BytesPerVoxel(double residentBefore, std::size_t voxels)
{
  return (StatusMiB("VmHWM") - residentBefore) * 1048576.0 / double(voxels);
}

/// Minor page faults of this process so far: first touches of fresh memory, which are
/// expensive on this virtual machine (several microseconds per 4 KiB page).
long MinorFaults()
{
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_minflt;
}

/// Records the wall time of each phase the core reports (a phase ends when the next begins).
class PhaseTimer : public voxeltet::Progress
{
public:
  void Report(double, const char* phase) override
  {
    const auto now = std::chrono::steady_clock::now();
    if (!this->Names.empty() && this->Names.back() == phase)
    {
      return;
    }
    this->Close(now);
    this->Names.emplace_back(phase);
    this->Begin = now;
    this->BeginFaults = MinorFaults();
    this->BeginCpu = CpuSeconds();
  }
  void Close(std::chrono::steady_clock::time_point now)
  {
    if (!this->Names.empty() && this->Seconds.size() < this->Names.size())
    {
      this->Seconds.push_back(std::chrono::duration<double>(now - this->Begin).count());
      this->Faults.push_back(MinorFaults() - this->BeginFaults);
      this->Cpu.push_back(CpuSeconds() - this->BeginCpu);
    }
  }
  std::vector<std::string> Names;
  std::vector<double> Seconds;
  std::vector<long> Faults;
  std::vector<double> Cpu;

private:
  std::chrono::steady_clock::time_point Begin;
  long BeginFaults = 0;
  double BeginCpu = 0;
};

int RunCase(const std::string& volume, int n, int threads)
{
  const voxeltet::LabelGrid grid = voxeltet::MakeVolume(volume, n);
  const double resident = StatusMiB("VmRSS");
  voxeltet::MedialAxisDensityParameters parameters;
  parameters.NumberOfThreads = threads;
  PhaseTimer progress;
  const double cpuStart = CpuSeconds();
  const auto start = std::chrono::steady_clock::now();
  const voxeltet::MedialAxisDensityResult result =
    voxeltet::MedialAxisDensity(parameters).Run(grid, {}, progress);
  const double seconds =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double cpu = CpuSeconds() - cpuStart;
  progress.Close(std::chrono::steady_clock::now());
  if (result.Reason != voxeltet::StopReason::Converged)
  {
    std::fprintf(stderr, "%s %d: %s\n", volume.c_str(), n, result.Message.c_str());
    return 1;
  }
  const std::size_t voxels = grid.Geometry.NumberOfVoxels();
  std::printf("| %-9s | %4d^3 | %9zu | %7d | %8.3f | %7.3f | %9.1f | %9.1f | %7.1f | %8zu | "
              "%6d |\n",
    volume.c_str(),
    n,
    voxels,
    threads,
    seconds,
    cpu,
    resident,
    StatusMiB("VmHWM"),
    BytesPerVoxel(resident, voxels),
    result.NumberOfMedialVoxels,
    result.NumberOfSizingRounds);
  std::string phases;
  for (std::size_t i = 0; i < progress.Names.size(); ++i)
  {
    char text[128];
    std::snprintf(text,
      sizeof text,
      "%s%s %.3f (CPU %.3f, %ld faults)",
      i ? ", " : "",
      progress.Names[i].c_str(),
      progress.Seconds[i],
      progress.Cpu[i],
      progress.Faults[i]);
    phases += text;
  }
  std::fprintf(stderr, "  %s %d phases (s): %s\n", volume.c_str(), n, phases.c_str());
  std::fflush(stdout);
  return 0;
}

/// The same case through vtkVoxelMedialAxisDensity: int labels as point data, Update timed.
int RunFilterCase(const std::string& volume, int n, int threads)
{
  vtkNew<vtkImageData> image;
  std::size_t voxels = 0;
  {
    const voxeltet::LabelGrid grid = voxeltet::MakeVolume(volume, n);
    const auto& g = grid.Geometry;
    voxels = g.NumberOfVoxels();
    image->SetDimensions(g.Dims[0], g.Dims[1], g.Dims[2]);
    image->SetSpacing(g.Spacing[0], g.Spacing[1], g.Spacing[2]);
    image->SetOrigin(g.Origin[0], g.Origin[1], g.Origin[2]);
    const std::vector<std::int32_t> raw = voxeltet::RawLabels(grid);
    vtkNew<vtkIntArray> labels;
    labels->SetName("Labels");
    labels->SetNumberOfValues(static_cast<vtkIdType>(raw.size()));
    std::copy(raw.begin(), raw.end(), labels->GetPointer(0));
    image->GetPointData()->SetScalars(labels);
  }
  vtkNew<vtkVoxelMedialAxisDensity> filter;
  filter->SetNumberOfThreads(threads);
  filter->SetInputData(image);
  const double resident = StatusMiB("VmRSS");
  const double cpuStart = CpuSeconds();
  const auto start = std::chrono::steady_clock::now();
  filter->Update();
  const double seconds =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double cpu = CpuSeconds() - cpuStart;
  if (!filter->GetOutput()->GetPointData()->GetArray("Density"))
  {
    std::fprintf(stderr, "%s %d: the filter wrote no density\n", volume.c_str(), n);
    return 1;
  }
  std::printf("| %-9s | %4d^3 | %7d | %8.3f | %7.3f | %9.1f | %9.1f | %7.1f |\n",
    volume.c_str(),
    n,
    threads,
    seconds,
    cpu,
    resident,
    StatusMiB("VmHWM"),
    BytesPerVoxel(resident, voxels));
  std::fflush(stdout);
  return 0;
}

/// Runs each case in a child process; the number of failed cases.
template<typename Case>
int RunAll(const std::vector<std::pair<std::string, int>>& cases, int threads, Case&& run)
{
  int failures = 0;
  for (const auto& c : cases)
  {
    std::fflush(stdout);
    const pid_t child = fork();
    if (child == 0)
    {
      _exit(run(c.first, c.second, threads));
    }
    int status = 0;
    waitpid(child, &status, 0);
    failures += WIFEXITED(status) && WEXITSTATUS(status) == 0 ? 0 : 1;
  }
  return failures;
}
} // namespace

int main(int argc, char** argv)
{
  const char* usage = "usage: voxeltet-bench-density [THREADS [VOLUME SIZE ...]]\n"
                      "VOLUME: a synthetic volume (sphere, dumbbell, ...), SIZE its edge in "
                      "voxels; default: sphere and dumbbell at 100 and 200\n";
  if (voxeltet::AskedForHelp(argc, argv, usage))
  {
    return 0;
  }
  if (argc > 2 && argc % 2 == 1)
  {
    return voxeltet::BadUsage(usage, "a volume without its size", argv[argc - 1]);
  }
  const int threads = argc > 1 ? std::atoi(argv[1]) : 0;
  std::vector<std::pair<std::string, int>> cases;
  for (int a = 2; a + 1 < argc; a += 2)
  {
    cases.emplace_back(argv[a], std::atoi(argv[a + 1]));
  }
  if (cases.empty())
  {
    cases = { { "sphere", 100 }, { "dumbbell", 100 }, { "sphere", 200 }, { "dumbbell", 200 } };
  }
  // Wall time, CPU time of all threads (on a loaded machine the wall time mostly waits), the
  // resident memory before the run (the input volume), the peak, and the peak's growth over
  // the input in bytes per voxel.
  std::printf("Core (MedialAxisDensity::Run):\n\n| volume    | size   | voxels    | threads | "
              "wall (s) | CPU (s) | input MiB | peak MiB  | B/voxel | medial   | rounds |\n"
              "|---|---|---|---|---|---|---|---|---|---|---|\n");
  int failures = RunAll(cases, threads, RunCase);
  std::printf("\nThrough the pipeline (vtkVoxelMedialAxisDensity::Update, int point labels; "
              "the output holds the five arrays):\n\n| volume    | size   | threads | "
              "wall (s) | CPU (s) | input MiB | peak MiB  | B/voxel |\n"
              "|---|---|---|---|---|---|---|---|\n");
  failures += RunAll(cases, threads, RunFilterCase);
  return failures == 0 ? 0 : 1;
}
