// voxeltet-benchmark: the side-by-side benchmark of issue 7. For each case it generates the
// volume, runs every mesher in a child process of its own (VoxelTet's four cores through
// voxeltet-bench-pipeline, CGAL Mesh_3 with and without perturb/exude, TetGen on a VTK surface),
// takes the peak memory of that process (its VmHWM, which TetGen's peer combines with
// tetgen's), reads the mesh back and measures it (MeshMeasures.h, FemPoisson.h).
// It prints markdown tables (also <out>/results.md), writes <out>/results.csv and the per-tet
// qualities <out>/qualities.csv for plot_quality.py. Not part of ctest: Benchmarks/benchmark.sh.
// The real-data cases (RealData.h: the atlases, the CT-like volume, the liver) run the voxeltet
// CLI against CGAL Mesh_3 with perturb + exude, alternately (--repeat R), and add the image
// agreement and the dihedral-angle histograms.
#include "BenchmarkIO.h"
#include "FemPoisson.h"
#include "MarkdownTable.h"
#include "MeshMeasures.h"
#include "RealData.h"

#include "Common/SyntheticVolumes.h"

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace
{
using voxeltet::Fixed;
using voxeltet::MarkdownHeader;
using voxeltet::MarkdownRow;

struct Case
{
  std::string Name, Volume;
  int Size;
  long TargetVertices;
  bool Peers;  // the 512^3 scale case is VoxelTet only
  bool Sphere; // exact surface known: Hausdorff distance and the FEM solve
  /// Real data: the image's name (RealData.h); Volume becomes its .vti when the case runs.
  std::string Image = "";
};

const std::vector<Case>& AllCases()
{
  static const std::vector<Case> cases = { { "sphere-50", "sphere", 50, 500, true, true },
    { "sphere-100", "sphere", 100, 4000, true, true },
    { "sphere-200", "sphere", 200, 36000, true, true },
    { "two-materials-100", "two-materials", 100, 8000, true, false },
    { "dumbbell-200", "dumbbell", 200, 20000, true, false },
    { "phantom-512", "blobs", 512, 1000000, false, false } };
  static const std::vector<Case> all = []
  {
    std::vector<Case> list = cases;
    for (const auto& image : voxeltet::RealImageNames())
      for (const long n : { 5000L, 20000L, 50000L })
        list.push_back({ image + "-" + std::to_string(n), "", 0, n, true, false, image });
    return list;
  }();
  return all;
}

/// Names that stand for several cases: the synthetic set (the default), the atlases or all the
/// real data at one vertex count or at all, and the one-minute check.
std::vector<std::string> ExpandCases(const std::string& name)
{
  std::vector<std::string> out;
  const std::vector<std::string> atlases = { "aal", "harvardoxford", "jhu-1mm", "jhu-2mm" };
  const std::vector<std::string> others = {
    "brodmann", "aicha", "jhu189", "natbrainlab", "inia19"
  };
  auto add = [&](const std::vector<std::string>& images, const std::string& n)
  {
    for (const auto& image : images)
      out.push_back(image + "-" + n);
  };
  for (const std::string n : { "5000", "20000", "50000" })
  {
    if (name == "atlases-" + n || name == "atlases")
      add(atlases, n);
    if (name == "other-atlases-" + n || name == "other-atlases")
      add(others, n);
    if (name == "realdata-" + n || name == "realdata")
      add(voxeltet::RealImageNames(), n);
  }
  if (name == "synthetic")
    out = {
      "sphere-50", "sphere-100", "sphere-200", "two-materials-100", "dumbbell-200", "phantom-512"
    };
  else if (name == "quick")
    out = { "jhu-2mm-5000" };
  if (out.empty())
    out.push_back(name);
  return out;
}

const std::vector<std::string> Meshers = { "voxeltet", "cgal", "cgal-opt", "tetgen" };

struct Settings
{
  std::vector<Case> Cases;
  std::vector<std::string> Meshers = ::Meshers;
  std::string Out = "benchmark";
  std::string Tools; // folder of voxeltet, voxeltet-volumes and the peers
  std::string TetGen = "tetgen";
  int Repeat = 1; // alternating runs of every mesher: time and peak memory are their medians
};

struct ChildRun
{
  bool Started = false;
  int ExitCode = -1;
  double Seconds = 0;
  long PeakKiB = 0;
  std::vector<std::string> Lines;
  std::map<std::string, std::string> Results; // the RESULT key value lines
};

/// Runs argv[0] with stdout and stderr into logPath; waits, measures time and max RSS.
ChildRun RunChild(const std::vector<std::string>& argv, const std::string& logPath)
{
  ChildRun run;
  std::vector<char*> args;
  for (const auto& a : argv)
    args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const double start = voxeltet::Now();
  const pid_t pid = fork();
  if (pid == 0)
  {
    const int fd = open(logPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0)
    {
      dup2(fd, 1);
      dup2(fd, 2);
    }
    execv(args[0], args.data());
    _exit(127);
  }
  int status = 0;
  struct rusage usage;
  if (pid < 0 || wait4(pid, &status, 0, &usage) != pid)
    return run;
  run.Started = true;
  run.Seconds = voxeltet::Now() - start;
  run.PeakKiB = usage.ru_maxrss;
  run.ExitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  std::ifstream log(logPath);
  std::string line;
  while (std::getline(log, line))
  {
    run.Lines.push_back(line);
    if (line.rfind("RESULT ", 0) == 0)
    {
      const auto space = line.find(' ', 7);
      run.Results[line.substr(7, space - 7)] =
        space == std::string::npos ? "" : line.substr(space + 1);
    }
  }
  return run;
}

double ResultValue(const ChildRun& run, const std::string& key)
{
  const auto it = run.Results.find(key);
  return it == run.Results.end() ? 0.0 : std::atof(it->second.c_str());
}

struct Row
{
  std::string CaseName, Mesher;
  long Target = 0;
  bool Available = false;
  std::string Note; // why the row is n/a
  std::vector<std::pair<std::string, double>> Stages;
  std::vector<std::pair<std::string, double>> StagePeaks; // the CLI's, MiB (last run)
  double Total = 0;
  long PeakKiB = 0;
  voxeltet::MeshMeasurements Measures;
  std::vector<voxeltet::TetQualities> PerTet;
  bool HasFem = false;
  voxeltet::PoissonResult Fem;
  std::vector<double> Times; // each run's Total
  std::vector<long> Peaks;   // each run's PeakKiB
  // Real data only:
  bool RealData = false;
  voxeltet::MeshLabelAgreement Agreement;
  std::vector<std::size_t> Histogram;
  std::size_t ImageVoxels = 0;
  std::string ImageText;
};

template<typename T>
T Median(std::vector<T> v)
{
  if (v.empty())
    return T{};
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : (v[v.size() / 2 - 1] + v[v.size() / 2]) / 2;
}

bool Exists(const std::string& path)
{
  struct stat s;
  return stat(path.c_str(), &s) == 0;
}

std::string LastLines(const ChildRun& run)
{
  std::string text;
  for (std::size_t k = run.Lines.size() > 3 ? run.Lines.size() - 3 : 0; k < run.Lines.size(); ++k)
    text += (text.empty() ? "" : " / ") + run.Lines[k];
  return text.empty() ? "exit code " + std::to_string(run.ExitCode) : text;
}

/// Whether this build has the VoxelTet pipeline runner (voxeltet-bench-pipeline).
bool VoxelTetComplete(const Settings& s, std::string& why)
{
  why = Exists(s.Tools + "/voxeltet-bench-pipeline") ? "" : "voxeltet-bench-pipeline not built";
  return why.empty();
}

/// Starts one mesher on one case (its output: base + ".vtu", its log: base + ".log") and
/// waits for it; stages: the stage times it printed.
ChildRun LaunchMesher(const Settings& s,
  const Case& c,
  const std::string& mesher,
  double cgalSize,
  const std::string& base,
  std::vector<std::pair<std::string, double>>& stages,
  std::vector<std::pair<std::string, double>>& stagePeaks)
{
  const std::string vtu = base + ".vtu";
  ChildRun run;
  if (mesher == "voxeltet" && !c.Image.empty())
  {
    // The installed program, default parameters; its stages print "name: seconds s" and
    // optionally " (cpu seconds s), peak memory M MiB".
    run = RunChild(
      { s.Tools + "/voxeltet", c.Volume, "-n", std::to_string(c.TargetVertices), "-o", vtu, "-q" },
      base + ".log");
    for (const auto& line : run.Lines)
    {
      std::string stage;
      double seconds = 0, peak = -1;
      if (voxeltet::ParseStageTime(line, stage, seconds, &peak))
      {
        stages.emplace_back(stage, seconds);
        if (peak >= 0)
          stagePeaks.emplace_back(stage, peak);
      }
    }
  }
  else if (mesher == "voxeltet")
  {
    run = RunChild({ s.Tools + "/voxeltet-bench-pipeline",
                     "--volume",
                     c.Volume,
                     "--size",
                     std::to_string(c.Size),
                     "--target-vertices",
                     std::to_string(c.TargetVertices),
                     "--output",
                     vtu },
      base + ".log");
    for (const char* stage : { "density", "clustering", "dual", "flips" })
      stages.emplace_back(stage, ResultValue(run, std::string("time_") + stage));
  }
  else if (mesher == "tetgen")
  {
    run = RunChild({ s.Tools + "/voxeltet-peer-tetgen",
                     "--volume",
                     c.Volume,
                     "--size",
                     std::to_string(c.Size),
                     "--target-vertices",
                     std::to_string(c.TargetVertices),
                     "--work",
                     base,
                     "--output",
                     vtu,
                     "--tetgen",
                     s.TetGen },
      base + ".log");
    stages = { { "surface", ResultValue(run, "time_surface") },
      { "tetgen", ResultValue(run, "time_tetgen") } };
  }
  else
  {
    char size[64];
    std::snprintf(size, sizeof(size), "%.9g", cgalSize);
    run = RunChild({ s.Tools + "/voxeltet-peer-cgal",
                     "--volume",
                     c.Volume,
                     "--size",
                     std::to_string(c.Size),
                     "--mesh-size",
                     size,
                     "--optimize",
                     mesher == "cgal-opt" ? "on" : "off",
                     "--output",
                     vtu },
      base + ".log");
    stages = { { "mesh_3", ResultValue(run, "time_mesh") } };
  }
  return run;
}

/// Runs one mesher on one case into `mesh`; fills the row's time, memory and stages.
bool RunMesher(const Settings& s,
  const Case& c,
  const std::string& mesher,
  double cgalSize,
  Row& row)
{
  const std::string base = s.Out + "/" + c.Name + "-" + mesher;
  const std::string vtu = base + ".vtu";
  row.Stages.clear();
  row.StagePeaks.clear();
  row.Total = 0;
  const ChildRun run = LaunchMesher(s, c, mesher, cgalSize, base, row.Stages, row.StagePeaks);
  if (!run.Started || run.ExitCode != 0 || !Exists(vtu))
  {
    row.Note = mesher + " failed: " + LastLines(run);
    return false;
  }
  // The child's own VmHWM (after exec): the runners' peak_kib, the CLI's last stage peak. wait4's
  // ru_maxrss is at least this driver's resident size at the fork (which grows with the meshes
  // it measured: 191 MiB for the small images after the CT cases), the fallback only.
  row.PeakKiB =
    run.Results.count("peak_kib") ? static_cast<long>(ResultValue(run, "peak_kib")) : run.PeakKiB;
  if (!row.StagePeaks.empty())
  {
    double mib = 0;
    for (const auto& stage : row.StagePeaks)
      mib = std::max(mib, stage.second);
    row.PeakKiB = static_cast<long>(mib * 1024.0);
  }
  for (const auto& st : row.Stages)
    row.Total += st.second;
  row.Times.push_back(row.Total);
  row.Peaks.push_back(row.PeakKiB);
  return true;
}

/// Reads the mesh back and measures it; the FEM solve on the sphere cases.
void MeasureRow(const Settings& s, const Case& c, const voxeltet::LabelGrid& grid, Row& row)
{
  voxeltet::TetMesh mesh;
  std::vector<long long> labels;
  std::string error;
  if (!voxeltet::ReadTetMesh(s.Out + "/" + c.Name + "-" + row.Mesher + ".vtu", mesh, labels, error))
  {
    row.Available = false;
    row.Note = error;
    return;
  }
  voxeltet::MatchMaterials(mesh, labels, grid);
  row.Measures = voxeltet::MeasureMesh(mesh, grid, c.Sphere ? 100.0 : 0.0, { 0, 0, 0 });
  if (row.RealData)
  {
    row.Agreement = voxeltet::MeasureLabelAgreement(grid, mesh, 0);
    row.Histogram = voxeltet::DihedralHistogram(mesh);
  }
  if (c.Peers)
    for (const auto& t : mesh.Tets)
    {
      const auto& P = mesh.Points;
      row.PerTet.push_back(voxeltet::ComputeQualities(P[t[0]], P[t[1]], P[t[2]], P[t[3]]));
    }
  if (c.Sphere)
  {
    voxeltet::PoissonParameters fem;
    fem.Radius = 100.0;
    row.Fem = voxeltet::SolvePoisson(mesh, fem);
    row.HasFem = true;
  }
}

/// The CGAL mesh size for the case's vertex count (voxeltet-peer-cgal --target-vertices).
double SearchCgalSize(const Settings& s, const Case& c, std::string& note)
{
  const ChildRun run = RunChild({ s.Tools + "/voxeltet-peer-cgal",
                                  "--volume",
                                  c.Volume,
                                  "--size",
                                  std::to_string(c.Size),
                                  "--target-vertices",
                                  std::to_string(c.TargetVertices) },
    s.Out + "/" + c.Name + "-cgal-search.log");
  const double size = ResultValue(run, "mesh_size");
  if (run.ExitCode != 0 || size <= 0)
    note = "cgal search failed: " + LastLines(run);
  return size;
}

std::string Scientific(double v)
{
  char text[64];
  std::snprintf(text, sizeof(text), "%.3e", v);
  return text;
}

std::string StageText(const Row& r)
{
  std::string text;
  for (const auto& st : r.Stages)
    text += (text.empty() ? "" : " + ") + st.first + " " + Fixed(st.second, 2);
  return text;
}

std::string SizeTable(const std::vector<Row>& rows)
{
  std::string t = MarkdownHeader({ "case",
    "mesher",
    "vertices (target)",
    "tets",
    "time s",
    "stages s",
    "peak MiB",
    "bytes / image voxel",
    "valid" });
  for (const auto& r : rows)
  {
    if (!r.Available)
    {
      t += MarkdownRow({ r.CaseName,
        r.Mesher,
        "n/a (" + std::to_string(r.Target) + ")",
        "n/a",
        "n/a",
        r.Note,
        "n/a",
        "n/a",
        "n/a" });
      continue;
    }
    const auto& m = r.Measures;
    const double off = 100.0 * (static_cast<double>(m.Vertices) - r.Target) / r.Target;
    t += MarkdownRow({ r.CaseName,
      r.Mesher,
      std::to_string(m.Vertices) + " (" + std::to_string(r.Target) + ", " + (off >= 0 ? "+" : "") +
        Fixed(off, 1) + " %)",
      std::to_string(m.Tets),
      Fixed(r.Total, 2),
      StageText(r),
      Fixed(r.PeakKiB / 1024.0, 0),
      r.ImageVoxels > 0 ? Fixed(1024.0 * r.PeakKiB / static_cast<double>(r.ImageVoxels), 1) : "-",
      m.Validity.Valid() ? "yes" : "NO: " + m.Validity.Summary() });
  }
  return t;
}

std::string QualityTable(const std::vector<Row>& rows)
{
  std::string t = MarkdownHeader({ "case",
    "mesher",
    "Q1 min / mean / P1 (deg)",
    "Q2 max / mean",
    "Q3 min / mean / P1",
    "Q4 min / mean / P1",
    "Q1 < 6 / 12 / 18" });
  for (const auto& r : rows)
  {
    if (!r.Available)
      continue;
    const auto& q = r.Measures.Quality;
    auto three = [](const voxeltet::MeasureStats& s, int d)
    { return Fixed(s.Min, d) + " / " + Fixed(s.Mean, d) + " / " + Fixed(s.P1, d); };
    t += MarkdownRow({ r.CaseName,
      r.Mesher,
      three(q.Q1, 2),
      Fixed(q.Q2.Max, 2) + " / " + Fixed(q.Q2.Mean, 2),
      three(q.Q3, 3),
      three(q.Q4, 3),
      std::to_string(q.Below6) + " / " + std::to_string(q.Below12) + " / " +
        std::to_string(q.Below18) });
  }
  return t;
}

std::string AccuracyTable(const std::vector<Row>& rows)
{
  std::string t = MarkdownHeader({ "case",
    "mesher",
    "Hausdorff % diag",
    "volume error % per material",
    "CG iterations",
    "L2 error (relative)" });
  for (const auto& r : rows)
  {
    if (!r.Available)
      continue;
    const auto& m = r.Measures;
    std::string volume;
    for (const double e : m.VolumeErrorPercent)
      volume += (volume.empty() ? "" : " / ") + std::string(e >= 0 ? "+" : "") + Fixed(e, 3);
    const bool fem = r.HasFem && r.Fem.Converged;
    t += MarkdownRow({ r.CaseName,
      r.Mesher,
      m.HasSphere ? Fixed(m.HausdorffPercent, 3) : "-",
      volume,
      r.HasFem ? (fem ? std::to_string(r.Fem.Iterations) : "not converged") : "-",
      fem ? Scientific(r.Fem.RelativeL2Error) : "-" });
  }
  return t;
}

/// Peer / VoxelTet for the figures where VoxelTet exists in the same case.
std::string RatioTable(const std::vector<Row>& rows)
{
  std::string t = MarkdownHeader({ "case",
    "peer",
    "time",
    "peak memory",
    "Q1 min",
    "Q4 mean",
    "Hausdorff",
    "CG iterations",
    "L2 error" });
  for (const auto& base : rows)
  {
    if (base.Mesher != "voxeltet" || !base.Available)
      continue;
    for (const auto& r : rows)
    {
      if (r.CaseName != base.CaseName || r.Mesher == "voxeltet" || !r.Available)
        continue;
      auto ratio = [](double a, double b) { return b != 0 ? Fixed(a / b, 2) : "-"; };
      const auto &q = r.Measures.Quality, &q0 = base.Measures.Quality;
      const bool fem = r.HasFem && base.HasFem;
      t += MarkdownRow({ r.CaseName,
        r.Mesher,
        ratio(r.Total, base.Total),
        ratio(r.PeakKiB, base.PeakKiB),
        ratio(q.Q1.Min, q0.Q1.Min),
        ratio(q.Q4.Mean, q0.Q4.Mean),
        r.Measures.HasSphere ? ratio(r.Measures.HausdorffPercent, base.Measures.HausdorffPercent)
                             : "-",
        fem ? ratio(r.Fem.Iterations, base.Fem.Iterations) : "-",
        fem ? ratio(r.Fem.RelativeL2Error, base.Fem.RelativeL2Error) : "-" });
    }
  }
  return t.find('\n', t.find('\n') + 1) + 1 == t.size() ? "" : t;
}

void WriteResultsCsv(const std::string& path, const std::vector<Row>& rows)
{
  std::ofstream out(path);
  out << "case,mesher,available,target,vertices,tets,time_s,peak_mib,valid,q1_min,q1_mean,"
         "q1_p1,q2_max,q2_mean,q3_min,q3_mean,q3_p1,q4_min,q4_mean,q4_p1,below6,below12,"
         "below18,hausdorff_percent,max_abs_volume_error_percent,cg_iterations,l2_error,"
         "l2_relative,misclassified,median_volume_error,runs,bytes_per_voxel\n";
  for (const auto& r : rows)
  {
    const auto& m = r.Measures;
    const auto& q = m.Quality;
    out << r.CaseName << "," << r.Mesher << "," << (r.Available ? 1 : 0) << "," << r.Target << ","
        << m.Vertices << "," << m.Tets << "," << r.Total << "," << r.PeakKiB / 1024.0 << ","
        << (m.Validity.Valid() ? 1 : 0) << "," << q.Q1.Min << "," << q.Q1.Mean << "," << q.Q1.P1
        << "," << q.Q2.Max << "," << q.Q2.Mean << "," << q.Q3.Min << "," << q.Q3.Mean << ","
        << q.Q3.P1 << "," << q.Q4.Min << "," << q.Q4.Mean << "," << q.Q4.P1 << "," << q.Below6
        << "," << q.Below12 << "," << q.Below18 << "," << (m.HasSphere ? m.HausdorffPercent : -1)
        << "," << m.MaxAbsVolumeErrorPercent << "," << (r.HasFem ? r.Fem.Iterations : -1) << ","
        << (r.HasFem ? r.Fem.L2Error : -1) << "," << (r.HasFem ? r.Fem.RelativeL2Error : -1) << ","
        << (r.RealData ? r.Agreement.Misclassification : -1) << ","
        << (r.RealData ? r.Agreement.MedianVolumeError : -1) << "," << r.Times.size()
        << ","
        // The peak per image voxel (issue 14's measure); -1 where the image is not known.
        << (r.ImageVoxels > 0 ? 1024.0 * r.PeakKiB / static_cast<double>(r.ImageVoxels) : -1)
        << "\n";
  }
}

void AppendQualitiesCsv(std::ofstream& out, const Row& r)
{
  for (const auto& t : r.PerTet)
    out << r.CaseName << "," << r.Mesher << "," << t.MinDihedral << "," << t.MaxDihedral << ","
        << t.RadiusRatio << "," << t.MeanRatio << "\n";
}

std::vector<std::string> Split(const std::string& list)
{
  std::vector<std::string> out;
  std::stringstream in(list);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty())
      out.push_back(item);
  return out;
}

