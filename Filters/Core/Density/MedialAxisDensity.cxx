// MedialAxisDensity::Run (MedialAxisDensity.h) as its steps: Validate, then in the finest
// spacing's units (RunInFinestUnits, RunAtUnitSpacing) MedialAxisAndFeatureSize,
// LocalFeatureSize, SizingField (SizingPropagation.h), ClampSizes and Normalise to rho = h^-5.
#include "Density/MedialAxisDensity.h"

#include "Common/Parallel.h"
#include "Common/Vec3.h"
#include "Density/DistanceTransform.h"
#include "Density/LargeArray.h"
#include "Density/MedialAxis.h"
#include "Density/SizingPropagation.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <memory>

namespace voxeltet
{
namespace
{
/// Frees a per-voxel array that no later step reads (unless it is kept as an output).
template<typename T>
void FreeUnless(bool keep, std::vector<T>& array)
{
  if (!keep)
  {
    std::vector<T>().swap(array);
  }
}

/// Deterministic sum over the voxels: fixed partials per slab k, added in order.
template<typename Term>
double SlabSum(const GridGeometry& g, int threads, Term&& term)
{
  return ParallelReduce<double>(
    0,
    std::int64_t(g.NumberOfVoxels()),
    std::int64_t(g.Dims[0]) * g.Dims[1],
    threads,
    nullptr,
    0.0,
    [&](std::int64_t lo, std::int64_t hi)
    {
      double sum = 0;
      for (std::int64_t p = lo; p < hi; ++p)
      {
        sum += term(std::size_t(p));
      }
      return sum;
    },
    [](double a, double b) { return a + b; });
}

/// body(p) for every voxel, in fixed chunks (for the independent per-voxel steps).
template<typename Body>
void ForEachVoxel(std::size_t n, int threads, Body&& body)
{
  ParallelFor(0,
    std::int64_t(n),
    std::int64_t(1) << 16,
    threads,
    nullptr,
    [&](std::int64_t lo, std::int64_t hi, int)
    {
      for (std::int64_t p = lo; p < hi; ++p)
      {
        body(std::size_t(p));
      }
    });
}

/// Mean of the midpoints of the boundary faces of voxel (i,j,k) (the boundary point beta_p of
/// Documentation/Algorithm.md section 3); false when it has none.
bool BoundaryPoint(const LabelGrid& grid, int i, int j, int k, Vec3& beta)
{
  const GridGeometry& g = grid.Geometry;
  const std::int32_t own = grid.Material[g.Index(i, j, k)];
  const Vec3 c = g.Centre(i, j, k);
  beta = { 0, 0, 0 };
  int count = 0;
  for (int a = 0; a < 3; ++a)
  {
    for (int s = -1; s <= 1; s += 2)
    {
      int n[3] = { i, j, k };
      n[a] += s;
      if (n[a] >= 0 && n[a] < g.Dims[a] && grid.Material[g.Index(n[0], n[1], n[2])] != own)
      {
        Vec3 f = c;
        f[a] += 0.5 * s * g.Spacing[a];
        for (int b = 0; b < 3; ++b)
        {
          beta[b] += f[b];
        }
        ++count;
      }
    }
  }
  for (int b = 0; b < 3 && count > 0; ++b)
  {
    beta[b] /= count;
  }
  return count > 0;
}

} // namespace

MedialAxisDensity::MedialAxisDensity(const MedialAxisDensityParameters& parameters)
  : Parameters(parameters)
{
}

std::string MedialAxisDensity::Validate(const LabelGrid& grid,
  const std::vector<float>& userDensity) const
{
  const MedialAxisDensityParameters& p = this->Parameters;
  const GridGeometry& g = grid.Geometry;
  if (!(p.Gradation > 0) || !std::isfinite(p.Gradation))
  {
    return "Gradation K must be > 0 (got " + std::to_string(p.Gradation) + ")";
  }
  if (!(p.MinimumSize >= 0) || !(p.MaximumSize >= 0) || !std::isfinite(p.MinimumSize) ||
      !std::isfinite(p.MaximumSize))
  {
    return "MinimumSize and MaximumSize must be finite and >= 0 (0: automatic)";
  }
  if (p.MinimumSize > 0 && p.MaximumSize > 0 && p.MinimumSize > p.MaximumSize)
  {
    return "MinimumSize (" + std::to_string(p.MinimumSize) + ") is larger than MaximumSize (" +
           std::to_string(p.MaximumSize) + ")";
  }
  if (!(p.MedialAxisPruning >= 0 && p.MedialAxisPruning <= 180))
  {
    return "MedialAxisPruning must be an angle in [0, 180] degrees";
  }
  if (p.NumberOfVertices < 1)
  {
    return "NumberOfVertices must be at least 1";
  }
  for (const double s : g.Spacing)
  {
    if (!(s > 0) || !std::isfinite(s))
    {
      return "the voxel spacing must be positive and finite";
    }
  }
  if (grid.Material.size() != g.NumberOfVoxels() || g.NumberOfVoxels() == 0)
  {
    return "the label grid is empty or does not match its dimensions";
  }
  if (!FaceIndexer(g).Fits())
  {
    return "the volume is too large for the density map: a face is indexed in 32 bits, "
           "log2(2n - 1) bits an axis of n voxels (1024 x 1024 x 512 voxels fit)";
  }
  if (!userDensity.empty() && userDensity.size() != g.NumberOfVoxels())
  {
    return "the user density must have one value per voxel";
  }
  if (grid.NumberOfDomainVoxels() == 0)
  {
    return "every voxel is background: there is no domain to make a density for";
  }
  return {};
}

MedialAxisDensityResult MedialAxisDensity::Run(const LabelGrid& grid,
  const std::vector<float>& userDensity,
  Progress& progress) const
{
  MedialAxisDensityResult result;
  result.Message = this->Validate(grid, userDensity);
  if (!result.Message.empty())
  {
    result.Reason = StopReason::Error;
    return result;
  }
  const double finest =
    *std::min_element(grid.Geometry.Spacing.begin(), grid.Geometry.Spacing.end());
  return finest != 1.0 ? this->RunInFinestUnits(LabelGrid(grid), userDensity, finest, progress)
                       : this->RunAtUnitSpacing(grid, userDensity, progress);
}

MedialAxisDensityResult MedialAxisDensity::Run(LabelGrid&& grid,
  const std::vector<float>& userDensity,
  Progress& progress) const
{
  MedialAxisDensityResult result;
  result.Message = this->Validate(grid, userDensity);
  if (!result.Message.empty())
  {
    result.Reason = StopReason::Error;
    return result;
  }
  const double finest =
    *std::min_element(grid.Geometry.Spacing.begin(), grid.Geometry.Spacing.end());
  return finest != 1.0 ? this->RunInFinestUnits(std::move(grid), userDensity, finest, progress)
                       : this->RunAtUnitSpacing(grid, userDensity, progress);
}

// Scale-free: the same computation in units of the finest spacing (ties between distances are
// then as exact as at spacing 1, and any positive finite spacing works), with the lengths
// scaled back to physical units at the end. The grid is ours: rescaled in place, no copy of
// its materials.
MedialAxisDensityResult MedialAxisDensity::RunInFinestUnits(LabelGrid&& grid,
  const std::vector<float>& userDensity,
  double finest,
  Progress& progress) const
{
  for (double& s : grid.Geometry.Spacing)
  {
    s /= finest;
  }
  MedialAxisDensityParameters unit = this->Parameters;
  unit.MinimumSize /= finest;
  unit.MaximumSize /= finest;
  MedialAxisDensityResult result = MedialAxisDensity(unit).Run(grid, userDensity, progress);
  const float scale = static_cast<float>(finest);
  for (std::vector<float>* lengths : { &result.Distance, &result.LocalFeatureSize })
  {
    for (float& v : *lengths)
    {
      v = v > 0 ? v * scale : v; // -1: no boundary
    }
  }
  result.MinimumSize *= finest;
  result.MaximumSize *= finest;
  // h scaled back stays within the physical clamps exactly (a user's MaximumSize 20 is 20,
  // not 20 + 1 ulp after the round trip through voxel units).
  const float lowest = static_cast<float>(
    this->Parameters.MinimumSize > 0 ? this->Parameters.MinimumSize : result.MinimumSize);
  const float highest = static_cast<float>(
    this->Parameters.MaximumSize > 0 ? this->Parameters.MaximumSize : result.MaximumSize);
  for (float& v : result.Size)
  {
    v = v > 0 ? std::min(std::max(v * scale, lowest), highest) : v; // 0: outside the domain
  }
  return result;
}

// The steps of section 2 at unit finest spacing: boundary distance, medial axis, local feature
// size, sizing field, density. Every step's workers poll one stop flag.
MedialAxisDensityResult MedialAxisDensity::RunAtUnitSpacing(const LabelGrid& grid,
  const std::vector<float>& userDensity,
  Progress& progress) const
{
  MedialAxisDensityResult result;
  const int threads = ResolveThreads(this->Parameters.NumberOfThreads);
  const std::size_t n = grid.Geometry.NumberOfVoxels();
  const ProgressRange range(&progress);
  StopFlag stop(&progress);
  const auto aborted = [&result, &stop]()
  {
    if (!stop.Requested() && !stop.Poll())
    {
      return false;
    }
    result = MedialAxisDensityResult();
    result.Reason = StopReason::Aborted;
    result.Message = "aborted";
    return true;
  };
  range.Report(0.0, "Distance transform");
  DistanceField distance = BoundaryDistanceTransform(grid, threads, &stop);
  DistanceWorkspace workspace; // handed from step to step (see DistanceWorkspace)
  if (aborted())
  {
    return result;
  }
  result.NumberOfBoundaryFaces = distance.NumberOfBoundaryFaces;
  const bool uniform = this->Parameters.Uniform || result.NumberOfBoundaryFaces == 0;
  const bool keep = this->Parameters.KeepFeatureArrays;
  if (result.NumberOfBoundaryFaces == 0)
  {
    // One label fills the whole image: no feature anywhere. The documented result is
    // Distance = -1 and a uniform density.
    AssignLarge(result.LocalFeatureSize, n, 0.0f, threads);
    AssignLarge(result.Distance, n, -1.0f, threads);
    AssignLarge(result.MedialAxis, n, std::uint8_t(0), threads);
    result.Message = "the volume has no boundary (a single label and no background): the "
                     "density is uniform";
  }
  else if (!this->MedialAxisAndFeatureSize(
             grid, range.Sub(0.4, 0.7), stop, distance, workspace, result))
  {
    aborted(); // the step stopped: the result says so
    return result;
  }
  range.Report(0.7, "Sizing field");
  FreeUnless(keep, result.MedialAxis);
  if (!uniform)
  {
    // Size (h) is made by the propagation once its seeds are set (one array less beside them).
    result.NumberOfSizingRounds =
      this->SizingField(grid, distance.Feature, workspace, stop, result);
  }
  else
  {
    AssignLarge(result.Size, n, 0.0f, threads);
    this->UniformSize(grid, result);
  }
  FreeUnless(keep, result.LocalFeatureSize);
  if (aborted())
  {
    return result;
  }
  range.Report(0.9, "Density");
  const std::string error = this->Normalise(grid, userDensity, result);
  if (!error.empty())
  {
    result = MedialAxisDensityResult();
    result.Reason = StopReason::Error;
    result.Message = error;
    return result;
  }
  FreeUnless(keep, result.Size);
  range.Report(1.0, "Density");
  return result;
}

// The medial axis (from the boundary distance's features) and the local feature size; the
// distance moves into the result. False when stopped.
bool MedialAxisDensity::MedialAxisAndFeatureSize(const LabelGrid& grid,
  const ProgressRange& range,
  StopFlag& stop,
  DistanceField& distance,
  DistanceWorkspace& workspace,
  MedialAxisDensityResult& result) const
{
  const int threads = ResolveThreads(this->Parameters.NumberOfThreads);
  const bool keep = this->Parameters.KeepFeatureArrays;
  range.Report(0.0, "Medial axis");
  result.MedialAxis =
    ComputeMedialAxis(grid, distance, this->Parameters.MedialAxisPruning, threads, &stop);
  if (stop.Requested() || stop.Poll())
  {
    return false;
  }
  result.NumberOfMedialVoxels = static_cast<std::size_t>(
    std::count(result.MedialAxis.begin(), result.MedialAxis.end(), std::uint8_t(1)));
  // Without any medial voxel (only specks), the deepest distance stands in for the feature
  // size. The distance is dead after it unless it is an output: freed before the feature size's
  // transform and array (the stage's peak).
  const std::vector<float>& d = distance.Distance;
  const float deepest = ParallelReduce<float>(
    0,
    std::int64_t(d.size()),
    std::int64_t(1) << 16,
    threads,
    &stop,
    0.0f,
    [&](std::int64_t lo, std::int64_t hi)
    {
      float deep = 0;
      for (std::int64_t p = lo; p < hi; ++p)
      {
        deep = grid.Material[p] == Outside ? deep : std::max(deep, d[p]);
      }
      return deep;
    },
    [](float a, float b) { return std::max(a, b); });
  if (keep)
  {
    result.Distance = std::move(distance.Distance);
  }
  std::vector<float>().swap(distance.Distance); // moved out, or dead
  range.Report(0.5, "Local feature size");
  this->LocalFeatureSize(grid, deepest, workspace, stop, result);
  return !stop.Requested();
}

// h is the constant (domain volume / NumberOfVertices)^(1/3) on the domain.
void MedialAxisDensity::UniformSize(const LabelGrid& grid, MedialAxisDensityResult& result) const
{
  const double volume = grid.NumberOfDomainVoxels() * grid.Geometry.VoxelVolume();
  const float h = static_cast<float>(std::cbrt(volume / this->Parameters.NumberOfVertices));
  for (std::size_t p = 0; p < result.Size.size(); ++p)
  {
    result.Size[p] = grid.Material[p] == Outside ? 0.0f : h;
  }
  result.MinimumSize = result.MaximumSize = h;
}

// lfs(y) = distance from the boundary point y of a voxel to the nearest medial voxel
// (Documentation/Algorithm.md section 2), by a second exact transform whose sites are the medial
// voxels.
void MedialAxisDensity::LocalFeatureSize(const LabelGrid& grid,
  float deepest,
  DistanceWorkspace& workspace,
  StopFlag& stop,
  MedialAxisDensityResult& result) const
{
  const GridGeometry& g = grid.Geometry;
  const int threads = ResolveThreads(this->Parameters.NumberOfThreads);
  std::vector<std::uint32_t>& nearest = workspace.F;
  SiteDistanceTransform(g, result.MedialAxis, threads, workspace.G, nearest, &stop);
  // The squared distances are dead: their storage becomes the feature size (0 but at the
  // boundary points), no fresh pages next to the transform's.
  result.LocalFeatureSize = std::move(workspace.G);
  ForEachVoxel(
    g.NumberOfVoxels(), threads, [&](std::size_t q) { result.LocalFeatureSize[q] = 0.0f; });
  // deepest: the feature size where no medial voxel is found (only specks). A boundary face is
  // at least half a voxel from any voxel centre: the floor.
  const double floor = 0.5 * *std::min_element(g.Spacing.begin(), g.Spacing.end());
  ParallelFor(0,
    g.Dims[2],
    1,
    threads,
    &stop,
    [&](std::int64_t k, std::int64_t, int)
    {
      for (int j = 0; j < g.Dims[1]; ++j)
        for (int i = 0; i < g.Dims[0]; ++i)
        {
          const std::size_t p = g.Index(i, j, int(k));
          Vec3 beta;
          if (grid.Material[p] == Outside || !BoundaryPoint(grid, i, j, int(k), beta))
          {
            continue;
          }
          double lfs = deepest;
          if (nearest[p] != NoFeature)
          {
            int mi, mj, mk;
            g.IJK(nearest[p], mi, mj, mk);
            lfs = Distance(beta, g.Centre(mi, mj, mk));
          }
          result.LocalFeatureSize[p] = static_cast<float>(std::max(lfs, floor));
        }
    });
  // Freed before the sizing field allocates h: that reuses these pages, the peak stays lower.
  std::vector<std::uint32_t>().swap(nearest);
}

// h(x) = min over boundary voxels y of lfs(y) + K |x - y| (Alliez et al. 2005, see
// Density/SizingPropagation), clamped. feature (the nearest face of each voxel) is used up: the
// sites overwrite it, then it is freed. Returns the number of rounds (incomplete when stopped:
// the caller checks the flag).
int MedialAxisDensity::SizingField(const LabelGrid& grid,
  std::vector<std::uint32_t>& feature,
  DistanceWorkspace& workspace,
  StopFlag& stop,
  MedialAxisDensityResult& result) const
{
  const int threads = ResolveThreads(this->Parameters.NumberOfThreads);
  const int rounds = PropagateSizes(grid,
    this->Parameters.Gradation,
    result.LocalFeatureSize,
    this->Parameters.KeepFeatureArrays,
    feature,
    workspace,
    result.Size,
    threads,
    stop);
  std::vector<std::uint32_t>().swap(feature); // the sites
  this->ClampSizes(grid, result);
  // The weights are dead: their storage becomes the density (no fresh pages for it).
  result.Density = std::move(workspace.G);
  return rounds;
}

// h within [MinimumSize, MaximumSize] (automatic: the largest spacing, no upper clamp) on the
// domain, 0 outside.
void MedialAxisDensity::ClampSizes(const LabelGrid& grid, MedialAxisDensityResult& result) const
{
  const GridGeometry& g = grid.Geometry;
  const MedialAxisDensityParameters& p = this->Parameters;
  const double maxSpacing = *std::max_element(g.Spacing.begin(), g.Spacing.end());
  result.MaximumSize = p.MaximumSize > 0 ? p.MaximumSize : std::numeric_limits<double>::infinity();
  result.MinimumSize = p.MinimumSize > 0 ? p.MinimumSize : std::min(maxSpacing, result.MaximumSize);
  ForEachVoxel(g.NumberOfVoxels(),
    ResolveThreads(p.NumberOfThreads),
    [&](std::size_t q)
    {
      result.Size[q] = grid.Material[q] == Outside
                         ? 0.0f
                         : static_cast<float>(std::clamp<double>(
                             result.Size[q], result.MinimumSize, result.MaximumSize));
    });
}

// rho = c (h / v)^-5 u, with v the cube root of the voxel volume and c such that the sum over
// the domain voxels of rho^(3/5) (the asymptotic number of CVD sites per voxel, Gersho 1979 in
// 3D) is NumberOfVertices: the integral of rho^(3/5) with volumes in voxels. The sizes enter
// in voxel units, so that the values do not depend on the scale of the image (any positive
// finite spacing: 1e-8 or 1e9 give the density of spacing 1) and stay in the float range.
std::string MedialAxisDensity::Normalise(const LabelGrid& grid,
  const std::vector<float>& userDensity,
  MedialAxisDensityResult& result) const
{
  const GridGeometry& g = grid.Geometry;
  const int threads = ResolveThreads(this->Parameters.NumberOfThreads);
  const bool painted = !userDensity.empty();
  const double voxel = std::cbrt(g.VoxelVolume());
  const double sites = SlabSum(g,
    threads,
    [&](std::size_t p)
    {
      if (grid.Material[p] == Outside)
      {
        return 0.0;
      }
      const double h = result.Size[p] / voxel;
      // pow(1, 0.6) is exactly 1: skipping it leaves the sum unchanged.
      return (painted ? std::pow(double(userDensity[p]), 0.6) : 1.0) / (h * h * h);
    });
  if (!(sites > 0) || !std::isfinite(sites))
  {
    return "the user density is zero on the whole domain";
  }
  const double scale = std::pow(this->Parameters.NumberOfVertices / sites, 5.0 / 3.0);
  const std::int64_t n = static_cast<std::int64_t>(g.NumberOfVoxels());
  ResizeLarge(result.Density, std::size_t(n), threads); // every value is written below
  ForEachVoxel(std::size_t(n),
    threads,
    [&](std::size_t p)
    {
      float rho = 0.0f;
      if (grid.Material[p] != Outside)
      {
        const double h = result.Size[p] / voxel;
        const double u = painted ? userDensity[p] : 1.0;
        rho = static_cast<float>(scale * u / (h * h * h * h * h));
      }
      result.Density[p] = rho;
    });
  return {};
}
} // namespace voxeltet
