// DualTetrahedralizer::Run (DualTetrahedralizer.h) in its four steps: 1. the sites and their
// Delaunay triangulation (TriangulateDistinctSites), 2. the label vote (VoteLabels over
// VoxelCoverage), 3. the manifold repair (RepairBoundaries), 4. the mesh (MeshOfCells) and its
// figures (Measure: MeasureVoxels, Warn, MeasureDual).
#include "Dual/DualTetrahedralizer.h"

#include "Common/Parallel.h"
#include "Common/TetQuality.h"
#include "Dual/CellComplex.h"
#include "Dual/DiscreteDual.h"
#include "Dual/ManifoldRepair.h"
#include "Dual/SitePlacement.h"
#include "Dual/SiteTriangulation.h"
#include "Dual/VoxelCoverage.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <string>

namespace voxeltet
{
namespace
{
// Seconds since `start`, and restarts it.
double Lap(std::chrono::steady_clock::time_point& start)
{
  const auto now = std::chrono::steady_clock::now();
  const double seconds = std::chrono::duration<double>(now - start).count();
  start = now;
  return seconds;
}

// The distance within which the optimizer's surface fit looks for the target surface around a
// boundary vertex (two of the largest voxel spacings, SurfaceFitting.h): a site farther than
// that from its cluster's background faces is kept off the boundary (ManifoldRepair::FillPits).
double FitReach(const LabelGrid& grid)
{
  const Vec3& s = grid.Geometry.Spacing;
  return 2.0 * std::max({ s[0], s[1], s[2] });
}

// Per cluster: the centroid of its voxels (world) and the material most of them have; the
// centroid is where a duplicate site is nudged, the material what a rescued site's tet gets.
struct ClusterSummary
{
  std::vector<Vec3> Centroid;
  std::vector<std::int32_t> Material;
  std::vector<double> Voxels; // voxels of the cluster
  // Whether a background face of the cluster is within the fit's reach of its site (as placed
  // for the Delaunay, SitePlacement.h): the sites the dual may leave on the domain boundary.
  std::vector<char> NearBackground;
};

// The material of each cluster by a majority vote (Boyer-Moore: one pass, O(1) memory per
// cluster); it is exact when a material has more than half of the voxels, as in any cluster
// that does not straddle a boundary evenly.
ClusterSummary SummarizeClusters(const LabelGrid& grid,
  const std::vector<std::int32_t>& clusterId,
  const std::vector<ClusterSite>& sites)
{
  const std::size_t n = sites.size();
  std::vector<Vec3> sum(n, Vec3{ 0, 0, 0 });
  std::vector<double> count(n, 0.0);
  std::vector<std::int32_t> candidate(n, Outside);
  std::vector<int> votes(n, 0);
  const GridGeometry& geo = grid.Geometry;
  std::size_t p = 0;
  for (int k = 0; k < geo.Dims[2]; ++k)
    for (int j = 0; j < geo.Dims[1]; ++j)
      for (int i = 0; i < geo.Dims[0]; ++i, ++p)
      {
        const int c = clusterId[p];
        if (c < 0)
        {
          continue;
        }
        sum[c][0] += i * geo.Spacing[0];
        sum[c][1] += j * geo.Spacing[1];
        sum[c][2] += k * geo.Spacing[2];
        count[c] += 1;
        if (votes[c] == 0)
        {
          candidate[c] = grid.Material[p];
        }
        votes[c] += candidate[c] == grid.Material[p] ? 1 : -1;
      }
  ClusterSummary summary;
  summary.Centroid.resize(n);
  summary.Material.resize(n);
  summary.Voxels = count;
  for (std::size_t c = 0; c < n; ++c)
  {
    summary.Centroid[c] =
      count[c] > 0
        ? geo.ToWorld({ sum[c][0] / count[c], sum[c][1] / count[c], sum[c][2] / count[c] })
        : sites[c].Position;
    // An empty cluster (bad input tolerated) falls back on the labels around its site.
    std::int32_t material = candidate[c];
    for (int s = 0; s < 4 && material < 0; ++s)
    {
      material = sites[c].Materials[s];
    }
    summary.Material[c] = std::max(material, 0);
  }
  return summary;
}

// Site positions as distinct, noise-free points, the boundary sites moved out to their voxels'
// background faces (see PushBoundarySites, QuantizeSites, SeparateDuplicateSites).
std::vector<Vec3> PrepareSites(const LabelGrid& grid,
  const std::vector<std::int32_t>& clusterId,
  const std::vector<ClusterSite>& sites,
  const ClusterSummary& clusters,
  DualStatistics& st)
{
  std::vector<Vec3> points(sites.size());
  std::transform(
    sites.begin(), sites.end(), points.begin(), [](const ClusterSite& s) { return s.Position; });
  st.PushedSites = dual::PushBoundarySites(grid, clusterId, points);
  const auto& spacing = grid.Geometry.Spacing;
  dual::QuantizeSites(points, std::min({ spacing[0], spacing[1], spacing[2] }));
  st.MovedDuplicateSites = dual::SeparateDuplicateSites(points, clusters.Centroid);
  return points;
}

// Label vote: each finite cell takes the dominant label of the voxel centres it covers.
std::vector<std::int32_t> VoteLabels(const dual::CellComplex& complex,
  const dual::CellCoverage& coverage,
  DualStatistics& st)
{
  std::vector<std::int32_t> labels(complex.NumberOfCells(), Outside);
  for (int c = 0; c < complex.NumberOfCells(); ++c)
  {
    if (!complex.IsInfinite(c))
    {
      ++st.DelaunayTets;
      labels[c] = dual::DominantLabel(coverage, c);
      st.LabelledTets += labels[c] >= 0 ? 1 : 0;
    }
  }
  return labels;
}

void CopyCounts(const dual::RepairCounts& counts, DualStatistics& st)
{
  st.RelabelledTets = counts.RelabelledTets;
  st.LocalRepairs = counts.LocalRepairs;
  st.FallbackRepairs = counts.FallbackRepairs;
  st.SettledStars = counts.SettledStars;
  st.ClearedStars = counts.ClearedStars;
  st.RescuedSites = counts.RescuedSites;
}

// The labelled cells; the vertices no labelled cell uses (left out by the repair's last resort)
// are dropped and the others renumbered in order. siteOfVertex: per output vertex, its site.
TetMesh ExtractMesh(const dual::CellComplex& complex,
  const std::vector<std::int32_t>& labels,
  std::vector<int>& siteOfVertex)
{
  const int nv = complex.NumberOfVertices();
  std::vector<int> index(nv, -1);
  for (int c = 0; c < complex.NumberOfCells(); ++c)
  {
    if (labels[c] >= 0)
    {
      for (int v : complex.Cells[c])
      {
        index[v] = 0;
      }
    }
  }
  TetMesh mesh;
  siteOfVertex.clear();
  for (int v = 0; v < nv; ++v)
  {
    if (index[v] == 0)
    {
      index[v] = static_cast<int>(siteOfVertex.size());
      siteOfVertex.push_back(v);
      mesh.Points.push_back(complex.Points[v]);
    }
  }
  for (int c = 0; c < complex.NumberOfCells(); ++c)
  {
    if (labels[c] >= 0)
    {
      const auto& v = complex.Cells[c];
      mesh.Tets.push_back({ index[v[0]], index[v[1]], index[v[2]], index[v[3]] });
      mesh.Material.push_back(labels[c]);
    }
  }
  return mesh;
}

// Labels listed in a warning: the first few, then how many more.
std::string LabelList(const LabelGrid& grid, const std::vector<std::int32_t>& materials)
{
  std::ostringstream out;
  for (std::size_t i = 0; i < materials.size() && i < 8; ++i)
  {
    out << (i ? ", " : "") << grid.LabelValues[materials[i]];
  }
  if (materials.size() > 8)
  {
    out << " and " << materials.size() - 8 << " more";
  }
  return out.str();
}

// Step 1: the sites as distinct points (the boundary ones pushed out, a duplicate nudged
// towards its cluster's centroid), which of them are NearBackground, then their Delaunay
// triangulation.
bool TriangulateDistinctSites(const LabelGrid& grid,
  const std::vector<std::int32_t>& clusterId,
  const std::vector<ClusterSite>& sites,
  ClusterSummary& clusters,
  DualStatistics& st,
  std::ostringstream& warnings,
  dual::CellComplex& complex,
  std::string& error)
{
  const std::vector<Vec3> points = PrepareSites(grid, clusterId, sites, clusters, st);
  if (st.MovedDuplicateSites > 0)
  {
    warnings
      << st.MovedDuplicateSites
      << " sites coincided with another and were moved a quarter of the way to their centroid; ";
  }
  clusters.NearBackground = dual::ClustersOnBackground(grid, clusterId, points, FitReach(grid));
  return dual::TriangulateSites(points, complex, error);
}

// Step 4a: the tets of the labelled finite cells, their vertices' sites and classes.
void MeshOfCells(const dual::CellComplex& complex,
  const std::vector<std::int32_t>& labels,
  const std::vector<ClusterSite>& sites,
  DualResult& result)
{
  result.Mesh = ExtractMesh(complex, labels, result.SiteOfVertex);
  result.VertexClasses.resize(result.SiteOfVertex.size());
  std::transform(result.SiteOfVertex.begin(),
    result.SiteOfVertex.end(),
    result.VertexClasses.begin(),
    [&sites](int s) { return sites[s].Class; });
}

// Step 3, the manifold repair (every material boundary a closed 2-manifold, every site a
// vertex), then the peeling of flat boundary tets and the filling of pits (a site not
// NearBackground left on the boundary); the counts and warnings go to st.
dual::RepairOutcome RepairBoundaries(dual::CellComplex& complex,
  const dual::CellCoverage& coverage,
  const ClusterSummary& clusters,
  const DualParameters& parameters,
  std::vector<std::int32_t>& labels,
  Progress& progress,
  DualStatistics& st,
  std::ostringstream& warnings)
{
  dual::RepairCounts counts;
  dual::ManifoldRepair repair(
    complex, coverage, clusters.Material, clusters.Voxels, parameters.MaximumRepairVisits, labels);
  const dual::RepairOutcome outcome = repair.Run(ProgressRange(&progress).Sub(0.5, 0.8), counts);
  if (outcome == dual::RepairOutcome::Done && parameters.BoundarySliverAngle > 0)
  {
    st.PeeledSlivers =
      repair.PeelBoundarySlivers(parameters.BoundarySliverAngle, clusters.NearBackground);
  }
  if (outcome == dual::RepairOutcome::Done)
  {
    st.FilledPits = repair.FillPits(clusters.NearBackground);
  }
  if (outcome != dual::RepairOutcome::Done)
  {
    return outcome;
  }
  CopyCounts(counts, st);
  if (counts.FallbackRepairs > 0)
  {
    warnings << counts.FallbackRepairs << " pinched vertices needed the fallback repair ("
             << counts.SettledStars << " stars settled at their least voxel cost, "
             << counts.ClearedStars << " cleared to the background); ";
  }
  return outcome;
}
} // namespace

DualTetrahedralizer::DualTetrahedralizer(const DualParameters& parameters)
  : Parameters(parameters)
{
}

bool DualTetrahedralizer::Validate(const LabelGrid& grid,
  const std::vector<std::int32_t>& clusterId,
  const std::vector<ClusterSite>& sites,
  std::string& error) const
{
  const std::size_t voxels = grid.Geometry.NumberOfVoxels();
  if (voxels == 0 || grid.Material.size() != voxels)
  {
    error = "the label grid is empty or its material array does not match its dimensions";
    return false;
  }
  for (double s : grid.Geometry.Spacing)
  {
    if (!(s > 0) || !std::isfinite(s))
    {
      error = "the voxel spacing must be positive and finite";
      return false;
    }
  }
  if (clusterId.size() != voxels)
  {
    error = "the ClusterId array does not have one value per voxel";
    return false;
  }
  if (sites.size() < 4)
  {
    error = "at least 4 sites are needed to make a tetrahedron";
    return false;
  }
  for (const ClusterSite& s : sites)
  {
    if (!std::isfinite(s.Position[0]) || !std::isfinite(s.Position[1]) ||
        !std::isfinite(s.Position[2]))
    {
      error = "a site position is not finite";
      return false;
    }
  }
  const std::int32_t n = static_cast<std::int32_t>(sites.size());
  for (std::size_t p = 0; p < voxels; ++p)
  {
    if (clusterId[p] < -1 || clusterId[p] >= n)
    {
      error = "a ClusterId is outside [-1, number of sites)";
      return false;
    }
  }
  if (!(Parameters.BoundarySliverAngle >= 0 && Parameters.BoundarySliverAngle <= 60))
  {
    error = "BoundarySliverAngle must be in [0, 60] degrees";
    return false;
  }
  if (Parameters.MaximumRepairVisits < 1)
  {
    error = "MaximumRepairVisits must be at least 1";
    return false;
  }
  return true;
}

DualResult DualTetrahedralizer::Run(const LabelGrid& grid,
  const std::vector<std::int32_t>& clusterId,
  const std::vector<ClusterSite>& sites,
  Progress& progress) const
{
  DualResult result;
  auto fail = [&result](StopReason reason, const std::string& message)
  {
    result.Reason = reason;
    result.Message = message;
    result.Mesh = TetMesh();
    return result;
  };
  std::string error;
  if (!Validate(grid, clusterId, sites, error))
  {
    return fail(StopReason::Error, error);
  }
  std::ostringstream warnings;
  DualStatistics& st = result.Statistics;
  auto clock = std::chrono::steady_clock::now();
  StopFlag stop(&progress); // polled by the workers of the label vote and the measures

  // 1. Sites as distinct points, then their Delaunay triangulation (exact predicates).
  progress.Report(0.0, "Triangulating the sites");
  ClusterSummary clusters = SummarizeClusters(grid, clusterId, sites);
  dual::CellComplex complex;
  if (!TriangulateDistinctSites(grid, clusterId, sites, clusters, st, warnings, complex, error))
  {
    return fail(StopReason::Error, error);
  }
  st.TriangulationSeconds = Lap(clock);
  if (stop.Poll())
  {
    return fail(StopReason::Aborted, "aborted");
  }

  // 2. Label vote: each cell takes the dominant label of the voxel centres it covers.
  progress.Report(0.2, "Labelling the tetrahedra");
  const dual::CellCoverage coverage =
    dual::CoverVoxels(complex, grid, Parameters.NumberOfThreads, &stop);
  if (stop.Requested() || stop.Poll())
  {
    return fail(StopReason::Aborted, "aborted");
  }
  std::vector<std::int32_t> labels = VoteLabels(complex, coverage, st);
  st.LabellingSeconds = Lap(clock);

  // 3. Manifold repair: every material boundary a closed 2-manifold, every site a vertex.
  const dual::RepairOutcome outcome =
    RepairBoundaries(complex, coverage, clusters, Parameters, labels, progress, st, warnings);
  st.RepairSeconds = Lap(clock);
  if (outcome == dual::RepairOutcome::Aborted)
  {
    return fail(StopReason::Aborted, "aborted");
  }
  if (outcome == dual::RepairOutcome::Failed)
  {
    return fail(StopReason::Error, "the manifold repair left a pinched vertex (a bug)");
  }

  // 4. The mesh, then the figures: voxel agreement, volumes, agreement with the discrete dual.
  progress.Report(0.8, "Measuring");
  MeshOfCells(complex, labels, sites, result);
  if (result.Mesh.Tets.empty())
  {
    // Every cell was dropped to keep the boundaries manifold (e.g. 4 sites on two thin parts):
    // an empty mesh is no result, say so instead of emitting it.
    return fail(StopReason::Error,
      "no tetrahedron is left: the " + std::to_string(sites.size()) +
        " sites cannot make a tet that fits the labels' voxels (the parts are too thin or "
        "too small for this vertex count); raise the number of vertices");
  }
  if (!this->Measure(grid, clusterId, clusters.Material, coverage, labels, result, stop, warnings))
  {
    return fail(StopReason::Aborted, "aborted");
  }
  st.MeasureSeconds = Lap(clock);
  result.Message = warnings.str();
  result.Reason = StopReason::Converged;
  progress.Report(1.0, "Done");
  return result;
}

bool DualTetrahedralizer::Measure(const LabelGrid& grid,
  const std::vector<std::int32_t>& clusterId,
  const std::vector<std::int32_t>& siteMaterial,
  const dual::CellCoverage& coverage,
  const std::vector<std::int32_t>& cellLabels,
  DualResult& result,
  StopFlag& stop,
  std::ostringstream& warnings) const
{
  this->MeasureVoxels(grid, coverage, cellLabels, result);
  this->Warn(grid, siteMaterial, result, warnings);
  if (this->Parameters.ComputeDualAgreement && !stop.Requested())
  {
    this->MeasureDual(grid, clusterId, result, &stop);
  }
  return !stop.Requested();
}

void DualTetrahedralizer::MeasureVoxels(const LabelGrid& grid,
  const dual::CellCoverage& coverage,
  const std::vector<std::int32_t>& cellLabels,
  DualResult& result) const
{
  // The mesh's tets are cells of the Delaunay complex (conforming: each centre in at most one),
  // whose centres step 2 counted with the TetRasterizer that MeasureLabelAgreement uses: the
  // same figures without a second rasterisation (0.48 of the dual's 1.83 s CPU on the 200^3
  // sphere at N 36000).
  DualStatistics& st = result.Statistics;
  st.Agreement = MeshLabelAgreement();
  MeshLabelAgreement& a = st.Agreement;
  const int materials = grid.NumberOfMaterials();
  a.Labels.assign(materials, LabelAgreement());
  std::size_t coveredForeground = 0;
  for (std::size_t c = 0; c < cellLabels.size(); ++c)
  {
    const std::int32_t m = cellLabels[c];
    if (m < 0)
    {
      continue;
    }
    for (const dual::LabelCount& lc : coverage.Histograms[c])
    {
      coveredForeground += lc.Label >= 0 ? lc.Count : 0;
      a.BackgroundVoxelsInTets += lc.Label >= 0 ? 0 : lc.Count;
      if (m < materials)
      {
        a.Labels[m].VoxelsRight += lc.Label == m ? lc.Count : 0;
        a.Labels[m].CoveredVoxels += lc.Count;
      }
    }
  }
  CompleteLabelAgreement(grid, result.Mesh, coveredForeground, Parameters.NumberOfThreads, a);
  st.DomainVoxels = a.ForegroundVoxels;
  st.MisplacedVoxels = a.MisclassifiedVoxels + a.BackgroundVoxelsInTets;
  st.MisplacedVoxelFraction =
    st.DomainVoxels > 0 ? static_cast<double>(st.MisplacedVoxels) / st.DomainVoxels : 0.0;
  st.MaterialVolume.resize(a.Labels.size());
  st.VoxelVolume.resize(a.Labels.size());
  for (std::size_t m = 0; m < a.Labels.size(); ++m)
  {
    st.MaterialVolume[m] = a.Labels[m].MeshVolume;
    st.VoxelVolume[m] = a.Labels[m].VoxelVolume;
  }
}

void DualTetrahedralizer::Warn(const LabelGrid& grid,
  const std::vector<std::int32_t>& siteMaterial,
  DualResult& result,
  std::ostringstream& warnings) const
{
  DualStatistics& st = result.Statistics;
  const int materials = grid.NumberOfMaterials();
  std::vector<int> sitesOf(materials, 0), droppedOf(materials, 0);
  for (std::int32_t m : siteMaterial)
  {
    ++sitesOf[m];
  }
  std::vector<char> used(siteMaterial.size(), 0);
  for (int s : result.SiteOfVertex)
  {
    used[s] = 1;
  }
  std::vector<std::int32_t> droppedMaterials;
  for (std::size_t s = 0; s < used.size(); ++s)
  {
    if (!used[s])
    {
      ++st.DroppedSites;
      if (droppedOf[siteMaterial[s]]++ == 0)
      {
        droppedMaterials.push_back(siteMaterial[s]);
      }
    }
  }
  std::sort(droppedMaterials.begin(), droppedMaterials.end());
  if (st.DroppedSites > 0)
  {
    warnings << st.DroppedSites
             << " sites were left out of the mesh: no tet of theirs fits their voxels and keeps "
             << "the boundaries manifold (labels " << LabelList(grid, droppedMaterials) << "); ";
  }
  // Labels whose sites made no tet, and labels far off their voxel volume.
  std::vector<std::int32_t> off;
  std::ostringstream offText;
  for (int m = 0; m < materials; ++m)
  {
    const LabelAgreement& a = st.Agreement.Labels[m];
    if (sitesOf[m] > 0 && a.MeshVolume <= 0)
    {
      st.VanishedMaterials.push_back(m);
    }
    else if (a.VoxelVolume > 0 && (a.MeshVolume > VolumeWarningFactor * a.VoxelVolume ||
                                    a.MeshVolume * VolumeWarningFactor < a.VoxelVolume))
    {
      if (off.size() < 8)
      {
        offText << (off.empty() ? "" : ", ") << grid.LabelValues[m] << " (" << a.MeshVolume
                << " against " << a.VoxelVolume << ")";
      }
      off.push_back(m);
    }
  }
  if (!st.VanishedMaterials.empty())
  {
    warnings << "labels " << LabelList(grid, st.VanishedMaterials)
             << " have sites but no tet in the mesh (too thin for this vertex count); ";
  }
  if (!off.empty())
  {
    // The dual's mesh: the optimizer's boundary enhancement may still bring them back.
    warnings << off.size() << " labels have a dual-mesh volume off their voxel volume by more "
             << "than a factor " << VolumeWarningFactor << ": " << offText.str()
             << (off.size() > 8 ? " and more" : "") << "; ";
  }
}

void DualTetrahedralizer::MeasureDual(const LabelGrid& grid,
  const std::vector<std::int32_t>& clusterId,
  DualResult& result,
  StopFlag* stop) const
{
  DualStatistics& st = result.Statistics;
  const dual::DiscreteDual d =
    dual::FindDiscreteDual(grid.Geometry, clusterId, Parameters.NumberOfThreads, stop);
  st.DualQuadruples = d.Quadruples.size();
  st.AmbiguousGridVertices = d.AmbiguousGridVertices;
  if (st.DroppedSites == 0)
  {
    st.TetsInDual = dual::CountTetsInDual(result.Mesh, d);
  }
  else
  {
    TetMesh bySite; // the quadruples are of cluster ids: vertex ids mapped back to sites
    bySite.Tets = result.Mesh.Tets;
    for (auto& t : bySite.Tets)
    {
      for (int& v : t)
      {
        v = result.SiteOfVertex[v];
      }
    }
    st.TetsInDual = dual::CountTetsInDual(bySite, d);
  }
  st.DualAgreement =
    result.Mesh.Tets.empty() ? 0.0 : static_cast<double>(st.TetsInDual) / result.Mesh.Tets.size();
  st.DualCoverage =
    st.DualQuadruples > 0 ? static_cast<double>(st.TetsInDual) / st.DualQuadruples : 0.0;
}
} // namespace voxeltet
