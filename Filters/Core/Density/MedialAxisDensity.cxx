#include "Density/MedialAxisDensity.h"

#include "Density/DistanceTransform.h"
#include "Density/LargeArray.h"
#include "Density/MedialAxis.h"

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
constexpr int MaximumSizingRounds = 50;

/// Deterministic sum over the voxels: fixed partials per slab k, added in order.
template<typename Term>
double SlabSum(const GridGeometry& g, int threads, Term&& term)
{
  std::vector<double> partial(g.Dims[2], 0.0);
#pragma omp parallel for schedule(static) num_threads(threads)
  for (int k = 0; k < g.Dims[2]; ++k)
  {
    double sum = 0;
    const std::size_t begin = g.Index(0, 0, k), end = begin + std::size_t(g.Dims[0]) * g.Dims[1];
    for (std::size_t p = begin; p < end; ++p)
    {
      sum += term(p);
    }
    partial[k] = sum;
  }
  double total = 0;
  for (double s : partial)
  {
    total += s;
  }
  return total;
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

double Length(const Vec3& a, const Vec3& b)
{
  return std::sqrt(
    (a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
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
  if (*std::min_element(grid.Geometry.Spacing.begin(), grid.Geometry.Spacing.end()) != 1.0)
  {
    return this->Run(LabelGrid(grid), userDensity, progress); // rescaled on a copy
  }
  const int threads = ResolveThreads(this->Parameters.NumberOfThreads);
  const std::size_t n = grid.Geometry.NumberOfVoxels();
  const auto stop = [&progress](double fraction, const char* phase)
  {
    progress.Report(fraction, phase);
    return progress.ShouldStop();
  };
  stop(0.0, "Distance transform");
  DistanceWorkspace workspace; // handed from step to step (see DistanceWorkspace)
  DistanceField distance = BoundaryDistanceTransform(grid, threads, workspace);
  result.NumberOfBoundaryFaces = distance.NumberOfBoundaryFaces;
  AssignLarge(result.LocalFeatureSize, n, 0.0f, threads);
  bool uniform = this->Parameters.Uniform;
  if (result.NumberOfBoundaryFaces == 0)
  {
    // One label fills the whole image: no feature anywhere. The documented result is
    // Distance = -1 and a uniform density.
    AssignLarge(result.Distance, n, -1.0f, threads);
    AssignLarge(result.MedialAxis, n, std::uint8_t(0), threads);
    uniform = true;
    result.Message = "the volume has no boundary (a single label and no background): the "
                     "density is uniform";
  }
  else
  {
    if (stop(0.4, "Medial axis"))
    {
      result.Reason = StopReason::Aborted;
      return result;
    }
    result.MedialAxis =
      ComputeMedialAxis(grid, distance, this->Parameters.MedialAxisPruning, threads);
    result.NumberOfMedialVoxels = static_cast<std::size_t>(
      std::count(result.MedialAxis.begin(), result.MedialAxis.end(), std::uint8_t(1)));
    result.Distance = std::move(distance.Distance);
    if (stop(0.55, "Local feature size"))
    {
      result.Reason = StopReason::Aborted;
      return result;
    }
    this->LocalFeatureSize(grid, workspace, result);
  }
  if (stop(0.7, "Sizing field"))
  {
    result.Reason = StopReason::Aborted;
    return result;
  }
  AssignLarge(result.Size, n, 0.0f, threads);
  if (!uniform)
  {
    result.NumberOfSizingRounds = this->SizingField(grid, distance.Feature, workspace, result);
  }
  else
  {
    const double volume = grid.NumberOfDomainVoxels() * grid.Geometry.VoxelVolume();
    const float h = static_cast<float>(std::cbrt(volume / this->Parameters.NumberOfVertices));
    for (std::size_t p = 0; p < n; ++p)
    {
      result.Size[p] = grid.Material[p] == Outside ? 0.0f : h;
    }
    result.MinimumSize = result.MaximumSize = h;
  }
  progress.Report(0.9, "Density");
  const std::string error = this->Normalise(grid, userDensity, result);
  if (!error.empty())
  {
    result = MedialAxisDensityResult();
    result.Reason = StopReason::Error;
    result.Message = error;
    return result;
  }
  progress.Report(1.0, "Density");
  return result;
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
  if (finest != 1.0)
  {
    // Scale-free: the same computation in units of the finest spacing (ties between distances
    // are then as exact as at spacing 1, and any positive finite spacing works), with the
    // lengths scaled back to physical units at the end.
    for (double& s : grid.Geometry.Spacing) // the grid is ours: no copy of its materials
    {
      s /= finest;
    }
    MedialAxisDensityParameters unit = this->Parameters;
    unit.MinimumSize /= finest;
    unit.MaximumSize /= finest;
    result =
      MedialAxisDensity(unit).Run(static_cast<const LabelGrid&>(grid), userDensity, progress);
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
  return this->Run(static_cast<const LabelGrid&>(grid), userDensity, progress);
}

// lfs(y) = distance from the boundary point y of a voxel to the nearest medial voxel
// (Documentation/Algorithm.md section 2), by a second exact transform whose sites are the medial
// voxels.
void MedialAxisDensity::LocalFeatureSize(const LabelGrid& grid,
  DistanceWorkspace& workspace,
  MedialAxisDensityResult& result) const
{
  const GridGeometry& g = grid.Geometry;
  const int threads = ResolveThreads(this->Parameters.NumberOfThreads);
  std::vector<std::uint32_t>& nearest = workspace.F;
  SiteDistanceTransform(g, result.MedialAxis, threads, workspace.G, nearest);
  // Without any medial voxel (only specks), the deepest distance stands in for the feature
  // size. A boundary face is at least half a voxel from any voxel centre: the floor.
  float deepest = 0;
  const std::int64_t n = static_cast<std::int64_t>(result.Distance.size());
#pragma omp parallel for schedule(static) num_threads(threads) reduction(max : deepest)
  for (std::int64_t p = 0; p < n; ++p)
  {
    deepest = grid.Material[p] == Outside ? deepest : std::max(deepest, result.Distance[p]);
  }
  const double floor = 0.5 * *std::min_element(g.Spacing.begin(), g.Spacing.end());
#pragma omp parallel for schedule(dynamic) num_threads(threads)
  for (int k = 0; k < g.Dims[2]; ++k)
    for (int j = 0; j < g.Dims[1]; ++j)
      for (int i = 0; i < g.Dims[0]; ++i)
      {
        const std::size_t p = g.Index(i, j, k);
        Vec3 beta;
        if (grid.Material[p] == Outside || !BoundaryPoint(grid, i, j, k, beta))
        {
          continue;
        }
        double lfs = deepest;
        if (nearest[p] != NoFeature)
        {
          int mi, mj, mk;
          g.IJK(nearest[p], mi, mj, mk);
          lfs = Length(beta, g.Centre(mi, mj, mk));
        }
        result.LocalFeatureSize[p] = static_cast<float>(std::max(lfs, floor));
      }
  // Freed before the sizing field allocates h: that reuses these pages, the peak stays lower.
  std::vector<std::uint32_t>().swap(nearest);
}

namespace
{
/// The state of the sizing propagation, per voxel: h (in the result's Size array) and its
/// site y (packed grid coordinates, over the features' storage) with the weight lfs(y) (in
/// the workspace); per axis which grid lines have to be swept again (a voxel on them changed
/// since their last sweep), and per voxel bit `axis` of Changed: h changed since the last
/// sweep of its line along that axis. Only domain voxels are written and read.
///
/// After a forward and a backward sweep a line is at a fixed point: offering a voxel's site
/// to its neighbour on the line changes nothing (the neighbour already has that site or a
/// better one). An offer between two voxels that have not changed since is still a no-op, so
/// the sweeps make only the offers that touch a changed voxel: the same updates in the same
/// order as sweeping every voxel of every dirty line.
struct Sizing
{
  const LabelGrid& Grid;
  double K;
  FaceIndexer Packer;
  float* H;
  std::uint32_t* Site;
  float* Weight;
  std::uint8_t* Changed = nullptr;
  std::array<std::vector<std::atomic<std::uint8_t>>, 3> Dirty;

  Sizing(const LabelGrid& grid,
    double k,
    std::vector<float>& h,
    std::vector<std::uint32_t>& site,
    DistanceWorkspace& workspace)
    : Grid(grid)
    , K(k)
    , Packer(grid.Geometry)
  {
    const std::size_t n = grid.Geometry.NumberOfVoxels();
    ResizeLarge(h, n);
    ResizeLarge(workspace.G, n);
    ResizeLarge(site, n);
    H = h.data();
    Weight = workspace.G.data();
    Site = site.data();
    const auto& d = grid.Geometry.Dims;
    const std::size_t lines[3] = {
      std::size_t(d[1]) * d[2], std::size_t(d[0]) * d[2], std::size_t(d[0]) * d[1]
    };
    for (int a = 0; a < 3; ++a)
    {
      Dirty[a] = std::vector<std::atomic<std::uint8_t>>(lines[a]);
      for (auto& flag : Dirty[a])
      {
        flag.store(1, std::memory_order_relaxed);
      }
    }
  }
  void SetSite(std::size_t p, int i, int j, int k, float weight)
  {
    Site[p] = Packer.Pack(2 * i, 2 * j, 2 * k);
    Weight[p] = weight;
  }
  /// lfs(y) + K |x - y| for voxel x = (i,j,k) and the site of voxel q.
  float Candidate(int i, int j, int k, std::size_t q) const
  {
    int y[3];
    Packer.Decode(Site[q], y[0], y[1], y[2]);
    const Vec3& s = Grid.Geometry.Spacing;
    const double dx = (i - y[0] / 2) * s[0], dy = (j - y[1] / 2) * s[1], dz = (k - y[2] / 2) * s[2];
    return static_cast<float>(Weight[q] + K * std::sqrt(dx * dx + dy * dy + dz * dz));
  }
  /// The line along `axis` through voxel c.
  std::size_t Line(int axis, const int* c) const
  {
    const auto& d = Grid.Geometry.Dims;
    return axis == 0 ? c[1] + std::size_t(d[1]) * c[2]
                     : c[0] + std::size_t(d[0]) * (axis == 1 ? c[2] : c[1]);
  }
  /// Forward and backward sweeps along the dirty lines of one axis; false if nothing changed.
  bool Sweep(int axis, int threads);
};

/// What an offer reads and writes, as plain pointers in a local copy: the change bits are
/// bytes, and a byte store may alias anything, so members reached through a Sizing& would be
/// reloaded after each one.
struct OfferView
{
  const std::int32_t* Material;
  float* H;
  std::uint32_t* Site;
  float* Weight;
  std::uint8_t* Changed;
  std::atomic<std::uint8_t>* Dirty[3];
  FaceIndexer Packer;
  double Spacing[3];
  double K;
  std::size_t Nx, Ny;

  explicit OfferView(Sizing& sizing)
    : Material(sizing.Grid.Material.data())
    , H(sizing.H)
    , Site(sizing.Site)
    , Weight(sizing.Weight)
    , Changed(sizing.Changed)
    , Dirty{ sizing.Dirty[0].data(), sizing.Dirty[1].data(), sizing.Dirty[2].data() }
    , Packer(sizing.Packer)
    , Spacing{ sizing.Grid.Geometry.Spacing[0],
      sizing.Grid.Geometry.Spacing[1],
      sizing.Grid.Geometry.Spacing[2] }
    , K(sizing.K)
    , Nx(sizing.Grid.Geometry.Dims[0])
    , Ny(sizing.Grid.Geometry.Dims[1])
  {
  }
  /// Offers the site of voxel q to voxel p at c; true when h(p) decreased. MarkChanged false:
  /// the change bits are not written (the first sweep along x: they are all set afterwards).
  template<bool MarkChanged = true>
  bool Offer(std::size_t p, const int* c, std::size_t q, int axis) const
  {
    // H[p] is always the candidate of p's own site (weight included), and a candidate is at
    // least the site's weight (K > 0): these tests reject without the square root, with the
    // same outcome as the comparison below.
    if (Material[q] == Outside || Site[q] == Site[p] || !(Weight[q] < H[p]))
    {
      return false;
    }
    int y[3];
    Packer.Decode(Site[q], y[0], y[1], y[2]);
    const double dx = (c[0] - y[0] / 2) * Spacing[0], dy = (c[1] - y[1] / 2) * Spacing[1],
                 dz = (c[2] - y[2] / 2) * Spacing[2];
    // Without the square root: here H[p] > Weight[q] >= 0, and K |x - y| > H[p] - Weight[q]
    // + 1e-6 H[p] leaves a candidate above H[p] by far more than its rounding (~1e-15 H[p]):
    // rejected below too.
    const double d2 = dx * dx + dy * dy + dz * dz;
    const double bound = (double(H[p]) - Weight[q]) + 1e-6 * H[p];
    if (K * K * d2 > bound * bound)
    {
      return false;
    }
    // The same expression as Sizing::Candidate: the same bits.
    const float candidate = static_cast<float>(Weight[q] + K * std::sqrt(d2));
    if (!(candidate < H[p]))
    {
      return false;
    }
    H[p] = candidate;
    Site[p] = Site[q];
    Weight[p] = Weight[q];
    // The lines through p along the other axes (Sizing::Line) must be swept again.
    const std::size_t lines[3] = { c[1] + Ny * c[2], c[0] + Nx * c[2], c[0] + Nx * c[1] };
    std::uint8_t bits = 0;
    for (int b = 0; b < 3; ++b)
    {
      if (b != axis) // this sweep already carries the change along its own line
      {
        // Other threads set the same flags: test first, a line already set stays shared
        // in both caches instead of bouncing between them.
        std::atomic<std::uint8_t>& flag = Dirty[b][lines[b]];
        if (flag.load(std::memory_order_relaxed) == 0)
        {
          flag.store(1, std::memory_order_relaxed);
        }
        bits |= std::uint8_t(1 << b);
      }
    }
    if (MarkChanged)
    {
      Changed[p] |= bits;
    }
    return true;
  }
};

bool Sizing::Sweep(int axis, int threads)
{
  const GridGeometry& g = Grid.Geometry;
  const int nx = g.Dims[0], n = g.Dims[axis];
  const int inner = axis == 0 ? 1 : 0, outer = axis == 2 ? 1 : 2;
  const std::size_t strides[3] = { 1, std::size_t(nx), std::size_t(nx) * g.Dims[1] };
  const std::size_t stride = strides[axis];
  const std::int32_t* material = Grid.Material.data();
  std::uint8_t* changedBits = this->Changed;
  const std::uint8_t bit = std::uint8_t(1 << axis), keep = std::uint8_t(~bit);
  // Few dirty lines (the last rounds): one thread, no fork and barrier per sweep.
  std::size_t dirtyLines = 0;
  for (const auto& flag : Dirty[axis])
  {
    dirtyLines += flag.load(std::memory_order_relaxed);
  }
  const int team = dirtyLines < 64 ? 1 : threads;
  bool changed = false;
  if (axis == 0)
  {
    // The lines are contiguous rows. Dynamic: the dirty lines gather in a few slabs.
#pragma omp parallel num_threads(team) reduction(|| : changed)
    {
      const OfferView view(*this);
#pragma omp for schedule(dynamic, 1)
      for (int v = 0; v < g.Dims[outer]; ++v)
        for (int u = 0; u < g.Dims[inner]; ++u)
        {
          int c[3] = { 0, u, v };
          if (Dirty[0][Line(0, c)].exchange(0, std::memory_order_relaxed) == 0)
          {
            continue;
          }
          const std::size_t start = g.Index(0, u, v);
          // prev: the voxel before p changed (since the last sweep of the line, or just now).
          bool prev = (changedBits[start] & bit) != 0;
          for (int t = 1; t < n; ++t)
          {
            const std::size_t p = start + t;
            bool current = (changedBits[p] & bit) != 0;
            c[0] = t;
            if ((prev || current) && material[p] != Outside && view.Offer(p, c, p - 1, 0))
            {
              changed = current = true;
              changedBits[p] |= bit;
            }
            prev = current;
          }
          prev = (changedBits[start + n - 1] & bit) != 0;
          changedBits[start + n - 1] &= keep;
          for (int t = n - 2; t >= 0; --t)
          {
            const std::size_t p = start + t;
            bool current = (changedBits[p] & bit) != 0;
            c[0] = t;
            if ((prev || current) && material[p] != Outside && view.Offer(p, c, p + 1, 0))
            {
              changed = current = true;
            }
            changedBits[p] &= keep; // the line is at a fixed point up to p
            prev = current;
          }
        }
    }
    return changed;
  }
  // Lines along y or z: the nx lines of one outer coordinate advance together, a contiguous
  // row of x per step instead of a cache line per voxel. Each line still gets its forward
  // then its backward sweep, and a sweep only touches its own line: the same result.
#pragma omp parallel num_threads(team) reduction(|| : changed)
  {
    std::vector<std::uint8_t> dirty(nx), prev(nx);
    const OfferView view(*this);
#pragma omp for schedule(dynamic, 1)
    for (int v = 0; v < g.Dims[outer]; ++v)
    {
      bool any = false;
      for (int i = 0; i < nx; ++i)
      {
        dirty[i] = Dirty[axis][i + std::size_t(nx) * v].exchange(0, std::memory_order_relaxed);
        any = any || dirty[i];
      }
      if (!any)
      {
        continue;
      }
      int c[3];
      c[outer] = v;
      const auto row = [&](int t) { return axis == 1 ? g.Index(0, t, v) : g.Index(0, v, t); };
      for (int i = 0; i < nx; ++i)
      {
        prev[i] = dirty[i] && (changedBits[row(0) + i] & bit) != 0;
      }
      for (int t = 1; t < n; ++t)
      {
        c[axis] = t;
        const std::size_t start = row(t);
        for (int i = 0; i < nx; ++i)
        {
          const std::size_t p = start + i;
          bool current = dirty[i] && (changedBits[p] & bit) != 0;
          c[0] = i;
          if ((prev[i] || current) && material[p] != Outside && view.Offer(p, c, p - stride, axis))
          {
            changed = current = true;
            changedBits[p] |= bit;
          }
          prev[i] = current;
        }
      }
      {
        const std::size_t start = row(n - 1);
        for (int i = 0; i < nx; ++i)
        {
          prev[i] = dirty[i] && (changedBits[start + i] & bit) != 0;
          changedBits[start + i] &= dirty[i] ? keep : std::uint8_t(0xFF);
        }
      }
      for (int t = n - 2; t >= 0; --t)
      {
        c[axis] = t;
        const std::size_t start = row(t);
        for (int i = 0; i < nx; ++i)
        {
          const std::size_t p = start + i;
          bool current = dirty[i] && (changedBits[p] & bit) != 0;
          c[0] = i;
          if ((prev[i] || current) && material[p] != Outside && view.Offer(p, c, p + stride, axis))
          {
            changed = current = true;
          }
          changedBits[p] &= dirty[i] ? keep : std::uint8_t(0xFF);
          prev[i] = current;
        }
      }
    }
  }
  return changed;
}
} // namespace

// h(x) = min over boundary voxels y of lfs(y) + K |x - y| (Alliez et al. 2005), clamped.
// Start from the nearest boundary face's voxel, then propagate sites along the grid lines
// until nothing changes: then h(p) <= h(q) + K |p - q| for all 6-neighbours (K-Lipschitz).
// feature (the nearest face of each voxel) is used up: the sites overwrite it, then it is freed.
int MedialAxisDensity::SizingField(const LabelGrid& grid,
  std::vector<std::uint32_t>& feature,
  DistanceWorkspace& workspace,
  MedialAxisDensityResult& result) const
{
  const GridGeometry& g = grid.Geometry;
  const int threads = ResolveThreads(this->Parameters.NumberOfThreads);
  const std::size_t n = g.NumberOfVoxels();
  // The sites are written over the features, in place: the seed of p reads only feature[p].
  Sizing sizing(grid, this->Parameters.Gradation, result.Size, feature, workspace);
  const FaceIndexer faces(g);
  const int nx = g.Dims[0];
  // The seeds, each row of x followed at once by the first sweep of its line along x (while
  // the row is in cache): that sweep only reads and writes its own line, and in the first
  // round every voxel counts as changed, so every offer is made, as in Sizing::Sweep.
  bool firstSweepChanged = false;
#pragma omp parallel num_threads(threads) reduction(|| : firstSweepChanged)
  {
    const OfferView view(sizing);
#pragma omp for schedule(dynamic)
    for (int k = 0; k < g.Dims[2]; ++k)
      for (int j = 0; j < g.Dims[1]; ++j)
      {
        const std::size_t start = g.Index(0, j, k);
        for (int i = 0; i < nx; ++i)
        {
          const std::size_t p = start + i;
          if (grid.Material[p] == Outside)
          {
            continue;
          }
          // The two voxels of the nearest face: take the one of p's material, else the other.
          int twice[3], lo[3], hi[3];
          faces.Decode(feature[p], twice[0], twice[1], twice[2]);
          for (int a = 0; a < 3; ++a)
          {
            lo[a] = twice[a] / 2;
            hi[a] = (twice[a] + 1) / 2;
          }
          const int* side = hi;
          std::size_t y = g.Index(hi[0], hi[1], hi[2]);
          if (grid.Material[y] != grid.Material[p] || result.LocalFeatureSize[y] == 0)
          {
            const std::size_t other = g.Index(lo[0], lo[1], lo[2]);
            side = result.LocalFeatureSize[other] > 0 ? lo : hi;
            y = result.LocalFeatureSize[other] > 0 ? other : y;
          }
          sizing.SetSite(p, side[0], side[1], side[2], result.LocalFeatureSize[y]);
          sizing.H[p] = sizing.Candidate(i, j, k, p);
        }
        // The change bits do not exist yet: every one would be set here anyway.
        int c[3] = { 0, j, k };
        for (int t = 1; t < nx; ++t)
        {
          const std::size_t p = start + t;
          c[0] = t;
          if (grid.Material[p] != Outside && view.Offer<false>(p, c, p - 1, 0))
          {
            firstSweepChanged = true;
          }
        }
        for (int t = nx - 2; t >= 0; --t)
        {
          const std::size_t p = start + t;
          c[0] = t;
          if (grid.Material[p] != Outside && view.Offer<false>(p, c, p + 1, 0))
          {
            firstSweepChanged = true;
          }
        }
        sizing.Dirty[0][sizing.Line(0, c)].store(0, std::memory_order_relaxed);
      }
  }
  // After the first sweep along x: every voxel changed for y and z, none for x (its lines
  // are at a fixed point).
  std::vector<std::uint8_t> changedBits;
  AssignLarge(changedBits, n, std::uint8_t(6), threads);
  sizing.Changed = changedBits.data();
  int rounds = 0;
  for (bool changed = true; changed && rounds < MaximumSizingRounds; ++rounds)
  {
    changed = rounds == 0 && firstSweepChanged;
    for (int axis = rounds == 0 ? 1 : 0; axis < 3; ++axis)
    {
      changed = sizing.Sweep(axis, threads) || changed;
    }
  }
  std::vector<std::uint8_t>().swap(changedBits);
  std::vector<std::uint32_t>().swap(feature); // the sites
  const MedialAxisDensityParameters& p = this->Parameters;
  const double maxSpacing = *std::max_element(g.Spacing.begin(), g.Spacing.end());
  result.MaximumSize = p.MaximumSize > 0 ? p.MaximumSize : std::numeric_limits<double>::infinity();
  result.MinimumSize = p.MinimumSize > 0 ? p.MinimumSize : std::min(maxSpacing, result.MaximumSize);
  const std::int64_t count = static_cast<std::int64_t>(n);
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::int64_t q = 0; q < count; ++q)
  {
    result.Size[q] = grid.Material[q] == Outside
                       ? 0.0f
                       : static_cast<float>(std::clamp<double>(
                           result.Size[q], result.MinimumSize, result.MaximumSize));
  }
  // The weights are dead: their storage becomes the density (no fresh pages for it).
  result.Density = std::move(workspace.G);
  return rounds;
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
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::int64_t p = 0; p < n; ++p)
  {
    float rho = 0.0f;
    if (grid.Material[p] != Outside)
    {
      const double h = result.Size[p] / voxel;
      const double u = painted ? userDensity[p] : 1.0;
      rho = static_cast<float>(scale * u / (h * h * h * h * h));
    }
    result.Density[p] = rho;
  }
  return {};
}
} // namespace voxeltet
