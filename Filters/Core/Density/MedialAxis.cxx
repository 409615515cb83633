// ComputeMedialAxis (MedialAxis.h): per slab in parallel, a pair of neighbouring voxels whose
// nearest boundary points (feature transform) are seen at a wide angle marks the medial axis
// (MarkPairsOfSlab, then GatherMarksOfSlab); 1-voxel-thin parts are medial (IsThinVoxel), small
// groups of shallow medial voxels are staircase specks (RemoveSurfaceSpecks).
#include "Density/MedialAxis.h"

#include "Density/LabelComponents.h"

#include "Common/Vec3.h"
#include "Density/LargeArray.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace voxeltet
{
namespace
{
using Point = std::array<float, 3>; // compact: Vec3.h's Sub and Dot work on it (Dot in double)
const double CosShallow = std::cos(ShallowAngle * M_PI / 180.0);
// Groups of fewer shallow medial voxels are staircase specks (RemoveSurfaceSpecks).
constexpr std::size_t MinimumSpeckSize = 8;

/// A voxel's feature and the features of its neighbours at the same distance.
struct TieSet
{
  std::array<Point, 7> Faces;
  int Count = 0;
};

/// Everything a pair test needs: the feature point of every voxel, decoded once.
struct PairTest
{
  const LabelGrid& Grid;
  const std::vector<std::uint32_t>& Id;
  FaceIndexer Faces;
  double CosMax = 1.0;
  double ShallowDepth2 = 0;
  double TieFloor = 1e-9; // absolute tie tolerance, in squared lengths (scaled with the grid)
  // Per voxel: 1 where the rod rule acts: a component of one label (SingleLabelComponents), and
  // the background too when the domain holds one label.
  const std::uint8_t* RodRegion = nullptr;

  Point Feature(std::size_t p) const
  {
    const Vec3 f = Faces.Position(Id[p]);
    return { float(f[0]), float(f[1]), float(f[2]) };
  }
  Point Centre(int i, int j, int k) const
  {
    const Vec3 c = Grid.Geometry.Centre(i, j, k);
    return { float(c[0]), float(c[1]), float(c[2]) };
  }
  /// True when the features f_a of voxel a and f_b of voxel b look like two sides of a
  /// feature: far enough apart and seen under a wide enough angle.
  bool Opposite(const Point& fa, const Point& ca, const Point& fb, const Point& cb) const
  {
    const Point sep = Sub(fa, fb), step = Sub(ca, cb);
    const double sep2 = Dot(sep, sep);
    // Most pairs are translates (a flat boundary): rejected here, before any square root.
    if (sep2 == 0 || sep2 < MinimumFeatureSeparation * MinimumFeatureSeparation * Dot(step, step))
    {
      return false;
    }
    const Point u = Sub(fa, ca), w = Sub(fb, cb);
    const double uu = Dot(u, u), ww = Dot(w, w);
    // Near the boundary only nearly opposite features count (a thin part): the staircase of
    // a voxelised surface makes pairs at 60-90 degrees there.
    const double cosMax = std::min(uu, ww) < ShallowDepth2 ? std::min(CosMax, CosShallow) : CosMax;
    // The signs often decide without the square root (same answer: sqrt(uu ww) >= 0).
    const double uw = Dot(u, w);
    if (uw <= 0 && cosMax >= 0)
    {
      return true;
    }
    if (uw > 0 && cosMax <= 0)
    {
      return false;
    }
    return uw <= cosMax * std::sqrt(uu * ww);
  }
  /// The voxel of the pair (a, b), a < b, that the pair marks medial: 0 for a, 1 for b, -1
  /// for none. Both voxels evaluate it in this order, so the decision is symmetric.
  int Marks(std::size_t a, const Point& ca, std::size_t b, const Point& cb, bool valid) const
  {
    if (!valid || !Opposite(Feature(a), ca, Feature(b), cb))
    {
      return -1;
    }
    // A voxel at equal distance from several faces (a staircase) keeps only one of them as
    // its feature: the pair counts only if every nearest face of a, against every nearest
    // face of b, passes. The neighbours' features stand for the ties, except the partner's
    // (in a thin part the partner's face is the other side).
    {
      const TieSet ta = Ties(a, ca, b), tb = Ties(b, cb, a);
      for (int x = 0; x < ta.Count; ++x)
      {
        for (int y = 0; y < tb.Count; ++y)
        {
          if (!Opposite(ta.Faces[x], ca, tb.Faces[y], cb))
          {
            return -1;
          }
        }
      }
    }
    // Sign of |m - fb|^2 - |m - fa|^2 at the midpoint m: which side the bisector lies on.
    const Point m{ 0.5f * (ca[0] + cb[0]), 0.5f * (ca[1] + cb[1]), 0.5f * (ca[2] + cb[2]) };
    const Point ma = Sub(m, Feature(a)), mb = Sub(m, Feature(b));
    return Dot(mb, mb) - Dot(ma, ma) > 0 ? 1 : 0;
  }
  bool Shallow(std::size_t p, const Point& cp) const
  {
    const Point u = Sub(Feature(p), cp);
    return Dot(u, u) < ShallowDepth2;
  }
  /// The features of p and its 6-neighbours but `partner` that are as near to p as p's own.
  TieSet Ties(std::size_t p, const Point& cp, std::size_t partner) const
  {
    const GridGeometry& g = Grid.Geometry;
    const Point own = Sub(Feature(p), cp);
    const double d2 = Dot(own, own), tolerance = 1e-6 * d2 + TieFloor;
    TieSet ties;
    ties.Faces[ties.Count++] = Feature(p);
    int c[3];
    g.IJK(p, c[0], c[1], c[2]);
    const std::size_t strides[3] = {
      1, std::size_t(g.Dims[0]), std::size_t(g.Dims[0]) * g.Dims[1]
    };
    for (int axis = 0; axis < 3; ++axis)
    {
      for (int s = -1; s <= 1; s += 2)
      {
        if (c[axis] + s < 0 || c[axis] + s >= g.Dims[axis])
        {
          continue;
        }
        const std::size_t q = s > 0 ? p + strides[axis] : p - strides[axis];
        const Point v = Sub(Feature(q), cp);
        if (q != partner && Id[q] != NoFeature && std::abs(Dot(v, v) - d2) <= tolerance)
        {
          ties.Faces[ties.Count++] = Feature(q);
        }
      }
    }
    return ties;
  }
};

/// A 1-voxel-thick part: boundary faces on both sides along an axis, and at most four
/// boundary faces in all (the tip of a 1-voxel bump has five).
bool IsThinVoxel(const LabelGrid& grid, int i, int j, int k)
{
  const GridGeometry& g = grid.Geometry;
  const std::int32_t own = grid.Material[g.Index(i, j, k)];
  const int c[3] = { i, j, k };
  int faces = 0;
  bool opposite = false;
  for (int a = 0; a < 3; ++a)
  {
    bool side[2] = { false, false };
    for (int s = 0; s < 2; ++s)
    {
      int n[3] = { c[0], c[1], c[2] };
      n[a] += s ? 1 : -1;
      if (n[a] >= 0 && n[a] < g.Dims[a])
      {
        side[s] = grid.Material[g.Index(n[0], n[1], n[2])] != own;
        faces += side[s] ? 1 : 0;
      }
    }
    opposite = opposite || (side[0] && side[1]);
  }
  return opposite && faces <= 4;
}

/// On a rod's axis, voxel p at (i, j, k): along at least two axes both 6-neighbours are of its
/// material, no farther from the boundary than p, and see opposite sides of the rod (an angle of
/// at least ShallowAngle between their feature vectors, one of each tie set, the faces at least
/// two steps apart along the axis). A rod along a grid axis has its axis voxels tied between
/// faces on two or four sides, and the pair test, which needs every tie to pass, marks none of
/// them: its boundary then took the feature size of the nearest medial voxel elsewhere, its
/// root (Documentation/Algorithm.md section 2).
bool IsRodAxis(const PairTest& test, const DistanceField& distance, int i, int j, int k)
{
  const GridGeometry& g = test.Grid.Geometry;
  const std::size_t p = g.Index(i, j, k);
  const std::int32_t own = test.Grid.Material[p];
  const float depth = distance.Distance[p] * (1 + 1e-6f);
  // The cheap tests first, on every axis: a medial sheet's voxel passes them on one axis only,
  // and never reaches the tie sets.
  std::array<std::array<int, 3>, 3> lo{}, hi{};
  std::array<int, 3> candidates{};
  int count = 0;
  for (int a = 0; a < 3; ++a)
  {
    if (count + 3 - a < 2)
    {
      return false; // two axes cannot pass: the z neighbours (far in memory) are not read
    }
    lo[a] = hi[a] = { i, j, k };
    --lo[a][a];
    ++hi[a][a];
    if (lo[a][a] < 0 || hi[a][a] >= g.Dims[a])
    {
      continue;
    }
    const std::size_t ql = g.Index(lo[a][0], lo[a][1], lo[a][2]);
    const std::size_t qh = g.Index(hi[a][0], hi[a][1], hi[a][2]);
    if (test.Grid.Material[ql] != own || test.Grid.Material[qh] != own ||
        distance.Distance[ql] > depth || distance.Distance[qh] > depth ||
        distance.Feature[ql] == NoFeature || distance.Feature[qh] == NoFeature)
    {
      continue;
    }
    // Under a flat face (most plateaus of the distance) the features are translates: no rod.
    const float step =
      test.Centre(hi[a][0], hi[a][1], hi[a][2])[a] - test.Centre(lo[a][0], lo[a][1], lo[a][2])[a];
    if (test.Feature(qh)[a] - test.Feature(ql)[a] == step)
    {
      continue;
    }
    candidates[count++] = a;
  }
  int axes = 0;
  for (int c = 0; c < count && count >= 2; ++c)
  {
    const int a = candidates[c];
    const std::size_t ql = g.Index(lo[a][0], lo[a][1], lo[a][2]);
    const std::size_t qh = g.Index(hi[a][0], hi[a][1], hi[a][2]);
    const Point cl = test.Centre(lo[a][0], lo[a][1], lo[a][2]);
    const Point ch = test.Centre(hi[a][0], hi[a][1], hi[a][2]);
    const TieSet tl = test.Ties(ql, cl, p), th = test.Ties(qh, ch, p);
    bool opposite = false;
    for (int x = 0; x < tl.Count && !opposite; ++x)
    {
      for (int y = 0; y < th.Count && !opposite; ++y)
      {
        const Point u = Sub(tl.Faces[x], cl), w = Sub(th.Faces[y], ch);
        opposite = th.Faces[y][a] - tl.Faces[x][a] >= 2 * g.Spacing[a] &&
                   Dot(u, w) <= CosShallow * std::sqrt(Dot(u, u) * Dot(w, w));
      }
    }
    axes += opposite ? 1 : 0;
  }
  return axes >= 2;
}

/// f(q, dx, dy, dz) for each 26-neighbour q of voxel p inside the grid, at offset (dx, dy, dz).
template<typename F>
void ForEachNeighbour26(const GridGeometry& g, std::size_t p, F&& f)
{
  int c[3];
  g.IJK(p, c[0], c[1], c[2]);
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx)
      {
        const int i = c[0] + dx, j = c[1] + dy, k = c[2] + dz;
        if ((dx | dy | dz) == 0 || i < 0 || j < 0 || k < 0 || i >= g.Dims[0] || j >= g.Dims[1] ||
            k >= g.Dims[2])
        {
          continue;
        }
        f(g.Index(i, j, k), dx, dy, dz);
      }
}

/// The steepest rise of the boundary distance from a voxel of group to a 26-neighbour of its
/// material, per unit length.
double SteepestClimb(const LabelGrid& grid,
  const DistanceField& distance,
  const std::vector<std::size_t>& group)
{
  const GridGeometry& g = grid.Geometry;
  double steepest = 0;
  for (const std::size_t p : group)
  {
    ForEachNeighbour26(g,
      p,
      [&](std::size_t q, int dx, int dy, int dz)
      {
        if (grid.Material[q] != grid.Material[p])
        {
          return;
        }
        const double step =
          std::sqrt(dx * dx * g.Spacing[0] * g.Spacing[0] + dy * dy * g.Spacing[1] * g.Spacing[1] +
                    dz * dz * g.Spacing[2] * g.Spacing[2]);
        steepest = std::max(steepest, (distance.Distance[q] - distance.Distance[p]) / step);
      });
  }
  return steepest;
}

/// Removes the specks of the digital staircase: 26-connected groups of fewer than
/// MinimumSpeckSize medial voxels of one material that all lie within ShallowDepth voxels of
/// the boundary. A voxelised curved surface makes such groups where a few voxels of a row stick
/// out (on a 100^3 sphere they gave 10 % of the surface a local feature size below R / 3); a
/// real thin part (a plate or a rod 1-4 voxels thick) makes a large group. `visited`: scratch
/// space of one byte per voxel.
void RemoveSurfaceSpecks(const LabelGrid& grid,
  const DistanceField& distance,
  float shallow,
  const std::uint8_t* rodRegion,
  std::vector<std::uint8_t>& medial,
  std::vector<std::uint8_t>& visited)
{
  const GridGeometry& g = grid.Geometry;
  std::fill(visited.begin(), visited.end(), std::uint8_t(0));
  std::vector<std::size_t> group;
  for (std::size_t start = 0; start < medial.size(); ++start)
  {
    if (!medial[start] || visited[start])
    {
      continue;
    }
    // The whole group, breadth first (a partial visit would leave fragments for later starts).
    group.assign(1, start);
    visited[start] = 1;
    bool keep = false;
    for (std::size_t head = 0; head < group.size(); ++head)
    {
      keep = keep || distance.Distance[group[head]] > shallow;
      ForEachNeighbour26(g,
        group[head],
        [&](std::size_t q, int, int, int)
        {
          if (medial[q] && !visited[q] && grid.Material[q] == grid.Material[start])
          {
            visited[q] = 1;
            group.push_back(q);
          }
        });
    }
    if (!keep && group.size() < MinimumSpeckSize && rodRegion[start] &&
        SteepestClimb(grid, distance, group) < RidgeSlope)
    {
      keep = true;
    }
    if (!keep && group.size() < MinimumSpeckSize)
    {
      for (std::size_t q : group)
      {
        medial[q] = 0;
      }
    }
  }
}
} // namespace

