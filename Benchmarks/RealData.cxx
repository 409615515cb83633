#include "RealData.h"

#include "BenchmarkIO.h"
#include "CTLikeVolume.h"
#include "MarkdownTable.h"
#include "VolumeIO.h"

#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkXMLImageDataWriter.h>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

namespace voxeltet
{
namespace
{
const char* const Templates = "/usr/share/mricron/templates/";
/// CGAL's demo data (libcgal-dev): the liver is extracted from it.
const char* const CgalData = "/usr/share/doc/libcgal-dev/data.tar.gz";

bool Exists(const std::string& path)
{
  struct stat s;
  return stat(path.c_str(), &s) == 0;
}

/// The checker's first line without "INVALID:" and the zero counts.
std::string ShortValidity(const ValidityReport& report)
{
  std::string text = report.Summary();
  text = text.substr(0, text.find('\n'));
  if (text.rfind("INVALID: ", 0) == 0)
    text = text.substr(9);
  std::string out, item;
  std::size_t from = 0;
  while (from <= text.size())
  {
    std::size_t to = text.find_first_of(",;", from);
    item = text.substr(from, to == std::string::npos ? std::string::npos : to - from);
    while (!item.empty() && item.front() == ' ')
      item.erase(0, 1);
    if (!item.empty() && item.rfind("0 ", 0) != 0 &&
        item.find("boundary faces") == std::string::npos &&
        item.find("interface faces") == std::string::npos)
      out += (out.empty() ? "" : ", ") + item;
    if (to == std::string::npos)
      break;
    from = to + 1;
  }
  return out.empty() ? text : out;
}

/// The liver file, extracting data/images/liver.inr.gz from CGAL's archive into outDir if
/// needed; "" when the archive is missing.
std::string LiverPath(const std::string& outDir)
{
  const std::string extracted = outDir + "/data/images/liver.inr.gz";
  if (!Exists(extracted) && Exists(CgalData))
  {
    const pid_t pid = fork();
    if (pid == 0)
    {
      execlp("tar",
        "tar",
        "-xzf",
        CgalData,
        "-C",
        outDir.c_str(),
        "data/images/liver.inr.gz",
        static_cast<char*>(nullptr));
      _exit(127);
    }
    int status = 0;
    if (pid > 0)
      waitpid(pid, &status, 0);
  }
  return Exists(extracted) ? extracted : "";
}

std::string SourcePath(const std::string& name, const std::string& outDir)
{
  static const std::map<std::string, std::string> atlases = { { "aal", "aal.nii.gz" },
    { "harvardoxford", "HarvardOxford-cort-maxprob-thr0-1mm.nii.gz" },
    { "jhu-1mm", "JHU-WhiteMatter-labels-1mm.nii.gz" },
    { "jhu-2mm", "JHU-WhiteMatter-labels-2mm.nii.gz" },
    { "brodmann", "brodmann.nii.gz" },
    { "aicha", "AICHAmc.nii.gz" },
    { "jhu189", "jhu189.nii.gz" },
    { "natbrainlab", "natbrainlab.nii.gz" },
    { "inia19", "inia19-NeuroMaps.nii.gz" } };
  const auto it = atlases.find(name);
  if (it != atlases.end())
    return std::string(Templates) + it->second;
  return name == "liver" ? LiverPath(outDir) : "";
}

bool WriteImage(vtkImageData* image, const std::string& path, std::string& error)
{
  vtkNew<vtkXMLImageDataWriter> writer;
  writer->SetInputData(image);
  writer->SetFileName(path.c_str());
  writer->SetDataModeToAppended();
  writer->SetCompressorTypeToZLib();
  if (writer->Write() != 1)
  {
    error = "cannot write " + path;
    return false;
  }
  return true;
}

Vec3 Minus(const Vec3& a, const Vec3& b)
{
  return { a[0] - b[0], a[1] - b[1], a[2] - b[2] };
}

/// Unit normal of the face opposite vertex `k`, pointing away from that vertex.
Vec3 FaceNormal(const std::array<Vec3, 4>& p, int k)
{
  const auto& f = TetFaces[k];
  const Vec3 u = Minus(p[f[1]], p[f[0]]), v = Minus(p[f[2]], p[f[0]]);
  Vec3 n = { u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0] };
  const Vec3 w = Minus(p[k], p[f[0]]);
  const double side = n[0] * w[0] + n[1] * w[1] + n[2] * w[2];
  const double length = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  const double scale = length > 0 ? (side > 0 ? -1.0 : 1.0) / length : 0.0;
  return { n[0] * scale, n[1] * scale, n[2] * scale };
}
} // namespace

const std::vector<std::string>& RealImageNames()
{
  static const std::vector<std::string> names = { "aal",
    "harvardoxford",
    "jhu-1mm",
    "jhu-2mm",
    "liver",
    "ct-like",
    "brodmann",
    "aicha",
    "jhu189",
    "natbrainlab",
    "inia19" };
  return names;
}