bool ParseSettings(int argc, char* argv[], Settings& s, std::string& error)
{
  std::vector<std::string> cases = ExpandCases("synthetic");
  for (int a = 1; a < argc; ++a)
  {
    const std::string key = argv[a];
    if (a + 1 >= argc)
    {
      error = "option " + key + " needs a value";
      return false;
    }
    const std::string value = argv[++a];
    if (key == "--cases")
    {
      cases.clear();
      for (const auto& name : Split(value))
        for (const auto& one : ExpandCases(name))
          cases.push_back(one);
    }
    else if (key == "--meshers")
      s.Meshers = Split(value);
    else if (key == "--out")
      s.Out = value;
    else if (key == "--tools")
      s.Tools = value;
    else if (key == "--tetgen")
      s.TetGen = value;
    else if (key == "--repeat")
      s.Repeat = std::max(1, std::atoi(value.c_str()));
    else
    {
      error = "unknown option " + key;
      return false;
    }
  }
  for (const auto& name : cases)
  {
    const auto it = std::find_if(
      AllCases().begin(), AllCases().end(), [&](const Case& c) { return c.Name == name; });
    if (it == AllCases().end())
    {
      error = "unknown case " + name;
      return false;
    }
    s.Cases.push_back(*it);
  }
  for (const auto& m : s.Meshers)
    if (std::find(Meshers.begin(), Meshers.end(), m) == Meshers.end())
    {
      error = "unknown mesher " + m;
      return false;
    }
  return true;
}