namespace
{
/// One slab k of the pair pass: each pair (p, p + e_a) once, by p. pair[p] bit 0: p is medial
/// (1 voxel thin, or one of its pairs marks it); bit 1 + a: the pair (p, p + e_a) marks p + e_a.
void MarkPairsOfSlab(const PairTest& test,
  const DistanceField& distance,
  float halfCoarsest,
  int k,
  std::vector<std::uint8_t>& pair)
{
  const LabelGrid& grid = test.Grid;
  const GridGeometry& g = grid.Geometry;
  const std::size_t strides[3] = { 1, std::size_t(g.Dims[0]), std::size_t(g.Dims[0]) * g.Dims[1] };
  const std::vector<std::uint32_t>& feature = distance.Feature;
  for (int j = 0; j < g.Dims[1]; ++j)
    for (int i = 0; i < g.Dims[0]; ++i)
    {
      const std::size_t p = g.Index(i, j, k);
      std::uint8_t bits = 0;
      // Only a voxel with a boundary face (at half a spacing) can be 1 voxel thin.
      if (feature[p] != NoFeature && distance.Distance[p] <= halfCoarsest &&
          IsThinVoxel(grid, i, j, k))
      {
        bits = 1;
      }
      const int c[3] = { i, j, k };
      for (int a = 0; a < 3; ++a)
      {
        const std::size_t q = p + strides[a];
        if (c[a] + 1 >= g.Dims[a] || feature[p] == feature[q] || feature[p] == NoFeature ||
            feature[q] == NoFeature || grid.Material[p] != grid.Material[q])
        {
          continue;
        }
        int nb[3] = { i, j, k };
        ++nb[a];
        const int marked =
          test.Marks(p, test.Centre(i, j, k), q, test.Centre(nb[0], nb[1], nb[2]), true);
        bits |= marked == 0 ? 1 : marked == 1 ? std::uint8_t(2 << a) : 0;
      }
      pair[p] = bits;
    }
}

/// Slab k of the rod rule, after the pair pass: rod[p] = 1 where p is on a rod's axis
/// (IsRodAxis) in the rule's region and neither p nor any of its 26 neighbours is medial by the
/// pairs. The rule fills the axes that the pair test misses; beside the pairs' axis it would only
/// add a second layer (the torus's core, between two voxel layers: the pairs marked one layer,
/// the rule the other, and its density moved).
void MarkRodAxesOfSlab(const PairTest& test,
  const DistanceField& distance,
  int k,
  const std::vector<std::uint8_t>& medial,
  std::vector<std::uint8_t>& rod)
{
  const GridGeometry& g = test.Grid.Geometry;
  for (int j = 0; j < g.Dims[1]; ++j)
    for (int i = 0; i < g.Dims[0]; ++i)
    {
      const std::size_t p = g.Index(i, j, k);
      rod[p] = 0;
      if (!test.RodRegion[p] || distance.Feature[p] == NoFeature ||
          !IsRodAxis(test, distance, i, j, k))
      {
        continue; // the cheap tests of IsRodAxis reject most voxels before the neighbours
      }
      bool beside = false;
      for (int dz = -1; dz <= 1 && !beside; ++dz)
        for (int dy = -1; dy <= 1 && !beside; ++dy)
          for (int dx = -1; dx <= 1 && !beside; ++dx)
          {
            const int x = i + dx, y = j + dy, z = k + dz;
            beside = x >= 0 && y >= 0 && z >= 0 && x < g.Dims[0] && y < g.Dims[1] &&
                     z < g.Dims[2] && medial[g.Index(x, y, z)];
          }
      rod[p] = !beside;
    }
}

/// Slab k of the medial voxels: the marks from the voxel itself and from its lower neighbours,
/// row by row, branch-free (no concurrent writes).
void GatherMarksOfSlab(const GridGeometry& g,
  int k,
  const std::vector<std::uint8_t>& pair,
  std::vector<std::uint8_t>& medial)
{
  const int nx = g.Dims[0];
  const std::size_t slab = std::size_t(nx) * g.Dims[1];
  for (int j = 0; j < g.Dims[1]; ++j)
  {
    const std::size_t row = g.Index(0, j, k);
    const std::uint8_t* a = pair.data() + row;
    std::uint8_t* m = medial.data() + row;
    for (int i = 0; i < nx; ++i)
    {
      m[i] = a[i] & 1;
    }
    for (int i = 1; i < nx; ++i)
    {
      m[i] |= (a[i - 1] >> 1) & 1;
    }
    if (j > 0)
    {
      for (int i = 0; i < nx; ++i)
      {
        m[i] |= (a[i - nx] >> 2) & 1;
      }
    }
    if (k > 0)
    {
      for (int i = 0; i < nx; ++i)
      {
        m[i] |= (a[i - slab] >> 3) & 1;
      }
    }
  }
}
} // namespace

