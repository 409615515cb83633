#include "MeshReport.h"

#include "MeshSurfaces.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace voxeltet
{
std::vector<MaterialStats> SummarizeMaterials(const TetMesh& mesh,
  const std::vector<long long>& labelValues)
{
  std::vector<MaterialStats> stats(labelValues.size());
  for (std::size_t t = 0; t < mesh.Tets.size(); ++t)
  {
    const std::size_t m = mesh.Material.empty() ? 0 : static_cast<std::size_t>(mesh.Material[t]);
    if (m >= stats.size())
    {
      stats.resize(m + 1);
    }
    const auto& tet = mesh.Tets[t];
    stats[m].NumberOfTets++;
    stats[m].Volume += SignedVolume(
      mesh.Points[tet[0]], mesh.Points[tet[1]], mesh.Points[tet[2]], mesh.Points[tet[3]]);
  }
  for (std::size_t m = 0; m < stats.size(); ++m)
  {
    stats[m].Label = MaterialLabel(labelValues, static_cast<int>(m));
  }
  return stats;
}

namespace
{
void PrintMeasure(std::ostream& out, const char* name, const MeasureStats& s, const char* unit)
{
  char line[160];
  std::snprintf(line,
    sizeof(line),
    "  %-26s min %9.4f  mean %9.4f  worst 1%% %9.4f  max %9.4f %s\n",
    name,
    s.Min,
    s.Mean,
    s.P1,
    s.Max,
    unit);
  out << line;
}
} // namespace

void PrintMeshReport(std::ostream& out,
  const TetMesh& mesh,
  const std::vector<long long>& labelValues,
  const QualitySummary& quality,
  const ValidityReport& validity)
{
  out << "mesh: " << mesh.Points.size() << " vertices, " << mesh.Tets.size() << " tets\n";
  out << "quality (Dardenne et al. 2009, Q1..Q4):\n";
  PrintMeasure(out, "Q1 min dihedral angle", quality.Q1, "deg");
  PrintMeasure(out, "Q2 max dihedral angle", quality.Q2, "deg");
  PrintMeasure(out, "Q3 radius ratio", quality.Q3, "");
  PrintMeasure(out, "Q4 mean ratio", quality.Q4, "");
  out << "  tets with Q1 below 6 / 12 / 18 deg: " << quality.Below6 << " / " << quality.Below12
      << " / " << quality.Below18 << "\n";
  out << "materials:\n";
  char line[160];
  for (const MaterialStats& m : SummarizeMaterials(mesh, labelValues))
  {
    std::snprintf(line,
      sizeof(line),
      "  label %6lld: %9zu tets, volume %.6g\n",
      m.Label,
      m.NumberOfTets,
      m.Volume);
    out << line;
  }
  out << "validity: " << validity.Summary() << "\n";
}

void PrintLabelAgreement(std::ostream& out,
  const MeshLabelAgreement& a,
  const std::vector<long long>& gridLabels)
{
  const double foreground = std::max<double>(1.0, static_cast<double>(a.ForegroundVoxels));
  char line[256];
  std::snprintf(line,
    sizeof(line),
    "image agreement: %.3f %% of the %zu foreground voxels misclassified (%.3f %% in no tet), "
    "background voxels in tets %.3f %%, median |volume error| per label %.2f %%\n",
    100.0 * a.Misclassification,
    a.ForegroundVoxels,
    100.0 * static_cast<double>(a.UncoveredVoxels) / foreground,
    100.0 * a.BackgroundFraction,
    100.0 * a.MedianVolumeError);
  out << line;
  std::vector<std::size_t> off, missing;
  for (std::size_t m = 0; m < a.Labels.size(); ++m)
  {
    const LabelAgreement& l = a.Labels[m];
    if (l.Voxels > 0 && l.MeshVolume <= 0)
    {
      missing.push_back(m);
    }
    else if (l.Voxels > 0 && std::abs(l.VolumeError) > 0.1)
    {
      off.push_back(m);
    }
  }
  const auto byVoxels = [&](std::size_t x, std::size_t y)
  { return a.Labels[x].Voxels > a.Labels[y].Voxels; };
  std::sort(off.begin(), off.end(), byVoxels);
  std::sort(missing.begin(), missing.end(), byVoxels);
  out << "  labels with a volume error above 10 %: " << off.size();
  for (std::size_t i = 0; i < std::min<std::size_t>(5, off.size()); ++i)
  {
    const LabelAgreement& l = a.Labels[off[i]];
    std::snprintf(line,
      sizeof(line),
      "%s label %lld (%zu voxels) %+.1f %%",
      i == 0 ? ";" : ",",
      MaterialLabel(gridLabels, static_cast<int>(off[i])),
      l.Voxels,
      100.0 * l.VolumeError);
    out << line;
  }
  out << "\n  labels of the image with no tet: " << missing.size();
  for (std::size_t i = 0; i < missing.size(); ++i)
  {
    std::snprintf(line,
      sizeof(line),
      "%s label %lld (%zu voxels)",
      i == 0 ? ";" : ",",
      MaterialLabel(gridLabels, static_cast<int>(missing[i])),
      a.Labels[missing[i]].Voxels);
    out << line;
  }
  // Most often a part thinner than a cluster (README, "Parts thinner than the clustering can
  // resolve"): say what to do about it rather than only that it happened.
  const bool halved = std::any_of(
    off.begin(), off.end(), [&](std::size_t m) { return a.Labels[m].VolumeError < -0.5; });
  if (halved || !missing.empty())
  {
    out << "\n  hint: a label that lost half its volume or more, or got no tet, is usually"
           " thinner than the mesh resolves at this vertex count: raise --number-of-clusters";
  }
  out << "\n";
}
} // namespace voxeltet
