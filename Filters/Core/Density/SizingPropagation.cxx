// The propagation of the sizing field h (Documentation/Algorithm.md section 2): seeds from the
// nearest boundary face, then forward and backward sweeps along the grid lines that changed,
// axis after axis, until nothing changes.
#include "Density/SizingPropagation.h"

#include "Density/DistanceTransform.h"
#include "Density/LargeArray.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>

namespace voxeltet
{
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
struct OfferView;

struct Sizing
{
  const LabelGrid& Grid;
  double K;
  FaceIndexer Packer;
  float* H = nullptr;
  std::uint32_t* Site;
  float* Weight;
  std::uint8_t* Changed = nullptr;
  std::array<std::vector<std::atomic<std::uint8_t>>, 3> Dirty;

  Sizing(const LabelGrid& grid,
    double k,
    std::vector<std::uint32_t>& site,
    DistanceWorkspace& workspace)
    : Grid(grid)
    , K(k)
    , Packer(grid.Geometry)
  {
    const std::size_t n = grid.Geometry.NumberOfVoxels();
    // H is set once the seeds have read the local feature size (SeedSites), not beside it.
    ResizeLarge(workspace.G, n);
    ResizeLarge(site, n);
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
  /// Forward and backward sweeps along the dirty lines of one axis; false if nothing changed
  /// (or stopped: the caller checks the flag).
  bool Sweep(int axis, int threads, StopFlag& stop);
  bool SweepRowsX(const OfferView& view, int v);
  bool SweepPlane(const OfferView& view, int axis, int v);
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

// The lines are contiguous rows. prev: the voxel before p changed (since the last sweep of
// the line, or just now).
bool Sizing::SweepRowsX(const OfferView& view, int v)
{
  const GridGeometry& g = Grid.Geometry;
  const int n = g.Dims[0];
  const std::int32_t* material = Grid.Material.data();
  std::uint8_t* changedBits = this->Changed;
  const std::uint8_t bit = 1, keep = std::uint8_t(~bit);
  bool changed = false;
  for (int u = 0; u < g.Dims[1]; ++u)
  {
    int c[3] = { 0, u, v };
    if (Dirty[0][Line(0, c)].exchange(0, std::memory_order_relaxed) == 0)
    {
      continue;
    }
    const std::size_t start = g.Index(0, u, v);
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
  return changed;
}

// Lines along y or z: the nx lines of one outer coordinate v advance together, a contiguous
// row of x per step instead of a cache line per voxel. Each line still gets its forward then
// its backward sweep, and a sweep only touches its own line: the same result.
bool Sizing::SweepPlane(const OfferView& view, int axis, int v)
{
  const GridGeometry& g = Grid.Geometry;
  const int nx = g.Dims[0], n = g.Dims[axis];
  const std::size_t stride = axis == 1 ? std::size_t(nx) : std::size_t(nx) * g.Dims[1];
  const std::int32_t* material = Grid.Material.data();
  std::uint8_t* changedBits = this->Changed;
  const std::uint8_t bit = std::uint8_t(1 << axis), keep = std::uint8_t(~bit);
  std::vector<std::uint8_t> dirty(nx), prev(nx);
  bool any = false;
  for (int i = 0; i < nx; ++i)
  {
    dirty[i] = Dirty[axis][i + std::size_t(nx) * v].exchange(0, std::memory_order_relaxed);
    any = any || dirty[i];
  }
  if (!any)
  {
    return false;
  }
  bool changed = false;
  int c[3];
  c[axis == 2 ? 1 : 2] = v;
  const auto row = [&](int t) { return axis == 1 ? g.Index(0, t, v) : g.Index(0, v, t); };
  // One step t of the sweep (forward: from t - 1, else from t + 1) for the dirty lines.
  const auto step = [&](int t, bool forward)
  {
    c[axis] = t;
    const std::size_t start = row(t);
    for (int i = 0; i < nx; ++i)
    {
      const std::size_t p = start + i;
      bool current = dirty[i] && (changedBits[p] & bit) != 0;
      c[0] = i;
      if ((prev[i] || current) && material[p] != Outside &&
          view.Offer(p, c, forward ? p - stride : p + stride, axis))
      {
        changed = current = true;
        changedBits[p] |= forward ? bit : std::uint8_t(0);
      }
      if (!forward)
      {
        changedBits[p] &= dirty[i] ? keep : std::uint8_t(0xFF);
      }
      prev[i] = current;
    }
  };
  for (int i = 0; i < nx; ++i)
  {
    prev[i] = dirty[i] && (changedBits[row(0) + i] & bit) != 0;
  }
  for (int t = 1; t < n; ++t)
  {
    step(t, true);
  }
  const std::size_t last = row(n - 1);
  for (int i = 0; i < nx; ++i)
  {
    prev[i] = dirty[i] && (changedBits[last + i] & bit) != 0;
    changedBits[last + i] &= dirty[i] ? keep : std::uint8_t(0xFF);
  }
  for (int t = n - 2; t >= 0; --t)
  {
    step(t, false);
  }
  return changed;
}

bool Sizing::Sweep(int axis, int threads, StopFlag& stop)
{
  const GridGeometry& g = Grid.Geometry;
  const int outer = axis == 2 ? 1 : 2;
  // Few dirty lines (the last rounds): one thread, no fork and barrier per sweep.
  std::size_t dirtyLines = 0;
  for (const auto& flag : Dirty[axis])
  {
    dirtyLines += flag.load(std::memory_order_relaxed);
  }
  const int team = dirtyLines < 64 ? 1 : threads;
  // Chunks of one outer coordinate, handed out dynamically: the dirty lines gather in a few
  // slabs. The lines of a chunk are disjoint from every other chunk's.
  return ParallelReduce<int>(
           0,
           g.Dims[outer],
           1,
           team,
           &stop,
           0,
           [&](std::int64_t v, std::int64_t)
           {
             const OfferView view(*this);
             return int(
               axis == 0 ? this->SweepRowsX(view, int(v)) : this->SweepPlane(view, axis, int(v)));
           },
           [](int a, int b) { return a | b; }) != 0;
}

/// The seeds of the row (j, k): the site of each domain voxel is the voxel of its nearest
/// face that has p's material, else the other one, with that voxel's local feature size as its
/// weight.
void SeedSites(Sizing& sizing,
  const FaceIndexer& faces,
  const std::vector<std::uint32_t>& feature,
  const std::vector<float>& lfs,
  int j,
  int k)
{
  const LabelGrid& grid = sizing.Grid;
  const GridGeometry& g = grid.Geometry;
  const int nx = g.Dims[0];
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
    if (grid.Material[y] != grid.Material[p] || lfs[y] == 0)
    {
      const std::size_t other = g.Index(lo[0], lo[1], lo[2]);
      side = lfs[other] > 0 ? lo : hi;
      y = lfs[other] > 0 ? other : y;
    }
    sizing.SetSite(p, side[0], side[1], side[2], lfs[y]);
  }
}

/// The row (j, k)'s h from its seeds, and its first sweep along x (while the row is in cache):
/// that sweep only reads and writes its own line, and in the first round every voxel counts as
/// changed, so every offer is made, as in Sizing::Sweep. Returns whether that sweep changed h.
bool SeedRow(Sizing& sizing, int j, int k)
{
  const LabelGrid& grid = sizing.Grid;
  const GridGeometry& g = grid.Geometry;
  const int nx = g.Dims[0];
  const std::size_t start = g.Index(0, j, k);
  for (int i = 0; i < nx; ++i)
  {
    const std::size_t p = start + i;
    if (grid.Material[p] != Outside)
    {
      sizing.H[p] = sizing.Candidate(i, j, k, p);
    }
  }
  // The change bits do not exist yet: every one would be set here anyway.
  const OfferView view(sizing);
  bool changed = false;
  int c[3] = { 0, j, k };
  for (int t = 1; t < nx; ++t)
  {
    const std::size_t p = start + t;
    c[0] = t;
    changed = (grid.Material[p] != Outside && view.Offer<false>(p, c, p - 1, 0)) || changed;
  }
  for (int t = nx - 2; t >= 0; --t)
  {
    const std::size_t p = start + t;
    c[0] = t;
    changed = (grid.Material[p] != Outside && view.Offer<false>(p, c, p + 1, 0)) || changed;
  }
  sizing.Dirty[0][sizing.Line(0, c)].store(0, std::memory_order_relaxed);
  return changed;
}
} // namespace

int PropagateSizes(const LabelGrid& grid,
  double gradation,
  std::vector<float>& localFeatureSize,
  bool keepFeatureSize,
  std::vector<std::uint32_t>& feature,
  DistanceWorkspace& workspace,
  std::vector<float>& size,
  int threads,
  StopFlag& stop)
{
  const GridGeometry& g = grid.Geometry;
  // The sites are written over the features, in place: the seed of p reads only feature[p].
  Sizing sizing(grid, gradation, feature, workspace);
  const FaceIndexer faces(g);
  ParallelFor(0,
    g.Dims[2],
    1,
    threads,
    &stop,
    [&](std::int64_t k, std::int64_t, int)
    {
      for (int j = 0; j < g.Dims[1]; ++j)
      {
        SeedSites(sizing, faces, feature, localFeatureSize, j, int(k));
      }
    });
  if (!keepFeatureSize)
  {
    std::vector<float>().swap(localFeatureSize); // read by the seeds only
  }
  // h after the seeds: the local feature size is freed first (4 bytes per voxel off the peak).
  ResizeLarge(size, g.NumberOfVoxels(), threads);
  sizing.H = size.data();
  const bool firstSweepChanged = ParallelReduce<int>(
                                   0,
                                   g.Dims[2],
                                   1,
                                   threads,
                                   &stop,
                                   0,
                                   [&](std::int64_t k, std::int64_t)
                                   {
                                     int changed = 0;
                                     for (int j = 0; j < g.Dims[1]; ++j)
                                     {
                                       changed |= SeedRow(sizing, j, int(k));
                                     }
                                     return changed;
                                   },
                                   [](int a, int b) { return a | b; }) != 0;
  // After the first sweep along x: every voxel changed for y and z, none for x (its lines
  // are at a fixed point).
  std::vector<std::uint8_t> changedBits;
  AssignLarge(changedBits, g.NumberOfVoxels(), std::uint8_t(6), threads);
  sizing.Changed = changedBits.data();
  int rounds = 0;
  for (bool changed = true; changed && rounds < MaximumSizingRounds && !stop.Requested(); ++rounds)
  {
    changed = rounds == 0 && firstSweepChanged;
    for (int axis = rounds == 0 ? 1 : 0; axis < 3; ++axis)
    {
      changed = sizing.Sweep(axis, threads, stop) || changed;
    }
  }
  std::vector<std::uint8_t>().swap(changedBits);
  return rounds;
}
} // namespace voxeltet
