// The distance transforms of DistanceTransform.h, separable passes of lower envelopes of
// parabolas (EnvelopeLine, EnvelopePass). BoundaryDistanceTransform: one exact transform per
// face orientation (XYFacesOfSlab slab by slab, in cache, then the z envelope; the z faces per
// column, ZFacesOfColumns, then slab by slab in FinishSlab), the minimum of the three.
// SiteDistanceTransform: SitePass, then the y and z envelopes.
#include "Density/DistanceTransform.h"

#include "Common/Parallel.h"
#include "Density/LargeArray.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace voxeltet
{
namespace
{
constexpr float Infinity = std::numeric_limits<float>::infinity();

/// The lines of the grid along one axis: line (u, v) starts at u * innerStride + v * outerStride
/// and visits n voxels with the given stride. The outer coordinate is the slowest one, so that
/// the threads of an OpenMP loop over it touch disjoint, contiguous memory.
struct Lines
{
  int Axis = 0;
  int N = 0, Inner = 0, Outer = 0;
  std::size_t Stride = 1, InnerStride = 0, OuterStride = 0;
  int InnerAxis = 0, OuterAxis = 0;

  Lines(const std::array<int, 3>& dims, int axis)
    : Axis(axis)
  {
    const std::size_t strides[3] = {
      1, static_cast<std::size_t>(dims[0]), static_cast<std::size_t>(dims[0]) * dims[1]
    };
    InnerAxis = axis == 0 ? 1 : 0;
    OuterAxis = axis == 2 ? 1 : 2;
    N = dims[axis];
    Inner = dims[InnerAxis];
    Outer = dims[OuterAxis];
    Stride = strides[axis];
    InnerStride = strides[InnerAxis];
    OuterStride = strides[OuterAxis];
  }
  std::size_t Start(int u, int v) const { return u * InnerStride + v * OuterStride; }
};

/// Runs body(u, v, start) for every line, the lines of one outer coordinate per chunk.
template<typename Body>
void ForEachLine(const Lines& lines, int threads, StopFlag* stop, Body&& body)
{
  ParallelFor(0,
    lines.Outer,
    1,
    threads,
    stop,
    [&](std::int64_t lo, std::int64_t hi, int)
    {
      for (int v = int(lo); v < int(hi); ++v)
      {
        for (int u = 0; u < lines.Inner; ++u)
        {
          body(u, v, lines.Start(u, v));
        }
      }
    });
}

/// Per-thread scratch of the lower-envelope pass.
struct EnvelopeScratch
{
  std::vector<double> G, H, Z;
  std::vector<std::uint32_t> F;
  std::vector<int> V;
  void Resize(int n)
  {
    G.resize(n);
    H.resize(n);
    F.resize(n);
    V.resize(n);
    Z.resize(n + 1);
  }
};

/// One separable pass (Felzenszwalb & Huttenlocher 2012, the envelope of Maurer et al.
/// 2003): g[t] <- min_q g[q] + w (t - q)^2 along a line, carrying the feature of the winner.
void EnvelopeLine(float* g,
  std::uint32_t* f,
  std::size_t stride,
  int n,
  double w,
  EnvelopeScratch& s)
{
  // Raw pointers: the compiler cannot keep the vectors' data pointers in registers across
  // the stores otherwise. The arithmetic is unchanged, expression by expression.
  double* G = s.G.data();
  double* H = s.H.data();
  double* Z = s.Z.data();
  int* V = s.V.data();
  std::uint32_t* F = s.F.data();
  const double w2 = 2.0 * w; // 2.0 * w * (t - q) groups as (2.0 * w) * (t - q)
  int count = 0;
  for (int t = 0; t < n; ++t)
  {
    const float value = g[t * stride];
    if (value == Infinity)
    {
      continue;
    }
    const double h = value + w * t * t;
    while (count > 0)
    {
      // H holds g[q] + w q^2 of each parabola, the same expression as h: the same bits.
      const int q = V[count - 1];
      const double cut = (h - H[count - 1]) / (w2 * (t - q));
      if (cut > Z[count - 1])
      {
        Z[count] = cut;
        break;
      }
      --count; // the parabola of q is hidden by its neighbours: drop it
    }
    if (count == 0)
    {
      Z[0] = -std::numeric_limits<double>::infinity();
    }
    V[count] = t;
    G[count] = value;
    H[count] = h;
    F[count] = f[t * stride];
    ++count;
  }
  if (count == 0)
  {
    return; // no site on this line: it stays at infinity
  }
  int k = 0;
  for (int t = 0; t < n; ++t)
  {
    const double position = t;
    while (k + 1 < count && Z[k + 1] < position)
    {
      ++k;
    }
    const double d = t - V[k];
    g[t * stride] = static_cast<float>(G[k] + w * d * d);
    f[t * stride] = F[k];
  }
}

/// The scratch of one thread of an envelope pass: allocated by that thread on its first chunk.
struct EnvelopeWorker
{
  bool Ready = false;
  EnvelopeScratch Scratch;
  std::vector<float> G;         // one (x, z) plane of g, for the pass along z
  std::vector<std::uint32_t> F; // the same plane of f
};

/// The pass along z for the lines of one j: the (x, z) plane is copied to a buffer first, so
/// that the reads are contiguous runs of x instead of one cache line per voxel.
void EnvelopePlaneZ(const Lines& lines,
  int v,
  std::size_t nx,
  double w,
  EnvelopeWorker& worker,
  std::vector<float>& g,
  std::vector<std::uint32_t>& f)
{
  float* gb = worker.G.data();
  std::uint32_t* fb = worker.F.data();
  for (int t = 0; t < lines.N; ++t)
  {
    const std::size_t from = lines.Start(0, v) + t * lines.Stride;
    std::copy_n(g.data() + from, nx, gb + t * nx);
    std::copy_n(f.data() + from, nx, fb + t * nx);
  }
  for (std::size_t u = 0; u < nx; ++u)
  {
    EnvelopeLine(gb + u, fb + u, nx, lines.N, w, worker.Scratch);
  }
  for (int t = 0; t < lines.N; ++t)
  {
    const std::size_t to = lines.Start(0, v) + t * lines.Stride;
    std::copy_n(gb + t * nx, nx, g.data() + to);
    std::copy_n(fb + t * nx, nx, f.data() + to);
  }
}

void EnvelopePass(const GridGeometry& geometry,
  int axis,
  int threads,
  StopFlag* stop,
  std::vector<float>& g,
  std::vector<std::uint32_t>& f)
{
  const Lines lines(geometry.Dims, axis);
  const double w = geometry.Spacing[axis] * geometry.Spacing[axis];
  const std::size_t nx = geometry.Dims[0];
  std::vector<EnvelopeWorker> workers(threads);
  ParallelFor(0,
    lines.Outer,
    1,
    threads,
    stop,
    [&](std::int64_t lo, std::int64_t hi, int thread)
    {
      EnvelopeWorker& worker = workers[thread];
      if (!worker.Ready)
      {
        worker.Scratch.Resize(lines.N);
        worker.G.resize(axis == 2 ? nx * lines.N : 0);
        worker.F.resize(worker.G.size());
        worker.Ready = true;
      }
      for (int v = int(lo); v < int(hi); ++v)
      {
        if (axis == 2)
        {
          EnvelopePlaneZ(lines, v, nx, w, worker, g, f);
          continue;
        }
        for (int u = 0; u < lines.Inner; ++u)
        {
          const std::size_t start = lines.Start(u, v);
          EnvelopeLine(
            g.data() + start, f.data() + start, lines.Stride, lines.N, w, worker.Scratch);
        }
      }
    });
}

/// The z faces of every (x, y) column c = i + nx j: Position[Offset[c] .. Offset[c + 1]), in
/// ascending order; a face at e lies between voxels e and e + 1 of the column (of different
/// material). 4 bytes per z face instead of the 8 bytes per voxel of a whole z-face transform:
/// each slab's z-face distances are made from these when the slab is finished (FinishSlab).
struct ColumnFaces
{
  std::vector<std::size_t> Offset;
  std::vector<std::int32_t> Position;
};

/// The faces of the (x, z) plane j into `faces` (Offset[c] is the first slot of column c), or
/// with count only, their number per column into Offset[c + 1]; a whole row of x at a time
/// (contiguous).
void ColumnFacesOfPlane(const LabelGrid& grid, int j, bool count, ColumnFaces& faces)
{
  const GridGeometry& geometry = grid.Geometry;
  const int nx = geometry.Dims[0], nz = geometry.Dims[2];
  const std::size_t slab = std::size_t(nx) * geometry.Dims[1];
  const std::int32_t* m = grid.Material.data();
  const std::size_t column = std::size_t(nx) * j;
  std::vector<std::size_t> slot;
  if (!count)
  {
    slot.assign(faces.Offset.begin() + column, faces.Offset.begin() + column + nx);
  }
  for (int k = 0; k + 1 < nz; ++k)
  {
    const std::size_t row = geometry.Index(0, j, k);
    for (int i = 0; i < nx; ++i)
    {
      if (m[row + i] != m[row + i + slab])
      {
        if (count)
        {
          ++faces.Offset[column + i + 1];
        }
        else
        {
          faces.Position[slot[i]++] = k;
        }
      }
    }
  }
}

ColumnFaces ZFacesOfColumns(const LabelGrid& grid, int threads, StopFlag* stop)
{
  const auto& d = grid.Geometry.Dims;
  const std::size_t columns = std::size_t(d[0]) * d[1];
  ColumnFaces faces;
  faces.Offset.assign(columns + 1, 0);
  for (const bool count : { true, false })
  {
    ParallelFor(0,
      d[1],
      1,
      threads,
      stop,
      [&](std::int64_t j, std::int64_t, int) { ColumnFacesOfPlane(grid, int(j), count, faces); });
    if (count)
    {
      for (std::size_t c = 0; c < columns; ++c)
      {
        faces.Offset[c + 1] += faces.Offset[c];
      }
      faces.Position.resize(faces.Offset[columns]);
    }
  }
  return faces;
}

/// The first pass of the z-face transform in slab k (the squared distance along z to the
/// nearest z face of each voxel's column, and that face) into g, f (one slab): the values of a
/// forward and a backward sweep of the columns, ties to the lower face.
void ZFacesOfSlab(const GridGeometry& geometry,
  const FaceIndexer& packer,
  const ColumnFaces& faces,
  int k,
  float* g,
  std::uint32_t* f)
{
  const int nx = geometry.Dims[0], ny = geometry.Dims[1];
  const double s = geometry.Spacing[2];
  const std::int32_t* position = faces.Position.data();
  for (int j = 0; j < ny; ++j)
  {
    for (int i = 0; i < nx; ++i)
    {
      const std::size_t c = std::size_t(nx) * j + i;
      // The first face at or above k (between k and k + 1 or further up) and the one before.
      const std::int32_t* first = position + faces.Offset[c];
      const std::int32_t* end = position + faces.Offset[c + 1];
      const std::int32_t* above = std::lower_bound(first, end, k);
      const int last = above == first ? -1 : above[-1];
      const int next = above == end ? -1 : *above;
      const double down = (k - last - 0.5) * s;
      float value = last < 0 ? Infinity : static_cast<float>(down * down);
      std::uint32_t feature = last < 0 ? NoFeature : packer.Pack(2 * i, 2 * j, 2 * last + 1);
      const double up = (next - k + 0.5) * s;
      if (next >= 0 && up * up < value)
      {
        value = static_cast<float>(up * up);
        feature = packer.Pack(2 * i, 2 * j, 2 * next + 1);
      }
      g[c] = value;
      f[c] = feature;
    }
  }
}

/// First pass for the faces normal to `axis` on one line of n voxels (m, g and f point to its
/// first voxel, stride apart; c holds the doubled coordinates of the line, c[axis] is set
/// here): the squared distance to the nearest face between voxels t and t+1 of different
/// material (at position t + 1/2). Returns the number of faces on the line.
std::size_t FaceLine(const std::int32_t* m,
  float* g,
  std::uint32_t* f,
  std::size_t stride,
  int n,
  double s,
  const FaceIndexer& faces,
  int axis,
  int* c)
{
  std::size_t count = 0;
  // Forward: the last face at or before t (between e and e+1, e < t).
  int last = -1;
  for (int t = 0; t < n; ++t)
  {
    if (t > 0 && m[t * stride] != m[(t - 1) * stride])
    {
      last = t - 1;
      ++count;
    }
    const std::size_t p = t * stride;
    if (last < 0)
    {
      g[p] = Infinity;
      f[p] = NoFeature;
      continue;
    }
    const double d = (t - last - 0.5) * s;
    g[p] = static_cast<float>(d * d);
    c[axis] = 2 * last + 1;
    f[p] = faces.Pack(c[0], c[1], c[2]);
  }
  // Backward: the next face after t; strictly closer replaces (ties keep the lower face).
  int next = -1;
  for (int t = n - 1; t >= 0; --t)
  {
    if (t + 1 < n && m[t * stride] != m[(t + 1) * stride])
    {
      next = t;
    }
    if (next < 0)
    {
      continue;
    }
    const std::size_t p = t * stride;
    const double d = (next - t + 0.5) * s;
    if (d * d < g[p])
    {
      g[p] = static_cast<float>(d * d);
      c[axis] = 2 * next + 1;
      f[p] = faces.Pack(c[0], c[1], c[2]);
    }
  }
  return count;
}

/// best <- g where g is strictly nearer, over one slab: ties keep the earlier orientation
/// (deterministic).
void KeepNearer(const float* g,
  const std::uint32_t* f,
  std::size_t count,
  float* best,
  std::uint32_t* bestF)
{
  for (std::size_t q = 0; q < count; ++q)
  {
    if (g[q] < best[q])
    {
      best[q] = g[q];
      bestF[q] = f[q];
    }
  }
}

/// First pass of the point-site transform: along x, the nearest voxel with site != 0.
void SitePass(const GridGeometry& geometry,
  const std::vector<std::uint8_t>& site,
  int threads,
  StopFlag* stop,
  std::vector<float>& g,
  std::vector<std::uint32_t>& f)
{
  const Lines lines(geometry.Dims, 0);
  const double s = geometry.Spacing[0];
  ForEachLine(lines,
    threads,
    stop,
    [&](int, int, std::size_t start)
    {
      int last = -1;
      for (int t = 0; t < lines.N; ++t)
      {
        last = site[start + t] ? t : last;
        const double d = (t - last) * s;
        g[start + t] = last < 0 ? Infinity : static_cast<float>(d * d);
        f[start + t] = last < 0 ? NoFeature : static_cast<std::uint32_t>(start + last);
      }
      int next = -1;
      for (int t = lines.N - 1; t >= 0; --t)
      {
        next = site[start + t] ? t : next;
        const double d = (next - t) * s;
        if (next >= 0 && d * d < g[start + t])
        {
          g[start + t] = static_cast<float>(d * d);
          f[start + t] = static_cast<std::uint32_t>(start + next);
        }
      }
    });
}
} // namespace

namespace
{
/// Bits needed for the doubled coordinates 0 .. 2n - 2.
int Bits(int n)
{
  int bits = 1;
  while ((std::uint64_t(1) << bits) < 2 * std::uint64_t(std::max(1, n)) - 1)
  {
    ++bits;
  }
  return bits;
}
} // namespace

FaceIndexer::FaceIndexer(const GridGeometry& geometry)
{
  for (int a = 0; a < 3; ++a)
  {
    HalfSpacing[a] = 0.5 * geometry.Spacing[a];
  }
  const int bx = Bits(geometry.Dims[0]), by = Bits(geometry.Dims[1]), bz = Bits(geometry.Dims[2]);
  ShiftY = bx;
  ShiftZ = bx + by;
  MaskX = (std::uint32_t(1) << bx) - 1;
  MaskY = (std::uint32_t(1) << by) - 1;
  // NoFeature (all ones) is never a valid id: the largest doubled coordinate, 2n - 2, is
  // below the all-ones value of its field.
  FitsInt32 = bx + by + bz <= 32;
}

namespace
{
/// The scratch of one thread of the slab passes.
struct SlabWorker
{
  bool Ready = false;
  EnvelopeScratch Scratch;
  std::vector<float> G;         // one slab of the y-face transform
  std::vector<std::uint32_t> F; // its features
  void Prepare(int nx, int ny)
  {
    if (!this->Ready)
    {
      this->Scratch.Resize(std::max(nx, ny));
      this->G.resize(std::size_t(nx) * ny);
      this->F.resize(this->G.size());
      this->Ready = true;
    }
  }
};

/// The x- and y-face transforms of slab k over their first two passes (they stay within the
/// slab), their minimum into best/bestF. Returns the number of x and y faces of the slab.
std::size_t XYFacesOfSlab(const LabelGrid& grid,
  const FaceIndexer& faces,
  int k,
  SlabWorker& worker,
  float* best,
  std::uint32_t* bestF)
{
  const GridGeometry& geometry = grid.Geometry;
  const int nx = geometry.Dims[0], ny = geometry.Dims[1];
  const std::size_t slab = std::size_t(nx) * ny, base = slab * k;
  const double wx = geometry.Spacing[0] * geometry.Spacing[0];
  const double wy = geometry.Spacing[1] * geometry.Spacing[1];
  const std::int32_t* material = grid.Material.data() + base;
  float* bg = best + base;
  std::uint32_t* bf = bestF + base;
  float* sg = worker.G.data();
  std::uint32_t* sf = worker.F.data();
  std::size_t count = 0;
  for (int j = 0; j < ny; ++j)
  {
    int c[3] = { 0, 2 * j, 2 * k };
    const std::size_t row = std::size_t(nx) * j;
    count += FaceLine(material + row, bg + row, bf + row, 1, nx, geometry.Spacing[0], faces, 0, c);
  }
  for (int i = 0; i < nx; ++i)
  {
    EnvelopeLine(bg + i, bf + i, nx, ny, wy, worker.Scratch);
  }
  for (int i = 0; i < nx; ++i)
  {
    int c[3] = { 2 * i, 0, 2 * k };
    count += FaceLine(material + i, sg + i, sf + i, nx, ny, geometry.Spacing[1], faces, 1, c);
  }
  for (int j = 0; j < ny; ++j)
  {
    const std::size_t row = std::size_t(nx) * j;
    EnvelopeLine(sg + row, sf + row, 1, nx, wx, worker.Scratch);
  }
  KeepNearer(sg, sf, slab, bg, bf);
  return count;
}

/// The z-face transform of slab k (its first pass from the columns' faces, then the passes
/// along x and y, in the worker's slab buffer), its minimum with best/bestF, and the square
/// root: best is then the distance.
void FinishSlab(const GridGeometry& geometry,
  const FaceIndexer& packer,
  const ColumnFaces& zFaces,
  int k,
  SlabWorker& worker,
  float* best,
  std::uint32_t* bestF)
{
  const int nx = geometry.Dims[0], ny = geometry.Dims[1];
  const std::size_t slab = std::size_t(nx) * ny, base = slab * k;
  const double wx = geometry.Spacing[0] * geometry.Spacing[0];
  const double wy = geometry.Spacing[1] * geometry.Spacing[1];
  float* gg = worker.G.data();
  std::uint32_t* ff = worker.F.data();
  ZFacesOfSlab(geometry, packer, zFaces, k, gg, ff);
  for (int j = 0; j < ny; ++j)
  {
    const std::size_t row = std::size_t(nx) * j;
    EnvelopeLine(gg + row, ff + row, 1, nx, wx, worker.Scratch);
  }
  for (int i = 0; i < nx; ++i)
  {
    EnvelopeLine(gg + i, ff + i, nx, ny, wy, worker.Scratch);
  }
  float* bg = best + base;
  KeepNearer(gg, ff, slab, bg, bestF + base);
  for (std::size_t q = 0; q < slab; ++q)
  {
    bg[q] = std::sqrt(bg[q]);
  }
}
} // namespace

DistanceField BoundaryDistanceTransform(const LabelGrid& grid, int threads, StopFlag* stop)
{
  threads = ResolveThreads(threads);
  const GridGeometry& geometry = grid.Geometry;
  const std::size_t n = geometry.NumberOfVoxels();
  const int nx = geometry.Dims[0], ny = geometry.Dims[1], nz = geometry.Dims[2];
  const FaceIndexer faces(geometry);
  DistanceField result;
  ResizeLarge(result.Distance, n, threads);
  ResizeLarge(result.Feature, n, threads);
  // One exact transform per face orientation (its sites lie on a lattice shifted by half a
  // voxel along that axis only), then the minimum over the three, ties to the earlier one.
  // The x- and y-face transforms share their last pass: the z envelope of a minimum is the
  // minimum of the z envelopes. Their first two passes stay within a slab k: done slab by
  // slab (the y faces in a per-thread slab buffer), in cache. So is the whole z-face transform,
  // from the list of each column's z faces: the field and its features are the only per-voxel
  // arrays (8 bytes per voxel, not 16).
  float* best = result.Distance.data();
  std::uint32_t* bestF = result.Feature.data();
  std::vector<SlabWorker> workers(threads);
  std::vector<std::size_t> faceCount(threads, 0);
  ParallelFor(0,
    nz,
    1,
    threads,
    stop,
    [&](std::int64_t k, std::int64_t, int thread)
    {
      workers[thread].Prepare(nx, ny);
      faceCount[thread] += XYFacesOfSlab(grid, faces, int(k), workers[thread], best, bestF);
    });
  EnvelopePass(geometry, 2, threads, stop, result.Distance, result.Feature);
  const ColumnFaces zFaces = ZFacesOfColumns(grid, threads, stop);
  ParallelFor(0,
    nz,
    1,
    threads,
    stop,
    [&](std::int64_t k, std::int64_t, int thread)
    {
      workers[thread].Prepare(nx, ny);
      FinishSlab(geometry, faces, zFaces, int(k), workers[thread], best, bestF);
    });
  std::size_t count = zFaces.Position.size();
  for (const std::size_t c : faceCount)
  {
    count += c;
  }
  result.NumberOfBoundaryFaces = count;
  return result;
}

void SiteDistanceTransform(const GridGeometry& geometry,
  const std::vector<std::uint8_t>& site,
  int threads,
  std::vector<float>& squaredDistance,
  std::vector<std::uint32_t>& nearest,
  StopFlag* stop)
{
  threads = ResolveThreads(threads);
  const std::size_t n = geometry.NumberOfVoxels();
  ResizeLarge(squaredDistance, n, threads);
  ResizeLarge(nearest, n, threads);
  SitePass(geometry, site, threads, stop, squaredDistance, nearest);
  EnvelopePass(geometry, 1, threads, stop, squaredDistance, nearest);
  EnvelopePass(geometry, 2, threads, stop, squaredDistance, nearest);
}
} // namespace voxeltet
