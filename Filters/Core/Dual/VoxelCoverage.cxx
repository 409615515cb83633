// CoverVoxels (VoxelCoverage.h): per cell in parallel, the voxel centres inside it and their
// labels (CoverCell, VoxelLabelAt); DominantLabel is the vote.
#include "Dual/VoxelCoverage.h"

#include "Common/Misclassification.h"
#include "Common/Parallel.h"
#include "Common/TetMesh.h"

#include <algorithm>
#include <cmath>
#include <limits>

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

// The histogram and the centroid label of one finite cell; rows: the caller's scratch.
void CoverCell(const TetRasterizer& raster,
  const CellComplex& complex,
  const LabelGrid& grid,
  int c,
  std::vector<VoxelRow>& rows,
  CellCoverage& coverage)
{
  const std::vector<Vec3>& g = raster.GridPoints();
  const GridGeometry& geo = grid.Geometry;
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
} // namespace

CellCoverage CoverVoxels(const CellComplex& complex,
  const LabelGrid& grid,
  int numberOfThreads,
  StopFlag* stop)
{
  const TetRasterizer raster(grid.Geometry, complex.Points);
  const int nc = complex.NumberOfCells();
  CellCoverage coverage;
  coverage.Histograms.resize(nc);
  coverage.CentroidLabel.assign(nc, Outside);
  // Small meshes run serially: waking a thread team costs more than the rasterisation.
  const int threads = nc > 16384 ? ResolveThreads(numberOfThreads) : 1;
  std::vector<std::vector<VoxelRow>> rows(threads); // per thread
  ParallelFor(0,
    nc,
    256,
    threads,
    stop,
    [&](std::int64_t lo, std::int64_t hi, int thread)
    {
      for (int c = int(lo); c < int(hi); ++c)
      {
        if (!complex.IsInfinite(c))
        {
          CoverCell(raster, complex, grid, c, rows[thread], coverage);
        }
      }
    });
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