bool PrepareRealImage(const std::string& name,
  const std::string& outDir,
  std::string& vtiPath,
  std::string& error)
{
  vtiPath = outDir + "/" + name + ".vti";
  if (Exists(vtiPath))
    return true;
  if (name == "ct-like")
  {
    vtkNew<vtkImageData> image;
    ToLabelImage(MakeCTLikeVolume(1), image);
    return WriteImage(image, vtiPath, error);
  }
  const std::string source = SourcePath(name, outDir);
  if (source.empty() || !Exists(source))
  {
    error = "the image of " + name + " is missing (" +
            (name == "liver" ? std::string("libcgal-demo: ") + CgalData
                             : std::string("mricron-data: ") + Templates) +
            ")";
    return false;
  }
  InputData input;
  if (!ReadInput(source, input, error) || !input.Image)
  {
    error = source + ": " + (error.empty() ? "not an image" : error);
    return false;
  }
  input.Image->SetDirectionMatrix(1, 0, 0, 0, 1, 0, 0, 0, 1);
  return WriteImage(input.Image, vtiPath, error);
}

bool ParseStageTime(const std::string& line, std::string& stage, double& seconds, double* peakMiB)
{
  char name[32];
  int end = 0;
  if (std::sscanf(line.c_str(), "%31[a-z]: %lf s%n", name, &seconds, &end) != 2 ||
      !(end == static_cast<int>(line.size()) || line.compare(end, 6, " (cpu ") == 0))
    return false;
  stage = name;
  if (peakMiB)
  {
    double cpu = 0;
    *peakMiB = -1;
    if (end < static_cast<int>(line.size()) &&
        std::sscanf(line.c_str() + end, " (cpu %lf s), peak memory %lf MiB", &cpu, peakMiB) != 2)
      *peakMiB = -1;
  }
  return true;
}

std::vector<std::size_t> DihedralHistogram(const TetMesh& mesh)
{
  std::vector<std::size_t> bins(18, 0);
  for (const auto& t : mesh.Tets)
  {
    const std::array<Vec3, 4> p = {
      mesh.Points[t[0]], mesh.Points[t[1]], mesh.Points[t[2]], mesh.Points[t[3]]
    };
    std::array<Vec3, 4> n;
    for (int k = 0; k < 4; ++k)
      n[k] = FaceNormal(p, k);
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b)
      {
        const double c = n[a][0] * n[b][0] + n[a][1] * n[b][1] + n[a][2] * n[b][2];
        const double degrees = 180.0 - std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / M_PI;
        ++bins[std::min<std::size_t>(17, static_cast<std::size_t>(degrees / 10.0))];
      }
  }
  return bins;
}