std::vector<std::uint8_t> ComputeMedialAxis(const LabelGrid& grid,
  const DistanceField& distance,
  double pruningAngle,
  int threads,
  StopFlag* stop)
{
  threads = ResolveThreads(threads);
  const GridGeometry& g = grid.Geometry;
  const std::int64_t n = static_cast<std::int64_t>(g.NumberOfVoxels());
  PairTest test{ grid, distance.Feature, FaceIndexer(g), std::cos(pruningAngle * M_PI / 180.0) };
  const double coarsest = *std::max_element(g.Spacing.begin(), g.Spacing.end());
  test.ShallowDepth2 = ShallowDepth * ShallowDepth * coarsest * coarsest;
  const double finest = *std::min_element(g.Spacing.begin(), g.Spacing.end());
  test.TieFloor = 1e-9 * finest * finest; // scale-free: 1e-9 at spacing 1
  std::vector<std::uint8_t> rodRegion = SingleLabelComponents(grid);
  if (grid.NumberOfMaterials() == 1)
  {
    std::fill(rodRegion.begin(), rodRegion.end(), std::uint8_t{ 1 }); // and the background's
  }
  test.RodRegion = rodRegion.data();
  std::vector<std::uint8_t> medial, pair;
  ResizeLarge(medial, n, threads);
  ResizeLarge(pair, n, threads);
  const float halfCoarsest = static_cast<float>(0.5 * coarsest * (1 + 1e-6));
  // Passes over slabs: the pairs, then every voxel gathers the marks of its pairs.
  ParallelFor(0,
    g.Dims[2],
    1,
    threads,
    stop,
    [&](std::int64_t k, std::int64_t, int)
    { MarkPairsOfSlab(test, distance, halfCoarsest, int(k), pair); });
  ParallelFor(0,
    g.Dims[2],
    1,
    threads,
    stop,
    [&](std::int64_t k, std::int64_t, int) { GatherMarksOfSlab(g, int(k), pair, medial); });
  // Then the rod rule, into `pair` (free now), where no medial voxel of the pairs is beside.
  ParallelFor(0,
    g.Dims[2],
    1,
    threads,
    stop,
    [&](std::int64_t k, std::int64_t, int)
    { MarkRodAxesOfSlab(test, distance, int(k), medial, pair); });
  for (std::size_t p = 0; p < medial.size(); ++p)
  {
    medial[p] |= pair[p];
  }
  if (stop && stop->Requested())
  {
    return medial; // incomplete: the caller stops
  }
  RemoveSurfaceSpecks(
    grid, distance, static_cast<float>(ShallowDepth * coarsest), rodRegion.data(), medial, pair);
  return medial;
}
} // namespace voxeltet