/// Why a mesher does not run on the case ("" when it does).
std::string SkipNote(const Case& c,
  const std::string& mesher,
  bool voxeltetComplete,
  const std::string& voxeltetWhy)
{
  if (mesher == "voxeltet" && c.Image.empty() && !voxeltetComplete)
    return voxeltetWhy;
  if (mesher != "voxeltet" && !c.Peers)
    return "peers skipped on the scale case";
  if (!c.Image.empty() && mesher != "voxeltet" && mesher != "cgal-opt")
    return "the real-data cases compare voxeltet and cgal-opt";
  return "";
}

/// All meshers on one case: s.Repeat rounds, each running the meshers in the order of s.Meshers
/// (alternating runs), then the last meshes measured. The volume is loaded after the runs, so
/// that the driver is small when it forks a mesher.
std::vector<Row> RunCase(const Settings& s,
  Case c,
  bool voxeltetComplete,
  const std::string& voxeltetWhy)
{
  std::vector<Row> rows;
  std::string prepared;
  if (!c.Image.empty() && !voxeltet::PrepareRealImage(c.Image, s.Out, c.Volume, prepared))
    std::cerr << "[benchmark] " << c.Name << ": " << prepared << std::endl;
  for (const auto& mesher : s.Meshers)
  {
    Row row;
    row.CaseName = c.Name;
    row.Mesher = mesher;
    row.Target = c.TargetVertices;
    row.RealData = !c.Image.empty();
    row.Note = prepared.empty() ? SkipNote(c, mesher, voxeltetComplete, voxeltetWhy) : prepared;
    rows.push_back(std::move(row));
  }
  double cgalSize = 0;
  std::string cgalNote;
  std::vector<bool> failed(rows.size(), false);
  for (int round = 0; round < s.Repeat; ++round)
    for (std::size_t k = 0; k < rows.size(); ++k)
    {
      Row& row = rows[k];
      if (!row.Note.empty() || failed[k])
        continue;
      std::cerr << "[benchmark] " << c.Name << " " << row.Mesher << " run " << round + 1 << "/"
                << s.Repeat << std::endl;
      if (row.Mesher.rfind("cgal", 0) == 0 && cgalSize <= 0 && cgalNote.empty())
        cgalSize = SearchCgalSize(s, c, cgalNote);
      if (row.Mesher.rfind("cgal", 0) == 0 && cgalSize <= 0)
        row.Note = cgalNote;
      else if (!RunMesher(s, c, row.Mesher, cgalSize, row))
        failed[k] = true;
    }
  bool any = false;
  for (std::size_t k = 0; k < rows.size(); ++k)
  {
    rows[k].Available = rows[k].Note.empty() && !failed[k] && !rows[k].Times.empty();
    any = any || rows[k].Available;
  }
  if (!any)
    return rows;
  voxeltet::LabelGrid grid;
  std::string error;
  if (!voxeltet::LoadVolume(c.Volume, c.Size, grid, error))
  {
    for (auto& row : rows)
      if (row.Available)
        row.Available = false, row.Note = error;
    return rows;
  }
  char dims[160];
  const auto& g = grid.Geometry;
  std::snprintf(dims,
    sizeof(dims),
    "%dx%dx%d, %.3g x %.3g x %.3g mm, %zu labels",
    g.Dims[0],
    g.Dims[1],
    g.Dims[2],
    g.Spacing[0],
    g.Spacing[1],
    g.Spacing[2],
    grid.LabelValues.size());
  for (auto& row : rows)
  {
    row.ImageVoxels = g.NumberOfVoxels();
    row.ImageText = dims;
    if (!row.Available)
      continue;
    row.Total = Median(row.Times);
    row.PeakKiB = Median(row.Peaks);
    MeasureRow(s, c, grid, row);
  }
  return rows;
}