namespace
{
/// One row per mesher and case: the measures.
std::string MeasureTable(const std::vector<RealDataRow>& rows)
{
  std::string t = MarkdownHeader({ "case",
    "image",
    "mesher",
    "vertices",
    "tets",
    "valid",
    "min dihedral",
    "tets < 6 / 12 / 18 deg",
    "mean Q4",
    "misclassified %",
    "median volume error % (materials off by > 1 %)",
    "time s (median; runs)",
    "peak MiB",
    "bytes / voxel",
    "stage peaks MiB (bytes / voxel)" });
  for (const auto& r : rows)
  {
    if (!r.Available)
    {
      t += MarkdownRow({ r.Case,
        r.ImageText,
        r.Mesher,
        "n/a: " + r.Note,
        "",
        "",
        "",
        "",
        "",
        "",
        "",
        "",
        "",
        "",
        "" });
      continue;
    }
    const auto& m = r.Measures;
    const auto& q = m.Quality;
    std::string runs;
    for (const double s : r.Times)
      runs += (runs.empty() ? "" : " / ") + Fixed(s, 2);
    const double voxels = static_cast<double>(std::max<std::size_t>(1, r.ImageVoxels));
    std::string stages;
    for (const auto& [stage, mib] : r.StagePeaks)
      stages += (stages.empty() ? "" : ", ") + stage + " " + Fixed(mib, 0) + " (" +
                Fixed(1024.0 * 1024.0 * mib / voxels, 1) + ")";
    t += MarkdownRow({ r.Case,
      r.ImageText,
      r.Mesher,
      std::to_string(m.Vertices) + " (" + std::to_string(r.Target) + ")",
      std::to_string(m.Tets),
      m.Validity.Valid() ? "yes" : "no: " + ShortValidity(m.Validity),
      Fixed(q.Q1.Min, 2),
      std::to_string(q.Below6) + " / " + std::to_string(q.Below12) + " / " +
        std::to_string(q.Below18),
      Fixed(q.Q4.Mean, 3),
      Fixed(100.0 * r.Agreement.Misclassification, 2),
      Fixed(100.0 * r.Agreement.MedianVolumeError, 2) + " (" +
        std::to_string(m.MaterialsOffByOver1Percent) + " of " +
        std::to_string(m.VolumeErrorPercent.size()) + ")",
      Fixed(r.Time, 2) + " (" + runs + ")",
      Fixed(r.Peak / 1024.0, 0),
      Fixed(1024.0 * r.Peak / voxels, 1),
      stages.empty() ? "-" : stages });
  }
  return t;
}

/// Each peer against VoxelTet on the same case; empty when no case has both.
std::string RatioTable(const std::vector<RealDataRow>& rows)
{
  std::string ratios = MarkdownHeader({ "case",
    "peer / voxeltet",
    "time",
    "peak memory",
    "min dihedral",
    "tets < 18 deg",
    "mean Q4",
    "misclassified",
    "median volume error" });
  bool any = false;
  auto ratio = [](double a, double b)
  {
    char text[32];
    std::snprintf(text, sizeof(text), "%.3g", b != 0 ? a / b : 0.0);
    return b != 0 ? std::string(text) : std::string("-");
  };
  for (const auto& base : rows)
  {
    if (base.Mesher != "voxeltet" || !base.Available)
      continue;
    for (const auto& r : rows)
    {
      if (r.Case != base.Case || r.Mesher == "voxeltet" || !r.Available)
        continue;
      any = true;
      const auto &q = r.Measures.Quality, &q0 = base.Measures.Quality;
      ratios += MarkdownRow({ r.Case,
        r.Mesher,
        ratio(r.Time, base.Time),
        ratio(r.Peak, base.Peak),
        ratio(q.Q1.Min, q0.Q1.Min),
        ratio(q.Below18, q0.Below18),
        ratio(q.Q4.Mean, q0.Q4.Mean),
        ratio(r.Agreement.Misclassification, base.Agreement.Misclassification),
        ratio(r.Agreement.MedianVolumeError, base.Agreement.MedianVolumeError) });
    }
  }
  return any ? ratios : std::string();
}

/// The dihedral-angle histograms of one case's meshers side by side (10-degree bins).
std::string HistogramBlock(const std::string& name, const std::vector<const RealDataRow*>& group)
{
  std::string histograms;
  histograms += name + ": dihedral angles, % of all (6 per tet; # = 1 %)\n```\n";
  char line[256];
  std::snprintf(line, sizeof(line), "%-9s", "degrees");
  histograms += line;
  for (const auto* r : group)
  {
    std::snprintf(line, sizeof(line), " %-33s", r->Mesher.c_str());
    histograms += line;
  }
  while (histograms.back() == ' ')
    histograms.pop_back();
  histograms += "\n";
  for (int b = 0; b < 18; ++b)
  {
    std::snprintf(line, sizeof(line), "%3d-%3d  ", 10 * b, 10 * b + 10);
    histograms += line;
    for (const auto* r : group)
    {
      std::size_t total = 0;
      for (const auto c : r->Histogram)
        total += c;
      const double percent = total ? 100.0 * r->Histogram[b] / total : 0.0;
      const int bars = std::min(25, static_cast<int>(std::lround(percent)));
      std::snprintf(line,
        sizeof(line),
        " %6.2f %-26s",
        percent,
        (std::string(bars, '#') + (percent > 25.5 ? "+" : "")).c_str());
      histograms += line;
    }
    while (!histograms.empty() && histograms.back() == ' ')
      histograms.pop_back();
    histograms += "\n";
  }
  histograms += "```\n\n";
  return histograms;
}

/// The histograms of every case, one block per case.
std::string Histograms(const std::vector<RealDataRow>& rows)
{
  std::string histograms;
  for (std::size_t first = 0; first < rows.size();)
  {
    std::size_t last = first;
    while (last < rows.size() && rows[last].Case == rows[first].Case)
      ++last;
    std::vector<const RealDataRow*> group;
    for (std::size_t k = first; k < last; ++k)
      if (rows[k].Available && !rows[k].Histogram.empty())
        group.push_back(&rows[k]);
    if (!group.empty())
    {
      histograms += HistogramBlock(rows[first].Case, group);
    }
    first = last;
  }
  return histograms;
}
} // namespace

std::string RealDataTables(const std::vector<RealDataRow>& rows)
{
  const std::string ratios = RatioTable(rows);
  return "### Real data (time: meshing only, median of the alternating runs; peak: the "
         "mesher process's; bytes / voxel: peak / image voxels; stage peaks: the CLI's process "
         "peak at the end of each stage, of the last run)\n\n" +
         MeasureTable(rows) + "\n### Real data: ratios peer / VoxelTet\n\n" +
         (!ratios.empty() ? ratios
                          : std::string("n/a: no case has both a VoxelTet row and a peer row.\n")) +
         "\n### Real data: dihedral-angle histograms\n\n" + Histograms(rows);
}
} // namespace voxeltet
