// The per-voxel cap of the clustering's density (see ClusterCap.h).
#include "Clustering/ClusterCap.h"

#include "Common/Parallel.h"
#include "Density/DistanceTransform.h"
#include "Density/LabelComponents.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace voxeltet
{
namespace cvd
{
namespace
{
// The shortest axis run through a voxel is clamped here.
constexpr int ThicknessClamp = 255;
// A part t voxels thick gets clusters at most t / ClustersAcross voxels across.
constexpr double ClustersAcross = 4.0;
// Near a thin part of a label where labels meet, the budget's cap is graded from clusters this
// many times the part's thickness across (GradeJunctionCaps).
constexpr double FeatureEdgePerThickness = 2.0;

// body(first, stride, length) for every line of the grid along axis a, lines in parallel.
template<class Body>
void ForEachLine(const GridGeometry& g, int a, int threads, Body&& body)
{
  const int b = (a + 1) % 3, c = (a + 2) % 3;
  const std::size_t stride[3] = {
    1, static_cast<std::size_t>(g.Dims[0]), static_cast<std::size_t>(g.Dims[0]) * g.Dims[1]
  };
  const std::int64_t lines = static_cast<std::int64_t>(g.Dims[b]) * g.Dims[c];
  ParallelFor(0,
    lines,
    256,
    threads,
    nullptr,
    [&](std::int64_t lo, std::int64_t hi, int)
    {
      for (std::int64_t l = lo; l < hi; ++l)
      {
        const std::size_t ib = static_cast<std::size_t>(l % g.Dims[b]);
        const std::size_t ic = static_cast<std::size_t>(l / g.Dims[b]);
        body(ib * stride[b] + ic * stride[c], stride[a], g.Dims[a]);
      }
    });
}

// code[p] = min(code[p], the run of domain voxels through p along axis a), per line.
void ShortestRuns(const LabelGrid& grid, int a, int threads, std::vector<std::uint8_t>& code)
{
  ForEachLine(grid.Geometry,
    a,
    threads,
    [&](std::size_t first, std::size_t stride, int length)
    {
      int i = 0;
      while (i < length)
      {
        if (grid.Material[first + i * stride] == Outside)
        {
          ++i;
          continue;
        }
        int end = i;
        while (end < length && grid.Material[first + end * stride] != Outside)
        {
          ++end;
        }
        const auto run = static_cast<std::uint8_t>(std::min(end - i, ThicknessClamp));
        for (; i < end; ++i)
        {
          std::uint8_t& c = code[first + i * stride];
          c = std::min(c, run);
        }
      }
    });
}

// Squared distance in voxel steps from each voxel centre to the nearest centre of a voxel
// outside the domain, the image's frame counting as outside (as it ends the runs).
std::vector<float> SquaredDepth(const LabelGrid& grid, int threads)
{
  GridGeometry steps = grid.Geometry;
  steps.Spacing = { 1.0, 1.0, 1.0 };
  std::vector<std::uint8_t> outside(grid.Material.size());
  for (std::size_t p = 0; p < outside.size(); ++p)
  {
    outside[p] = grid.Material[p] == Outside;
  }
  std::vector<float> depth;
  std::vector<std::uint32_t> nearest;
  SiteDistanceTransform(steps, outside, threads, depth, nearest);
  const auto& dims = steps.Dims;
  for (std::size_t p = 0; p < depth.size(); ++p)
  {
    int ijk[3];
    steps.IJK(p, ijk[0], ijk[1], ijk[2]);
    for (int a = 0; a < 3; ++a)
    {
      const float frame = static_cast<float>(std::min(ijk[a] + 1, dims[a] - ijk[a]));
      depth[p] = std::min(depth[p], frame * frame);
    }
  }
  return depth;
}

// A thin part's end: a voxel of the part whose distance from the thicker rest (along the part,
// in 6-steps) is the largest within EndCrest voxels; the end's floor acts within EndReach voxels
// of one.
constexpr int EndCrest = 3;
constexpr int EndReach = 6;

// The offsets of the grid within radius r (voxel steps), the centre left out.
std::vector<std::array<int, 3>> BallOffsets(int r)
{
  std::vector<std::array<int, 3>> offsets;
  for (int k = -r; k <= r; ++k)
    for (int j = -r; j <= r; ++j)
      for (int i = -r; i <= r; ++i)
        if (i * i + j * j + k * k <= r * r && (i || j || k))
          offsets.push_back({ i, j, k });
  return offsets;
}

// The thin voxels (code under SmallestMinimumCluster, outside 0) of a grid, ascending, and the
// lookup of a grid position among them.
struct ThinVoxels
{
  const GridGeometry& G;
  std::vector<std::size_t> Index;
  /// The rank of (i, j, k) among the thin voxels, -1 if it is not one (or off the grid).
  std::ptrdiff_t Find(int i, int j, int k) const
  {
    if (i < 0 || j < 0 || k < 0 || i >= G.Dims[0] || j >= G.Dims[1] || k >= G.Dims[2])
    {
      return -1;
    }
    const std::size_t q = G.Index(i, j, k);
    const auto it = std::lower_bound(Index.begin(), Index.end(), q);
    return it != Index.end() && *it == q ? it - Index.begin() : -1;
  }
};

const int FaceSteps[6][3] = { { -1, 0, 0 },
  { 1, 0, 0 },
  { 0, -1, 0 },
  { 0, 1, 0 },
  { 0, 0, -1 },
  { 0, 0, 1 } };

// Per thin voxel: its distance along its thin part (6-steps) from the part's voxels next to a
// thicker voxel of the domain (0 there), -1 in a part with no such voxel.
std::vector<int> DistanceAlongThinParts(const ThinVoxels& thin,
  const std::vector<std::uint8_t>& code)
{
  const GridGeometry& g = thin.G;
  std::vector<int> along(thin.Index.size(), -1);
  std::vector<std::size_t> queue;
  for (std::size_t t = 0; t < thin.Index.size(); ++t)
  {
    int ijk[3];
    g.IJK(thin.Index[t], ijk[0], ijk[1], ijk[2]);
    for (const auto& f : FaceSteps)
    {
      const int i = ijk[0] + f[0], j = ijk[1] + f[1], k = ijk[2] + f[2];
      if (i >= 0 && j >= 0 && k >= 0 && i < g.Dims[0] && j < g.Dims[1] && k < g.Dims[2] &&
          code[g.Index(i, j, k)] >= SmallestMinimumCluster)
      {
        along[t] = 0;
        queue.push_back(t);
        break;
      }
    }
  }
  for (std::size_t h = 0; h < queue.size(); ++h)
  {
    int ijk[3];
    g.IJK(thin.Index[queue[h]], ijk[0], ijk[1], ijk[2]);
    for (const auto& f : FaceSteps)
    {
      const std::ptrdiff_t n = thin.Find(ijk[0] + f[0], ijk[1] + f[1], ijk[2] + f[2]);
      if (n >= 0 && along[n] < 0)
      {
        along[n] = along[queue[h]] + 1;
        queue.push_back(static_cast<std::size_t>(n));
      }
    }
  }
  return along;
}

// Per thin voxel: 1 within EndReach of an end of its part (a voxel whose distance along the part
// is the largest within EndCrest voxels).
std::vector<std::uint8_t> NearThinEnds(const ThinVoxels& thin, const std::vector<int>& along)
{
  const std::vector<std::array<int, 3>> crest = BallOffsets(EndCrest);
  const std::vector<std::array<int, 3>> reach = BallOffsets(EndReach);
  std::vector<std::uint8_t> nearEnd(thin.Index.size(), 0);
  for (std::size_t t = 0; t < thin.Index.size(); ++t)
  {
    if (along[t] <= 0)
    {
      continue;
    }
    int ijk[3];
    thin.G.IJK(thin.Index[t], ijk[0], ijk[1], ijk[2]);
    bool end = true;
    for (std::size_t o = 0; o < crest.size() && end; ++o)
    {
      const std::ptrdiff_t n =
        thin.Find(ijk[0] + crest[o][0], ijk[1] + crest[o][1], ijk[2] + crest[o][2]);
      end = n < 0 || along[n] <= along[t];
    }
    if (!end)
    {
      continue;
    }
    nearEnd[t] = 1;
    for (const auto& o : reach)
    {
      const std::ptrdiff_t n = thin.Find(ijk[0] + o[0], ijk[1] + o[1], ijk[2] + o[2]);
      if (n >= 0)
      {
        nearEnd[n] = 1;
      }
    }
  }
  return nearEnd;
}

// Raises code to SmallestMinimumCluster on the thin voxels (code under it, outside 0) that lie
// farther than EndReach from every end of their thin part, so that only the ends keep clusters
// down to EndMinimumCluster. The distance along a part is a 6-connected flood from its voxels
// next to a thicker voxel of the domain; a part with no such voxel (a thin object alone) keeps
// no small floor. Serial: the thin voxels are few.
void RaiseFloorAwayFromEnds(const LabelGrid& grid, std::vector<std::uint8_t>& code)
{
  ThinVoxels thin{ grid.Geometry, {} };
  for (std::size_t p = 0; p < code.size(); ++p)
  {
    if (code[p] != 0 && code[p] < SmallestMinimumCluster)
    {
      thin.Index.push_back(p);
    }
  }
  if (thin.Index.empty())
  {
    return;
  }
  const std::vector<std::uint8_t> nearEnd = NearThinEnds(thin, DistanceAlongThinParts(thin, code));
  for (std::size_t t = 0; t < thin.Index.size(); ++t)
  {
    if (!nearEnd[t])
    {
      code[thin.Index[t]] = SmallestMinimumCluster;
    }
  }
}
} // namespace

int ClusterForThickness(int t)
{
  const double m = std::pow(t / ClustersAcross, 3.0);
  return static_cast<int>(
    std::clamp<double>(std::round(m), EndMinimumCluster, LargestMinimumCluster));
}

std::vector<std::uint8_t> MinimumClusterSizes(const LabelGrid& grid, int threads)
{
  const GridGeometry& g = grid.Geometry;
  const std::vector<std::uint8_t> single = SingleLabelComponents(grid);
  std::vector<std::uint8_t> code(grid.Material.size(), 0);
  if (std::find(single.begin(), single.end(), std::uint8_t{ 1 }) == single.end())
  {
    for (std::size_t p = 0; p < code.size(); ++p) // labels meet in every component (the atlases)
    {
      code[p] = grid.Material[p] == Outside ? 0 : JunctionMinimumCluster;
    }
    return code;
  }
  std::vector<std::uint8_t> runs(grid.Material.size(), ThicknessClamp);
  for (int a = 0; a < 3; ++a)
  {
    ShortestRuns(grid, a, threads, runs);
  }
  int thick = 1; // the thinnest run that takes the largest cap (12)
  while (ClusterForThickness(thick) < LargestMinimumCluster)
  {
    ++thick;
  }
  // A ball deeper than thick / 2 holds runs of at least thick through its centre, so the balls
  // that can set a thinner thickness lie within that radius of the voxel.
  const int reach = thick / 2;
  std::vector<std::array<int, 3>> offsets;
  for (int k = -reach; k <= reach; ++k)
    for (int j = -reach; j <= reach; ++j)
      for (int i = -reach; i <= reach; ++i)
        if (i * i + j * j + k * k < reach * reach)
          offsets.push_back({ i, j, k });
  const std::vector<float> depth = SquaredDepth(grid, threads);
  ParallelFor(0,
    static_cast<std::int64_t>(code.size()),
    4096,
    threads,
    nullptr,
    [&](std::int64_t lo, std::int64_t hi, int)
    {
      for (std::size_t p = static_cast<std::size_t>(lo); p < static_cast<std::size_t>(hi); ++p)
      {
        if (grid.Material[p] == Outside)
        {
          continue;
        }
        if (!single[p])
        {
          code[p] = JunctionMinimumCluster;
          continue;
        }
        // The thickness: the longest of the shortest runs through the centres of the inscribed
        // balls (no outside voxel centre within) that hold p. At p itself a layer tangent to a
        // grid plane has short runs in a thick part (the torus's tube, 25 voxels across).
        int t = runs[p];
        int ijk[3];
        g.IJK(p, ijk[0], ijk[1], ijk[2]);
        for (std::size_t o = 0; o < offsets.size() && t < thick; ++o)
        {
          const int i = ijk[0] + offsets[o][0], j = ijk[1] + offsets[o][1],
                    k = ijk[2] + offsets[o][2];
          if (i < 0 || j < 0 || k < 0 || i >= g.Dims[0] || j >= g.Dims[1] || k >= g.Dims[2])
          {
            continue;
          }
          const std::size_t c = g.Index(i, j, k);
          const int d2 = offsets[o][0] * offsets[o][0] + offsets[o][1] * offsets[o][1] +
                         offsets[o][2] * offsets[o][2];
          if (depth[c] > d2)
          {
            t = std::max<int>(t, runs[c]);
          }
        }
        code[p] = static_cast<std::uint8_t>(ClusterForThickness(t));
      }
    });
  RaiseFloorAwayFromEnds(grid, code);
  return code;
}
namespace
{
// The graded codes' caps: geometric steps from LargestMinimumCluster towards the full cap.
constexpr int GradedLevels = LastGradedJunctionCode - FirstGradedJunctionCode + 1;

// The graded code whose cap is at most m voxels (m under junction).
std::uint8_t GradedJunctionCode(double m, double junction)
{
  const double x = std::log(m / LargestMinimumCluster) / std::log(junction / LargestMinimumCluster);
  const int level = std::clamp(static_cast<int>(std::floor(x * GradedLevels)), 0, GradedLevels - 1);
  return static_cast<std::uint8_t>(FirstGradedJunctionCode + level);
}
} // namespace

double JunctionCap(int code, double junction)
{
  if (code <= JunctionMinimumCluster || junction <= LargestMinimumCluster)
  {
    return junction;
  }
  const double x = static_cast<double>(code - FirstGradedJunctionCode) / GradedLevels;
  return LargestMinimumCluster * std::pow(junction / LargestMinimumCluster, x);
}

namespace
{
// The shortest run of p's part along the grid axes through p (limit if longer), in the units of
// unit's spacing.
template<class RegionOf>
std::vector<float> PartRuns(const GridGeometry& unit,
  const RegionOf& region,
  float limit,
  int threads)
{
  std::vector<float> runs(unit.NumberOfVoxels(), limit);
  for (int a = 0; a < 3; ++a)
  {
    const float step = static_cast<float>(unit.Spacing[a]);
    ForEachLine(unit,
      a,
      threads,
      [&](std::size_t first, std::size_t lineStride, int length)
      {
        int i = 0;
        while (i < length)
        {
          const auto r = region(first + i * lineStride);
          int end = i + 1;
          while (end < length && region(first + end * lineStride) == r)
          {
            ++end;
          }
          const float run = step * static_cast<float>(end - i);
          for (; i < end; ++i)
          {
            float& t = runs[first + i * lineStride];
            t = std::min(t, run);
          }
        }
      });
  }
  return runs;
}

// (d + 1)^2 for d the distance from p to the nearest voxel with a 6-neighbour of another part
// (or on the image's frame): the squared radius of the largest ball about p inside its part.
template<class RegionOf>
std::vector<float> InscribedRadii2(const GridGeometry& unit, const RegionOf& region, int threads)
{
  const auto& dims = unit.Dims;
  const std::size_t size = unit.NumberOfVoxels();
  const std::size_t stride[3] = {
    1, static_cast<std::size_t>(dims[0]), static_cast<std::size_t>(dims[0]) * dims[1]
  };
  std::vector<float> depth;
  {
    std::vector<std::uint8_t> face(size, 0);
    for (std::size_t p = 0; p < size; ++p)
    {
      int ijk[3];
      unit.IJK(p, ijk[0], ijk[1], ijk[2]);
      bool f = false;
      for (int a = 0; a < 3 && !f; ++a)
      {
        f = ijk[a] == 0 || ijk[a] == dims[a] - 1 || region(p - stride[a]) != region(p) ||
            region(p + stride[a]) != region(p);
      }
      face[p] = f;
    }
    std::vector<std::uint32_t> nearest;
    SiteDistanceTransform(unit, face, threads, depth, nearest);
  }
  for (float& d : depth)
  {
    d = (std::sqrt(d) + 1) * (std::sqrt(d) + 1);
  }
  return depth;
}

// The thickness of the parts of a partition of the grid (region(p), none for no part), in units
// of the finest spacing, wherever it is under limit (limit elsewhere): as MinimumClusterSizes's
// thickness, the longest over the balls inside p's part that hold p of the shortest run of the
// part along the grid axes through their centres. A ball is inside the part when its radius is
// under the distance from its centre to the nearest voxel centre of another part, which lies
// between d and d + 1 for d the distance to the nearest voxel with a 6-neighbour of another part
// (or on the image's frame): d + 1 is taken, the exact distance of a flat face.
// (MinimumClusterSizes keeps its own form of the rule, in voxel steps against the outside voxels'
// centres: moving it onto this one changes the single-label caps, so it waits for a measured
// change.)
// use(p, thickness) for every voxel (from the workers, each p once; limit for none): the
// callers keep a byte of it, not a float per voxel beside the radii and runs.
template<class RegionOf, class Region, class Use>
void PartThickness(const GridGeometry& unit,
  const RegionOf& region,
  Region none,
  float limit,
  int threads,
  const Use& use)
{
  const auto& dims = unit.Dims;
  const std::size_t size = unit.NumberOfVoxels();
  // The radii first: the distance transform's buffers are then not alive beside the runs.
  const std::vector<float> depth = InscribedRadii2(unit, region, threads);
  const std::vector<float> runs = PartRuns(unit, region, limit, threads);
  // Balls deeper than limit / 2 hold runs of at least limit through their centres.
  int reach[3];
  for (int a = 0; a < 3; ++a)
  {
    reach[a] = static_cast<int>(std::ceil(limit / 2.0 / unit.Spacing[a]));
  }
  std::vector<std::array<int, 3>> offsets;
  std::vector<float> distances;
  for (int k = -reach[2]; k <= reach[2]; ++k)
    for (int j = -reach[1]; j <= reach[1]; ++j)
      for (int i = -reach[0]; i <= reach[0]; ++i)
      {
        const double x = i * unit.Spacing[0], y = j * unit.Spacing[1], z = k * unit.Spacing[2];
        const double d2 = x * x + y * y + z * z;
        if (d2 < static_cast<double>(limit) * limit / 4)
        {
          offsets.push_back({ i, j, k });
          distances.push_back(static_cast<float>(d2));
        }
      }
  ParallelFor(0,
    static_cast<std::int64_t>(size),
    4096,
    threads,
    nullptr,
    [&](std::int64_t lo, std::int64_t hi, int)
    {
      for (std::size_t p = static_cast<std::size_t>(lo); p < static_cast<std::size_t>(hi); ++p)
      {
        if (region(p) == none)
        {
          use(p, limit);
          continue;
        }
        float t = runs[p];
        int ijk[3];
        unit.IJK(p, ijk[0], ijk[1], ijk[2]);
        for (std::size_t o = 0; o < offsets.size() && t < limit; ++o)
        {
          const int i = ijk[0] + offsets[o][0], j = ijk[1] + offsets[o][1],
                    k = ijk[2] + offsets[o][2];
          if (i < 0 || j < 0 || k < 0 || i >= dims[0] || j >= dims[1] || k >= dims[2])
          {
            continue;
          }
          const std::size_t c = unit.Index(i, j, k);
          if (region(c) == region(p) && depth[c] > distances[o])
          {
            t = std::max(t, runs[c]);
          }
        }
        use(p, t);
      }
    });
}
} // namespace

namespace
{
// A thickness under the thin limit is a run, step_a x k for an axis a of unit spacing step_a >= 1
// and k < MaximumThinRun (PartRuns): kept exactly in one byte, 1 + a + 3 (k - 1), so that no
// float per voxel outlives the label pass (the clustering's peak memory: liver N 5000 496 MiB
// with the floats).
constexpr int MaximumThinRun = 84;

std::uint8_t ThinCode(const GridGeometry& unit, float thickness)
{
  // The axis and count whose run is nearest the thickness: every thickness is one, exactly.
  int bestAxis = 0, bestRun = 1;
  float bestError = HUGE_VALF;
  for (int a = 0; a < 3; ++a)
  {
    const float step = static_cast<float>(unit.Spacing[a]);
    const int k =
      std::clamp(static_cast<int>(std::lround(thickness / step)), 1, MaximumThinRun - 1);
    const float error = std::abs(step * static_cast<float>(k) - thickness);
    if (error < bestError)
    {
      bestAxis = a;
      bestRun = k;
      bestError = error;
    }
  }
  return static_cast<std::uint8_t>(1 + bestAxis + 3 * (bestRun - 1));
}

float ThinThickness(const GridGeometry& unit, std::uint8_t code)
{
  const int a = (code - 1) % 3, k = (code - 1) / 3 + 1;
  return static_cast<float>(unit.Spacing[a]) * static_cast<float>(k);
}

// Keeps (1) the 6-connected pieces of feature (voxels at 1) of at least minimum voxels and clears
// the rest; false if none is kept.
bool KeepLargePieces(const GridGeometry& unit, double minimum, std::vector<std::uint8_t>& feature)
{
  const std::size_t size = feature.size();
  bool any = false;
  {
    const auto& dims = unit.Dims;
    const std::size_t stride[3] = {
      1, static_cast<std::size_t>(dims[0]), static_cast<std::size_t>(dims[0]) * dims[1]
    };
    std::vector<std::size_t> piece;
    for (std::size_t seed = 0; seed < size; ++seed)
    {
      if (feature[seed] != 1)
      {
        continue;
      }
      piece.assign(1, seed);
      feature[seed] = 2;
      for (std::size_t q = 0; q < piece.size(); ++q)
      {
        const std::size_t p = piece[q];
        int ijk[3];
        unit.IJK(p, ijk[0], ijk[1], ijk[2]);
        for (int a = 0; a < 3; ++a)
        {
          if (ijk[a] > 0 && feature[p - stride[a]] == 1)
          {
            feature[p - stride[a]] = 2;
            piece.push_back(p - stride[a]);
          }
          if (ijk[a] < dims[a] - 1 && feature[p + stride[a]] == 1)
          {
            feature[p + stride[a]] = 2;
            piece.push_back(p + stride[a]);
          }
        }
      }
      const bool keep = static_cast<double>(piece.size()) >= minimum;
      any = any || keep;
      for (const std::size_t p : piece)
      {
        feature[p] = keep ? 3 : 2;
      }
    }
    for (std::uint8_t& f : feature)
    {
      f = f == 3;
    }
  }
  return any;
}

} // namespace

void GradeJunctionCaps(const LabelGrid& grid,
  double junction,
  int threads,
  std::vector<std::uint8_t>& code)
{
  if (junction <= LargestMinimumCluster ||
      std::find(code.begin(), code.end(), std::uint8_t{ JunctionMinimumCluster }) == code.end())
  {
    return;
  }
  // Lengths in units of the finest spacing; a voxel is v such units cubed.
  GridGeometry unit = grid.Geometry;
  const double finest = std::min({ unit.Spacing[0], unit.Spacing[1], unit.Spacing[2] });
  for (int a = 0; a < 3; ++a)
  {
    unit.Spacing[a] /= finest;
  }
  const double v = unit.VoxelVolume();
  const std::size_t size = grid.Material.size();
  // The parts of labels thinner than the cap's cluster edge.
  // (A float, as the thicknesses, so that a part at the limit is not under it.)
  const float edgeOfCap = static_cast<float>(std::cbrt(junction * v));
  // (At most MaximumThinRun voxels, so that a thin voxel's thickness fits in ThinCode.)
  const float thinLimit =
    std::min(static_cast<float>(edgeOfCap / ClustersAcross), static_cast<float>(MaximumThinRun));
  std::vector<std::uint8_t> thin(size, 0);
  PartThickness(
    unit,
    [&](std::size_t p) { return grid.Material[p]; },
    Outside,
    thinLimit,
    threads,
    [&](std::size_t p, float thickness)
    {
      if (code[p] == JunctionMinimumCluster && thickness < thinLimit)
      {
        thin[p] = ThinCode(unit, thickness);
      }
    });
  // Where the thin parts fill a region as thick as the cap's clusters, labels interleave finer
  // than the budget resolves (the atlases' staircase, plates of alternating labels): that region
  // keeps the full cap. The thin parts of a thin region are features of thicker labels (a vessel,
  // a wall): near them the cap is graded.
  std::vector<std::uint8_t> feature(size, 0);
  PartThickness(
    unit,
    [&](std::size_t p) { return thin[p] != 0; },
    false,
    thinLimit,
    threads,
    [&](std::size_t p, float thickness) { feature[p] = thin[p] && thickness < thinLimit; });
  // A feature that cannot hold the smallest cluster (the spike of a region's rim on a curved
  // boundary) is left out: 6-connected pieces of fewer than one capped cluster's voxels.
  const bool any = KeepLargePieces(unit, junction, feature);
  if (!any)
  {
    return;
  }
  std::vector<float> d2;
  std::vector<std::uint32_t> nearest;
  SiteDistanceTransform(unit, feature, threads, d2, nearest);
  const double floorEdge = std::cbrt(LargestMinimumCluster * v);
  for (std::size_t p = 0; p < size; ++p)
  {
    if (code[p] == JunctionMinimumCluster)
    {
      const double e =
        std::max(floorEdge, FeatureEdgePerThickness * ThinThickness(unit, thin[nearest[p]])) +
        JunctionCapGradation * std::sqrt(static_cast<double>(d2[p]));
      const double m = e * e * e / v;
      if (m < junction)
      {
        code[p] = GradedJunctionCode(m, junction);
      }
    }
  }
}
} // namespace cvd
} // namespace voxeltet