voxeltet::RealDataRow ToRealDataRow(const Row& r)
{
  voxeltet::RealDataRow out;
  out.Case = r.CaseName;
  out.Mesher = r.Mesher;
  out.Target = r.Target;
  out.Available = r.Available;
  out.Note = r.Note;
  out.Times = r.Times;
  out.PeakKiB = r.Peaks;
  out.Time = r.Total;
  out.Peak = r.PeakKiB;
  out.StagePeaks = r.StagePeaks;
  out.ImageVoxels = r.ImageVoxels;
  out.ImageText = r.ImageText;
  out.Measures = r.Measures;
  out.Agreement = r.Agreement;
  out.Histogram = r.Histogram;
  return out;
}
} // namespace

int main(int argc, char* argv[])
{
  Settings s;
  std::string error;
  if (!ParseSettings(argc, argv, s, error))
  {
    std::cerr
      << "voxeltet-benchmark: " << error
      << "\nusage: voxeltet-benchmark [--cases a,b] [--meshers voxeltet,cgal,cgal-opt,"
         "tetgen] [--out DIR] [--tools DIR] [--tetgen PATH] [--repeat R]\ngroups: "
         "synthetic (the default), quick, atlases-N, atlases, other-atlases-N, "
         "other-atlases (brodmann, aicha, jhu189, natbrainlab, inia19), realdata-N, realdata "
         "(N = 5000, 20000, 50000)\ncases:";
    for (const auto& c : AllCases())
      std::cerr << " " << c.Name;
    std::cerr << "\n";
    return 2;
  }
  if (s.Tools.empty())
  {
    const std::string self = argv[0];
    s.Tools = self.find('/') == std::string::npos ? "." : self.substr(0, self.rfind('/'));
  }
  mkdir(s.Out.c_str(), 0755);
  std::string why;
  const bool complete = VoxelTetComplete(s, why);
  std::vector<Row> rows;
  std::ofstream qualities(s.Out + "/qualities.csv");
  qualities << "case,mesher,q1,q2,q3,q4\n";
  for (const auto& c : s.Cases)
    for (auto& row : RunCase(s, c, complete, why))
    {
      AppendQualitiesCsv(qualities, row);
      row.PerTet.clear();
      rows.push_back(std::move(row));
    }
  WriteResultsCsv(s.Out + "/results.csv", rows);
  std::vector<Row> synthetic;
  std::vector<voxeltet::RealDataRow> real;
  for (const auto& row : rows)
    if (row.RealData)
      real.push_back(ToRealDataRow(row));
    else
      synthetic.push_back(row);
  std::ostringstream md;
  if (!synthetic.empty())
  {
    md << "### Size, time, memory\n\n"
       << SizeTable(synthetic) << "\n### Quality\n\n"
       << QualityTable(synthetic)
       << "\n### Accuracy and FEM (P1, -Laplace u = 1, Jacobi-CG 1e-10)\n\n"
       << AccuracyTable(synthetic) << "\n### Ratios peer / VoxelTet\n\n";
    const std::string ratios = RatioTable(synthetic);
    md << (ratios.empty() ? "n/a: no case of this run has both a VoxelTet row and a peer row.\n"
                          : ratios);
  }
  if (!real.empty())
    md << (synthetic.empty() ? "" : "\n") << voxeltet::RealDataTables(real);
  // A mesher's peak from wait4 (the CLI's) is at least the driver's resident size at the fork,
  // which is at most this.
  md << "\nDriver peak memory (VmHWM): " << Fixed(voxeltet::PeakMemoryKiB() / 1024.0, 0)
     << " MiB; runs per mesher: " << s.Repeat << ".\n";
  std::cout << md.str();
  std::ofstream(s.Out + "/results.md") << md.str();
  return 0;
}
