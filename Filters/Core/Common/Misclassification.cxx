// MeasureLabelAgreement (Misclassification.h): TetRasterizer lists, slice by slice, the voxel
// centres inside each tet (exact inside test near faces: ExactlyInside); CountSlice counts them
// per label in parallel over slices, Summarize turns the counts into the report.
#include "Common/Misclassification.h"

#include "Common/Parallel.h"
#include "Common/TetQuality.h"
#include "Common/Vec3.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace voxeltet
{
namespace
{
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;

// Outward plane of a face: inside is N.p + D < 0. A face also keeps its vertex ids in ascending
// order and whether the plane through them in that order is negated, for the exact test.
struct Plane
{
  Vec3 N;
  double D;
  std::array<int, 3> Sorted;
  bool Negated;
  double Scale; // |u| |w|: bounds the rounding of N (the plane's coefficients are computed)
};

double Determinant(const std::array<double, 9>& m)
{
  return m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
         m[2] * (m[3] * m[7] - m[4] * m[6]);
}

// The plane through three vertices, computed from their ids in ascending order so that the two
// tets sharing the face get the same coefficients up to an exact negation.
Plane FacePlane(const std::vector<Vec3>& g, int a, int b, int c, bool flip)
{
  bool even = true;
  if (a > b)
  {
    std::swap(a, b);
    even = !even;
  }
  if (b > c)
  {
    std::swap(b, c);
    even = !even;
  }
  if (a > b)
  {
    std::swap(a, b);
    even = !even;
  }
  const Vec3 u = Sub(g[b], g[a]);
  const Vec3 w = Sub(g[c], g[a]);
  Plane p{ Cross(u, w), 0.0, { a, b, c }, even == flip, Norm(u) * Norm(w) };
  p.D = -Dot(p.N, g[a]);
  if (p.Negated)
  {
    p.N = { -p.N[0], -p.N[1], -p.N[2] };
    p.D = -p.D;
  }
  return p;
}

// The exact side of a point for one face (CGAL Epick predicates), with the same symbolic
// perturbation p + (e, e^2, e^3) as the floating-point rule: inside when the exact plane value
// is negative, or zero and the first non-zero component of the exact normal is negative.
bool ExactlyInside(const std::vector<Vec3>& g, const Plane& f, const Vec3& x)
{
  using P3 = Kernel::Point_3;
  using P2 = Kernel::Point_2;
  const Vec3& a = g[f.Sorted[0]];
  const Vec3& b = g[f.Sorted[1]];
  const Vec3& c = g[f.Sorted[2]];
  int s = static_cast<int>(CGAL::orientation(
    P3(a[0], a[1], a[2]), P3(b[0], b[1], b[2]), P3(c[0], c[1], c[2]), P3(x[0], x[1], x[2])));
  // Normal components: N0 from the (y, z) projection, N1 from (z, x), N2 from (x, y).
  const int axes[3][2] = { { 1, 2 }, { 2, 0 }, { 0, 1 } };
  for (int i = 0; i < 3 && s == 0; ++i)
  {
    const int p = axes[i][0], q = axes[i][1];
    s = static_cast<int>(CGAL::orientation(P2(a[p], a[q]), P2(b[p], b[q]), P2(c[p], c[q])));
  }
  return (f.Negated ? -s : s) < 0;
}

// Bound on the rounding of a plane value at points of magnitude up to r (conservative).
double ValueError(const Plane& f, double r)
{
  return 256 * std::numeric_limits<double>::epsilon() * f.Scale * (r + 1);
}

// Index range [first, last] of the grid positions t * spacing within [lo, hi], widened by a
// relative 1e-9 so that rounding of the division never drops a boundary position (the exact
// clipping decides). Empty when first > last.
void IndexRange(double lo, double hi, double spacing, int n, int& first, int& last)
{
  const double a = lo / spacing - 1e-9 * (1 + std::abs(lo / spacing));
  const double b = hi / spacing + 1e-9 * (1 + std::abs(hi / spacing));
  first = a > 0 ? (a < n ? static_cast<int>(std::ceil(a)) : n) : 0;
  last = b < n - 1 ? (b >= 0 ? static_cast<int>(std::floor(b)) : -1) : n - 1;
}

/// The floating-point clipping of one row (j, k) of centres against the four face planes: the
/// centres with x in (Lo + Margin, Hi - Margin) are inside for sure; within the margin of an end,
/// or everywhere when a face is nearly parallel to the row (Exact), the exact predicates decide.
struct RowClip
{
  double Y = 0, Z = 0;
  double Lo = -std::numeric_limits<double>::infinity();
  double Hi = std::numeric_limits<double>::infinity();
  double Margin = 0;
  bool Exact = false, Outside = false;
  /// Narrows the voxel range [i0, i1] to the clipped interval; false when it is empty.
  template<typename Clip>
  bool Range(const Clip& clip, const GridGeometry& geo, int& i0, int& i1) const
  {
    if (this->Exact)
    {
      return true;
    }
    if (!(this->Lo - this->Margin < this->Hi + this->Margin))
    {
      return false;
    }
    int c0, c1;
    IndexRange(std::max(this->Lo - this->Margin, clip.Lo[0]),
      std::min(this->Hi + this->Margin, clip.Hi[0]),
      geo.Spacing[0],
      geo.Dims[0],
      c0,
      c1);
    i0 = std::max(i0, c0);
    i1 = std::min(i1, c1);
    return true;
  }
};

/// A tet's four face planes (in grid coordinates, from the vertex ids: bit-identical in every
/// tet sharing a face), its bounding box and the magnitude of its coordinates.
struct TetClip
{
  const std::vector<Vec3>& G;
  Plane Planes[4];
  Vec3 Lo, Hi;
  double R = 0;        // magnitude of the coordinates involved, for the rounding bounds
  int I0 = 0, I1 = -1; // the bounding box's voxel range along i

  TetClip(const std::vector<Vec3>& g,
    const GridGeometry& geo,
    const std::array<int, 4>& tet,
    bool flip)
    : G(g)
    , Lo(g[tet[0]])
    , Hi(g[tet[0]])
  {
    for (int f = 0; f < 4; ++f)
    {
      Planes[f] = FacePlane(g, tet[TetFaces[f][0]], tet[TetFaces[f][1]], tet[TetFaces[f][2]], flip);
      for (int a = 0; a < 3; ++a)
      {
        Lo[a] = std::min(Lo[a], g[tet[f]][a]);
        Hi[a] = std::max(Hi[a], g[tet[f]][a]);
      }
    }
    for (int a = 0; a < 3; ++a)
    {
      R = std::max({ R, std::abs(Lo[a]), std::abs(Hi[a]) });
    }
    IndexRange(Lo[0], Hi[0], geo.Spacing[0], geo.Dims[0], I0, I1);
  }
  bool Inside(const Vec3& x) const
  {
    for (const Plane& f : Planes)
    {
      if (!ExactlyInside(G, f, x))
      {
        return false;
      }
    }
    return true;
  }
  /// The clipping of the row at (y, z), with a margin where rounding could change a side.
  RowClip Row(double y, double z) const
  {
    const double eps = std::numeric_limits<double>::epsilon();
    RowClip row;
    row.Y = y;
    row.Z = z;
    for (const Plane& f : Planes)
    {
      const double value = (f.N[1] * y + f.N[2] * z) + f.D;
      const double valueError = ValueError(f, R);
      const double normalError = 8 * eps * f.Scale;
      if (std::abs(f.N[0]) > 8 * normalError)
      {
        const double hit = -value / f.N[0];
        row.Margin = std::max(
          row.Margin, 2 * (valueError + std::abs(hit) * normalError) / std::abs(f.N[0]) + 1e-300);
        if (f.N[0] > 0)
        {
          row.Hi = std::min(row.Hi, hit);
        }
        else
        {
          row.Lo = std::max(row.Lo, hit);
        }
      }
      else if (std::abs(value) > valueError + (std::abs(f.N[0]) + normalError) * (R + 1))
      {
        // Nearly parallel, and the same side all along the box: value decides.
        row.Outside = row.Outside || value > 0;
      }
      else
      {
        row.Exact = true;
      }
    }
    return row;
  }
  /// Appends the runs of inside centres i0..i1 of the row (j, k).
  void AppendRuns(const RowClip& row,
    const GridGeometry& geo,
    int j,
    int k,
    int i0,
    int i1,
    std::vector<VoxelRow>& rows) const
  {
    int run = -1;
    for (int i = i0; i <= i1 + 1; ++i)
    {
      bool in = false;
      if (i <= i1)
      {
        const double x = i * geo.Spacing[0];
        in = !row.Exact && x >= row.Lo + row.Margin && x < row.Hi - row.Margin
               ? true
               : this->Inside({ x, row.Y, row.Z });
      }
      if (in && run < 0)
      {
        run = i;
      }
      else if (!in && run >= 0)
      {
        rows.push_back({ j, k, run, i - 1 });
        run = -1;
      }
    }
  }
};
} // namespace

TetRasterizer::TetRasterizer(const GridGeometry& geometry, const std::vector<Vec3>& worldPoints)
  : Geometry(geometry)
  , Grid(worldPoints.size())
  , Flip(Determinant(geometry.Direction) < 0)
{
  for (std::size_t i = 0; i < worldPoints.size(); ++i)
  {
    Grid[i] = geometry.ToGrid(worldPoints[i]);
  }
}

void TetRasterizer::SliceRange(const std::array<int, 4>& tet, int& kFirst, int& kLast) const
{
  double lo = Grid[tet[0]][2], hi = lo;
  for (int v : tet)
  {
    lo = std::min(lo, Grid[v][2]);
    hi = std::max(hi, Grid[v][2]);
  }
  IndexRange(lo, hi, Geometry.Spacing[2], Geometry.Dims[2], kFirst, kLast);
}

void TetRasterizer::AppendRows(const std::array<int, 4>& tet, std::vector<VoxelRow>& rows) const
{
  AppendRows(tet, 0, Geometry.Dims[2] - 1, rows);
}

void TetRasterizer::AppendRows(const std::array<int, 4>& tet,
  int kFirst,
  int kLast,
  std::vector<VoxelRow>& rows) const
{
  const TetClip clip(Grid, Geometry, tet, Flip);
  const GridGeometry& geo = Geometry;
  int j0, j1, k0, k1;
  IndexRange(clip.Lo[1], clip.Hi[1], geo.Spacing[1], geo.Dims[1], j0, j1);
  IndexRange(clip.Lo[2], clip.Hi[2], geo.Spacing[2], geo.Dims[2], k0, k1);
  k0 = std::max(k0, kFirst);
  k1 = std::min(k1, kLast);
  for (int k = k0; k <= k1; ++k)
  {
    for (int j = j0; j <= j1; ++j)
    {
      const RowClip row = clip.Row(j * geo.Spacing[1], k * geo.Spacing[2]);
      int i0 = clip.I0, i1 = clip.I1;
      if (row.Outside || !row.Range(clip, geo, i0, i1))
      {
        continue;
      }
      clip.AppendRuns(row, geo, j, k, i0, i1, rows);
    }
  }
}

namespace
{
void CheckMeasureInput(const LabelGrid& grid, const TetMesh& mesh)
{
  if (mesh.Material.size() != mesh.Tets.size())
  {
    throw std::invalid_argument("MeasureLabelAgreement: one material per tet is needed");
  }
  const int np = static_cast<int>(mesh.Points.size());
  for (const auto& t : mesh.Tets)
  {
    for (int v : t)
    {
      if (v < 0 || v >= np)
      {
        throw std::invalid_argument("MeasureLabelAgreement: a tet refers to a missing point");
      }
    }
  }
  if (grid.Geometry.Dims[2] <= 0 || grid.Material.size() != grid.Geometry.NumberOfVoxels())
  {
    throw std::invalid_argument("MeasureLabelAgreement: the grid's material array is not sized");
  }
}

/// The tets that reach each slice k (a counting sort): Tets[Offsets[k] .. Offsets[k + 1]), in
/// tet order.
struct SliceTets
{
  std::vector<std::size_t> Offsets;
  std::vector<int> Tets;

  SliceTets(const TetRasterizer& raster, const TetMesh& mesh, int nk)
    : Offsets(nk + 1, 0)
  {
    const int nt = static_cast<int>(mesh.Tets.size());
    std::vector<int> first(nt), last(nt);
    for (int t = 0; t < nt; ++t)
    {
      raster.SliceRange(mesh.Tets[t], first[t], last[t]);
      for (int k = first[t]; k <= last[t]; ++k)
      {
        ++Offsets[k + 1];
      }
    }
    for (int k = 0; k < nk; ++k)
    {
      Offsets[k + 1] += Offsets[k];
    }
    Tets.resize(Offsets[nk]);
    std::vector<std::size_t> fill(Offsets.begin(), Offsets.end() - 1);
    for (int t = 0; t < nt; ++t)
    {
      for (int k = first[t]; k <= last[t]; ++k)
      {
        Tets[fill[k]++] = t;
      }
    }
  }
};

/// The counters of one thread: per label [voxels, right, covered], then the background centres
/// in tets, the multiply covered and the uncovered foreground centres; with its scratch.
struct SliceCounter
{
  std::vector<std::size_t> Counts;
  std::vector<std::int32_t> Owner; // per voxel of a slice: the first tet covering it, or -1
  std::vector<VoxelRow> Rows;
};

/// Rasterises the tets of slice k in tet order (the first tet covering a centre owns it) and
/// counts the slice's voxels into the thread's counters.
void CountSlice(const LabelGrid& grid,
  const TetMesh& mesh,
  const TetRasterizer& raster,
  const SliceTets& slices,
  int k,
  SliceCounter& counter)
{
  const GridGeometry& geo = grid.Geometry;
  const int materials = grid.NumberOfMaterials();
  const std::size_t sliceSize = static_cast<std::size_t>(geo.Dims[0]) * geo.Dims[1];
  std::size_t* c = counter.Counts.data();
  std::size_t* background = c + 3 * materials; // background centres in tets
  std::size_t* multiple = background + 1;
  std::size_t* uncovered = background + 2; // foreground centres in no tet
  std::vector<std::int32_t>& owner = counter.Owner;
  owner.assign(sliceSize, -1);
  for (std::size_t e = slices.Offsets[k]; e < slices.Offsets[k + 1]; ++e)
  {
    const int t = slices.Tets[e];
    counter.Rows.clear();
    raster.AppendRows(mesh.Tets[t], k, k, counter.Rows);
    for (const VoxelRow& r : counter.Rows)
    {
      std::int32_t* o = owner.data() + static_cast<std::size_t>(r.J) * geo.Dims[0];
      for (int i = r.I0; i <= r.I1; ++i)
      {
        if (o[i] < 0)
        {
          o[i] = t;
        }
        else
        {
          ++*multiple;
        }
      }
    }
  }
  const std::int32_t* labels = grid.Material.data() + sliceSize * k;
  for (std::size_t p = 0; p < sliceSize; ++p)
  {
    const std::int32_t l = labels[p];
    const std::int32_t t = owner[p];
    const std::int32_t m = t >= 0 ? mesh.Material[t] : Outside;
    if (l >= 0)
    {
      ++c[3 * l];
      c[3 * l + 1] += t >= 0 && m == l ? 1 : 0;
      *uncovered += t < 0 ? 1 : 0;
    }
    else if (t >= 0)
    {
      ++*background;
    }
    if (t >= 0 && m >= 0 && m < materials)
    {
      ++c[3 * m + 2];
    }
  }
}

/// The counters of every thread added into the result (integer sums: in any order).
void AddCounters(const std::vector<SliceCounter>& counters,
  int materials,
  MeshLabelAgreement& result)
{
  for (const SliceCounter& counter : counters)
  {
    if (counter.Counts.empty())
    {
      continue;
    }
    const std::size_t* c = counter.Counts.data();
    for (int m = 0; m < materials; ++m)
    {
      result.Labels[m].Voxels += c[3 * m];
      result.Labels[m].VoxelsRight += c[3 * m + 1];
      result.Labels[m].CoveredVoxels += c[3 * m + 2];
    }
    result.BackgroundVoxelsInTets += c[3 * materials];
    result.MultiplyCoveredVoxels += c[3 * materials + 1];
    result.UncoveredVoxels += c[3 * materials + 2];
  }
}

/// The figures from the counts: per label volumes and errors, the median error, the fractions.
void Summarize(double voxelVolume, MeshLabelAgreement& result)
{
  std::size_t right = 0;
  std::vector<double> errors;
  for (LabelAgreement& a : result.Labels)
  {
    result.ForegroundVoxels += a.Voxels;
    right += a.VoxelsRight;
    a.VoxelVolume = static_cast<double>(a.Voxels) * voxelVolume;
    a.VolumeError = a.VoxelVolume > 0  ? (a.MeshVolume - a.VoxelVolume) / a.VoxelVolume
                    : a.MeshVolume > 0 ? std::numeric_limits<double>::infinity()
                                       : 0.0;
    if (a.Voxels > 0)
    {
      errors.push_back(std::abs(a.VolumeError));
    }
  }
  result.MisclassifiedVoxels = result.ForegroundVoxels - right;
  if (!errors.empty())
  {
    const std::size_t h = errors.size() / 2;
    std::nth_element(errors.begin(), errors.begin() + h, errors.end());
    double median = errors[h];
    if (errors.size() % 2 == 0)
    {
      median = 0.5 * (median + *std::max_element(errors.begin(), errors.begin() + h));
    }
    result.MedianVolumeError = median;
  }
  const double fg = static_cast<double>(result.ForegroundVoxels);
  result.Misclassification = fg > 0 ? result.MisclassifiedVoxels / fg : 0.0;
  result.BackgroundFraction = fg > 0 ? result.BackgroundVoxelsInTets / fg : 0.0;
}

/// Each label's mesh volume: the tets' signed volumes, in tet order.
void AddMeshVolumes(const TetMesh& mesh, MeshLabelAgreement& result)
{
  const int materials = static_cast<int>(result.Labels.size());
  for (std::size_t t = 0; t < mesh.Tets.size(); ++t)
  {
    const std::int32_t m = mesh.Material[t];
    if (m >= 0 && m < materials)
    {
      const auto& v = mesh.Tets[t];
      result.Labels[m].MeshVolume +=
        SignedVolume(mesh.Points[v[0]], mesh.Points[v[1]], mesh.Points[v[2]], mesh.Points[v[3]]);
    }
  }
}
} // namespace

MeshLabelAgreement MeasureLabelAgreement(const LabelGrid& grid,
  const TetMesh& mesh,
  int threads,
  StopFlag* stop)
{
  CheckMeasureInput(grid, mesh);
  const GridGeometry& geo = grid.Geometry;
  const int materials = grid.NumberOfMaterials();
  MeshLabelAgreement result;
  result.Labels.assign(materials, LabelAgreement());
  AddMeshVolumes(mesh, result);
  // Each slice is rasterised and counted by one thread, in tet order, so the counts do not
  // depend on the thread count. Small meshes run serially.
  const TetRasterizer raster(geo, mesh.Points);
  const SliceTets slices(raster, mesh, geo.Dims[2]);
  const int team = mesh.Tets.size() > 2048 ? ResolveThreads(threads) : 1;
  std::vector<SliceCounter> counters(team);
  ParallelFor(0,
    geo.Dims[2],
    1,
    team,
    stop,
    [&](std::int64_t k, std::int64_t, int thread)
    {
      SliceCounter& counter = counters[thread];
      if (counter.Counts.empty())
      {
        counter.Counts.assign(3 * static_cast<std::size_t>(materials) + 4, 0);
      }
      CountSlice(grid, mesh, raster, slices, int(k), counter);
    });
  AddCounters(counters, materials, result);
  Summarize(geo.VoxelVolume(), result);
  return result;
}

void CompleteLabelAgreement(const LabelGrid& grid,
  const TetMesh& mesh,
  std::size_t coveredForeground,
  int threads,
  MeshLabelAgreement& result)
{
  CheckMeasureInput(grid, mesh);
  const int materials = grid.NumberOfMaterials();
  result.Labels.resize(materials);
  AddMeshVolumes(mesh, result);
  // Each label's voxels: per-thread counts over fixed chunks, integer sums.
  const std::int64_t n = static_cast<std::int64_t>(grid.Material.size());
  const int team = n > (1 << 20) ? ResolveThreads(threads) : 1;
  std::vector<std::vector<std::size_t>> counts(team);
  ParallelFor(0,
    n,
    1 << 16,
    team,
    nullptr,
    [&](std::int64_t lo, std::int64_t hi, int thread)
    {
      std::vector<std::size_t>& c = counts[thread];
      c.resize(materials, 0);
      for (std::int64_t p = lo; p < hi; ++p)
      {
        const std::int32_t l = grid.Material[p];
        c[l >= 0 ? l : 0] += l >= 0 ? 1 : 0;
      }
    });
  for (const auto& c : counts)
  {
    for (std::size_t m = 0; m < c.size(); ++m)
    {
      result.Labels[m].Voxels += c[m];
    }
  }
  Summarize(grid.Geometry.VoxelVolume(), result);
  result.UncoveredVoxels = result.ForegroundVoxels - coveredForeground;
}

MeshLabelAgreement MeasureLabelAgreement(const LabelGrid& grid,
  const TetMesh& mesh,
  const std::vector<long long>& meshLabels,
  int threads,
  StopFlag* stop)
{
  const auto other = static_cast<std::int32_t>(grid.LabelValues.size()); // "another label"
  TetMesh mapped = mesh;
  for (auto& m : mapped.Material)
  {
    if (m < 0 || static_cast<std::size_t>(m) >= meshLabels.size())
    {
      m = other;
      continue;
    }
    const auto it =
      std::lower_bound(grid.LabelValues.begin(), grid.LabelValues.end(), meshLabels[m]);
    m = it != grid.LabelValues.end() && *it == meshLabels[m]
          ? static_cast<std::int32_t>(it - grid.LabelValues.begin())
          : other;
  }
  return MeasureLabelAgreement(grid, mapped, threads, stop);
}
} // namespace voxeltet
