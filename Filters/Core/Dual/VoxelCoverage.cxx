#include "Dual/VoxelCoverage.h"

#include "Common/TetMesh.h"

#include <algorithm>
#include <cmath>
#include <limits>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace voxeltet
{
namespace dual
{
namespace
{
// Outward plane of a face: inside is N.p + D < 0.
struct Plane
{
  Vec3 N;
  double D;
};

double Determinant(const std::array<double, 9>& m)
{
  return m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
         m[2] * (m[3] * m[7] - m[4] * m[6]);
}

// The plane through three vertices, computed from their ids in ascending order so that the two
// cells sharing the face get the same coefficients up to an exact negation.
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
  const Vec3 u{ g[b][0] - g[a][0], g[b][1] - g[a][1], g[b][2] - g[a][2] };
  const Vec3 w{ g[c][0] - g[a][0], g[c][1] - g[a][1], g[c][2] - g[a][2] };
  Plane p{ { u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0] },
    0.0 };
  p.D = -(p.N[0] * g[a][0] + p.N[1] * g[a][1] + p.N[2] * g[a][2]);
  if (even == flip)
  {
    p.N = { -p.N[0], -p.N[1], -p.N[2] };
    p.D = -p.D;
  }
  return p;
}

void AddCount(std::vector<LabelCount>& histogram, std::int32_t label)
{
  for (LabelCount& lc : histogram)
  {
    if (lc.Label == label)
    {
      ++lc.Count;
      return;
    }
  }
  histogram.push_back({ label, 1 });
}

// Clips the scan line (y, z) against the 4 planes: voxel centres x with lo <= x < hi are inside.
// Ties follow the perturbation p + (e, e^2, e^3): a centre on a plane is inside when the plane's
// first non-zero normal component is negative.
bool ClipRow(const Plane (&planes)[4], double y, double z, double& lo, double& hi)
{
  lo = -std::numeric_limits<double>::infinity();
  hi = std::numeric_limits<double>::infinity();
  for (const Plane& p : planes)
  {
    const double value = (p.N[1] * y + p.N[2] * z) + p.D;
    if (p.N[0] != 0)
    {
      const double hit = -value / p.N[0];
      if (p.N[0] > 0)
      {
        hi = std::min(hi, hit);
      }
      else
      {
        lo = std::max(lo, hit);
      }
    }
    else if (value > 0 || (value == 0 && (p.N[1] > 0 || (p.N[1] == 0 && p.N[2] >= 0))))
    {
      return false;
    }
  }
  return lo < hi;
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

// Label of the voxel whose centre is nearest to a point in grid coordinates, Outside off-grid.
std::int32_t VoxelLabelAt(const LabelGrid& grid, const Vec3& g)
{
  const GridGeometry& geo = grid.Geometry;
  int ijk[3];
  for (int a = 0; a < 3; ++a)
  {
    const double x = std::floor(g[a] / geo.Spacing[a] + 0.5);
    if (x < 0 || x >= geo.Dims[a])
    {
      return Outside;
    }
    ijk[a] = static_cast<int>(x);
  }
  return grid.Material[geo.Index(ijk[0], ijk[1], ijk[2])];
}

void CoverCell(const CellComplex& complex,
  const std::vector<Vec3>& g,
  const LabelGrid& grid,
  bool flip,
  int c,
  std::vector<LabelCount>& histogram)
{
  const auto& v = complex.Cells[c];
  const GridGeometry& geo = grid.Geometry;
  Plane planes[4];
  Vec3 lo{ g[v[0]] }, hi{ g[v[0]] };
  for (int f = 0; f < 4; ++f)
  {
    planes[f] = FacePlane(g, v[TetFaces[f][0]], v[TetFaces[f][1]], v[TetFaces[f][2]], flip);
    for (int a = 0; a < 3; ++a)
    {
      lo[a] = std::min(lo[a], g[v[f]][a]);
      hi[a] = std::max(hi[a], g[v[f]][a]);
    }
  }
  int j0, j1, k0, k1;
  IndexRange(lo[1], hi[1], geo.Spacing[1], geo.Dims[1], j0, j1);
  IndexRange(lo[2], hi[2], geo.Spacing[2], geo.Dims[2], k0, k1);
  for (int k = k0; k <= k1; ++k)
  {
    for (int j = j0; j <= j1; ++j)
    {
      double xlo, xhi;
      if (!ClipRow(planes, j * geo.Spacing[1], k * geo.Spacing[2], xlo, xhi))
      {
        continue;
      }
      int i0, i1;
      IndexRange(std::max(xlo, lo[0]), std::min(xhi, hi[0]), geo.Spacing[0], geo.Dims[0], i0, i1);
      const std::size_t row = geo.Index(0, j, k);
      for (int i = i0; i <= i1; ++i)
      {
        const double x = i * geo.Spacing[0];
        if (x >= xlo && x < xhi)
        {
          AddCount(histogram, grid.Material[row + i]);
        }
      }
    }
  }
}
} // namespace

CellCoverage CoverVoxels(const CellComplex& complex, const LabelGrid& grid, int numberOfThreads)
{
  std::vector<Vec3> g(complex.Points.size());
  for (std::size_t i = 0; i < g.size(); ++i)
  {
    g[i] = grid.Geometry.ToGrid(complex.Points[i]);
  }
  // A reflecting Direction turns the world's positive orientation into a negative one here.
  const bool flip = Determinant(grid.Geometry.Direction) < 0;
  const int nc = complex.NumberOfCells();
  CellCoverage coverage;
  coverage.Histograms.resize(nc);
  coverage.CentroidLabel.assign(nc, Outside);
#ifdef _OPENMP
  const int threads = numberOfThreads > 0 ? numberOfThreads : omp_get_max_threads();
  // Small meshes run serially: waking a thread team costs more than the rasterisation.
  const bool parallel = nc > 16384;
#pragma omp parallel for schedule(dynamic, 256) num_threads(threads) if (parallel)
#endif
  for (int c = 0; c < nc; ++c)
  {
    if (complex.IsInfinite(c))
    {
      continue;
    }
    CoverCell(complex, g, grid, flip, c, coverage.Histograms[c]);
    Vec3 centroid{ 0, 0, 0 };
    for (int v : complex.Cells[c])
    {
      for (int a = 0; a < 3; ++a)
      {
        centroid[a] += 0.25 * g[v][a];
      }
    }
    coverage.CentroidLabel[c] = VoxelLabelAt(grid, centroid);
  }
  return coverage;
}

std::int32_t DominantLabel(const CellCoverage& coverage, int cell)
{
  const std::int32_t centroid = coverage.CentroidLabel[cell];
  std::int32_t best = centroid;
  std::int32_t bestCount = 0;
  for (const LabelCount& lc : coverage.Histograms[cell])
  {
    const bool tie = lc.Count == bestCount;
    const bool better = lc.Count > bestCount ||
                        (tie && best != centroid && (lc.Label == centroid || lc.Label < best));
    if (better)
    {
      best = lc.Label;
      bestCount = lc.Count;
    }
  }
  return best;
}
} // namespace dual
} // namespace voxeltet
