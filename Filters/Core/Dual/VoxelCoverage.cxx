#include "Dual/VoxelCoverage.h"

#include "Common/Misclassification.h"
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

} // namespace

CellCoverage CoverVoxels(const CellComplex& complex, const LabelGrid& grid, int numberOfThreads)
{
  const TetRasterizer raster(grid.Geometry, complex.Points);
  const std::vector<Vec3>& g = raster.GridPoints();
  const GridGeometry& geo = grid.Geometry;
  const int nc = complex.NumberOfCells();
  CellCoverage coverage;
  coverage.Histograms.resize(nc);
  coverage.CentroidLabel.assign(nc, Outside);
#ifdef _OPENMP
  const int threads = numberOfThreads > 0 ? numberOfThreads : omp_get_max_threads();
  // Small meshes run serially: waking a thread team costs more than the rasterisation.
  const bool parallel = nc > 16384;
#endif
  std::vector<VoxelRow> rows;
#ifdef _OPENMP
#pragma omp parallel for schedule(dynamic, 256) num_threads(threads) if (parallel) private(rows)
#endif
  for (int c = 0; c < nc; ++c)
  {
    if (complex.IsInfinite(c))
    {
      continue;
    }
    rows.clear();
    raster.AppendRows(complex.Cells[c], rows);
    for (const VoxelRow& r : rows)
    {
      const std::size_t row = geo.Index(0, r.J, r.K);
      for (int i = r.I0; i <= r.I1; ++i)
      {
        AddCount(coverage.Histograms[c], grid.Material[row + i]);
      }
    }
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
