// FindDiscreteDual (DiscreteDual.h): per slice in parallel (ScanSlice), the clusters around each
// grid vertex (ClustersAround); four distinct ones are a tet of the discrete dual.
#include "Dual/DiscreteDual.h"

#include "Common/Parallel.h"

#include <algorithm>

namespace voxeltet
{
namespace dual
{
namespace
{
// Adds id to the sorted distinct ids[0..n) (at most 8); returns the new count.
int InsertId(int id, std::array<int, 8>& ids, int n)
{
  int at = n;
  while (at > 0 && ids[at - 1] > id)
  {
    --at;
  }
  if (at > 0 && ids[at - 1] == id)
  {
    return n;
  }
  for (int s = n; s > at; --s)
  {
    ids[s] = ids[s - 1];
  }
  ids[at] = id;
  return n + 1;
}

// The distinct clusters of the voxels around grid vertex (i, j, k); returns their number
// (up to 8) in ids, ascending.
int ClustersAround(const GridGeometry& geo,
  const std::vector<std::int32_t>& clusterId,
  int i,
  int j,
  int k,
  std::array<int, 8>& ids)
{
  int n = 0;
  for (int dk = -1; dk <= 0; ++dk)
    for (int dj = -1; dj <= 0; ++dj)
      for (int di = -1; di <= 0; ++di)
      {
        const int x = i + di, y = j + dj, z = k + dk;
        if (x < 0 || y < 0 || z < 0 || x >= geo.Dims[0] || y >= geo.Dims[1] || z >= geo.Dims[2])
        {
          continue;
        }
        const int id = clusterId[geo.Index(x, y, z)];
        n = id < 0 ? n : InsertId(id, ids, n);
      }
  return n;
}

// The same around an inner grid vertex, from the first of its 8 voxels and fixed offsets (no
// bounds to test: most grid vertices of a fine clustering lie on a cluster boundary).
int ClustersAroundInner(const std::int32_t* first,
  const std::size_t (&offsets)[8],
  std::array<int, 8>& ids)
{
  int n = 0;
  for (int o = 0; o < 8; ++o)
  {
    const int id = first[offsets[o]];
    n = id < 0 ? n : InsertId(id, ids, n);
  }
  return n;
}

// True when the 8 voxels around an inner grid vertex all have the same cluster: the common case,
// tested with fixed offsets before the general gathering.
bool Uniform(const std::int32_t* first, const std::size_t (&offsets)[8])
{
  const std::int32_t id = first[0];
  for (int o = 1; o < 8; ++o)
  {
    if (first[offsets[o]] != id)
    {
      return false;
    }
  }
  return true;
}

void ScanSlice(const GridGeometry& geo,
  const std::vector<std::int32_t>& clusterId,
  int k,
  std::vector<std::array<int, 4>>& found,
  std::size_t& ambiguous)
{
  const std::size_t dx = geo.Dims[0], dxy = dx * geo.Dims[1];
  const std::size_t offsets[8] = { 0, 1, dx, dx + 1, dxy, dxy + 1, dxy + dx, dxy + dx + 1 };
  const bool innerSlice = k > 0 && k < geo.Dims[2];
  std::array<int, 8> ids;
  for (int j = 0; j <= geo.Dims[1]; ++j)
  {
    const bool innerRow = innerSlice && j > 0 && j < geo.Dims[1];
    for (int i = 0; i <= geo.Dims[0]; ++i)
    {
      int n = 0;
      if (innerRow && i > 0 && i < geo.Dims[0])
      {
        const std::int32_t* first = clusterId.data() + geo.Index(i - 1, j - 1, k - 1);
        if (Uniform(first, offsets))
        {
          continue;
        }
        n = ClustersAroundInner(first, offsets, ids);
      }
      else
      {
        n = ClustersAround(geo, clusterId, i, j, k, ids);
      }
      if (n == 4)
      {
        found.push_back({ ids[0], ids[1], ids[2], ids[3] });
      }
      else if (n > 4)
      {
        ++ambiguous;
      }
    }
  }
  std::sort(found.begin(), found.end());
  found.erase(std::unique(found.begin(), found.end()), found.end());
}
} // namespace

DiscreteDual FindDiscreteDual(const GridGeometry& geometry,
  const std::vector<std::int32_t>& clusterId,
  int numberOfThreads,
  StopFlag* stop)
{
  const int slices = geometry.Dims[2] + 1;
  std::vector<std::vector<std::array<int, 4>>> found(slices);
  std::vector<std::size_t> ambiguous(slices, 0);
  // Small grids run serially: waking a thread team costs more than the scan.
  const bool parallel = geometry.NumberOfVoxels() > (1u << 18);
  ParallelFor(0,
    slices,
    1,
    parallel ? ResolveThreads(numberOfThreads) : 1,
    stop,
    [&](std::int64_t k, std::int64_t, int)
    { ScanSlice(geometry, clusterId, int(k), found[k], ambiguous[k]); });
  DiscreteDual dual;
  for (int k = 0; k < slices; ++k)
  {
    dual.Quadruples.insert(dual.Quadruples.end(), found[k].begin(), found[k].end());
    dual.AmbiguousGridVertices += ambiguous[k];
  }
  std::sort(dual.Quadruples.begin(), dual.Quadruples.end());
  dual.Quadruples.erase(
    std::unique(dual.Quadruples.begin(), dual.Quadruples.end()), dual.Quadruples.end());
  return dual;
}

std::size_t CountTetsInDual(const TetMesh& mesh, const DiscreteDual& dual)
{
  std::vector<std::array<int, 4>> tets(mesh.Tets);
  for (auto& t : tets)
  {
    std::sort(t.begin(), t.end());
  }
  std::sort(tets.begin(), tets.end());
  std::size_t matches = 0;
  // Both lists are sorted sets (a triangulation has no repeated vertex set): one merge.
  auto a = tets.begin();
  auto b = dual.Quadruples.begin();
  while (a != tets.end() && b != dual.Quadruples.end())
  {
    if (*a < *b)
    {
      ++a;
    }
    else if (*b < *a)
    {
      ++b;
    }
    else
    {
      ++matches;
      ++a;
      ++b;
    }
  }
  return matches;
}
} // namespace dual
} // namespace voxeltet
