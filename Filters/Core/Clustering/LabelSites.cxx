// SpreadLabelSites (Documentation/Algorithm.md section 3, step 6): every resolvable component of
// a label keeps sites that span it. With a graded density the sites of a component's clusters can
// all gather where its mass is, on its contact with other labels: fuzz seed 1, volume 103 (N 66),
// a ball of 4676 voxels touching a junction of three labels had its 8 sites on that contact
// surface and its rim, the tets between them were flat, and the dual gave the ball no tet. Such a
// component is flat in its sites: along the direction in which its sites spread least, their
// variance is below FlatVariance times the component's. Its cluster holding most of its voxels is
// split from the component's voxel farthest from the site, the id taken from the lightest cluster
// elsewhere (merged into a neighbour), and the passes run again.
#include "Clustering/CVDLevel.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace voxeltet
{
namespace cvd
{
namespace
{
constexpr std::size_t None = std::numeric_limits<std::size_t>::max();
// A component spans this many mean clusters (domain voxels / N) or more: resolvable (issue 11).
constexpr double ResolvableClusters = 8.0;
// Flat: the sites' variance along their least direction below this fraction of the component's
// (the voxel's own extent added to both). Measured: 0.024 for the ball of volume 103, 0.8 to 1.1
// for the other labels there, 0.008 to 0.16 for the thin labels of JHU 2 mm at N 5000 that the
// mesh shrinks to a third of their volume.
constexpr double FlatVariance = 0.1;

using Matrix3 = std::array<std::array<double, 3>, 3>;

// The eigenvector of the smallest eigenvalue of a symmetric 3x3 matrix (cyclic Jacobi).
Vec3 LeastDirection(Matrix3 a)
{
  Matrix3 v{ { { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 } } };
  for (int sweep = 0; sweep < 32; ++sweep)
  {
    const double off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    if (off <= 1e-30 * (a[0][0] * a[0][0] + a[1][1] * a[1][1] + a[2][2] * a[2][2]))
    {
      break;
    }
    for (int p = 0; p < 2; ++p)
    {
      for (int q = p + 1; q < 3; ++q)
      {
        if (a[p][q] == 0)
        {
          continue;
        }
        const double theta = (a[q][q] - a[p][p]) / (2 * a[p][q]);
        const double t = (theta >= 0 ? 1 : -1) / (std::abs(theta) + std::sqrt(theta * theta + 1));
        const double c = 1 / std::sqrt(t * t + 1), s = t * c;
        for (int k = 0; k < 3; ++k) // a = J^T a J, v = v J
        {
          const double akp = a[k][p], akq = a[k][q];
          a[k][p] = c * akp - s * akq;
          a[k][q] = s * akp + c * akq;
        }
        for (int k = 0; k < 3; ++k)
        {
          const double apk = a[p][k], aqk = a[q][k];
          a[p][k] = c * apk - s * aqk;
          a[q][k] = s * apk + c * aqk;
          const double vkp = v[k][p], vkq = v[k][q];
          v[k][p] = c * vkp - s * vkq;
          v[k][q] = s * vkp + c * vkq;
        }
      }
    }
  }
  int least = 0;
  for (int k = 1; k < 3; ++k)
  {
    least = a[k][k] < a[least][least] ? k : least;
  }
  return { v[0][least], v[1][least], v[2][least] };
}

// Sums of points: count, first and second moments.
struct Moments
{
  double Count = 0;
  Vec3 Sum{ 0, 0, 0 };
  Matrix3 Outer{};

  void Add(const Vec3& x)
  {
    Count += 1;
    for (int a = 0; a < 3; ++a)
    {
      Sum[a] += x[a];
      for (int b = 0; b < 3; ++b)
      {
        Outer[a][b] += x[a] * x[b];
      }
    }
  }
  /// The covariance plus `extent` on the diagonal.
  Matrix3 Covariance(const Vec3& extent) const
  {
    Matrix3 c{};
    for (int a = 0; a < 3; ++a)
    {
      for (int b = 0; b < 3; ++b)
      {
        c[a][b] =
          Outer[a][b] / Count - Sum[a] * Sum[b] / (Count * Count) + (a == b ? extent[a] : 0);
      }
    }
    return c;
  }
};

double Along(const Matrix3& m, const Vec3& u)
{
  double s = 0;
  for (int a = 0; a < 3; ++a)
  {
    for (int b = 0; b < 3; ++b)
    {
      s += u[a] * m[a][b] * u[b];
    }
  }
  return s;
}

// A resolvable component of one label: its voxel moments, and per cluster that holds some of its
// voxels how many (sorted by cluster).
struct LabelComponent
{
  std::int32_t Material = 0;
  Moments Voxels;
  std::vector<std::pair<std::int32_t, std::size_t>> Clusters;
  std::size_t Start = None;    // its first voxel (in voxel order)
  std::size_t Farthest = None; // set for a flat component: its split source
};

// The 6-connected component of start's label that holds start (clustered voxels only): visit(q)
// once per voxel reached, start first, in flood order; seen: one bit per voxel, set on the voxels
// reached; queue: scratch (the flood's front only, see VoxelGraph::FloodFront).
template<class Visit>
void FillLabelComponent(const CVDLevel& level,
  std::size_t start,
  std::vector<bool>& seen,
  std::vector<std::size_t>& queue,
  Visit&& visit)
{
  const std::vector<std::int32_t>& cluster = level.ClusterId;
  const auto& mat = level.Grid().Material;
  seen[start] = true;
  visit(start);
  level.Graph().FloodFront(start,
    queue,
    [&](std::size_t, std::size_t q)
    {
      if (cluster[q] < 0 || seen[q] || mat[q] != mat[start])
      {
        return false;
      }
      seen[q] = true;
      visit(q);
      return true;
    });
}

// Per cluster: the labels of the label set its site lies on (its material when interior).
std::vector<std::vector<std::int32_t>> SiteLabels(const CVDLevel& level)
{
  const std::size_t clusters = level.Clusters.size();
  std::vector<std::vector<std::int32_t>> labels(clusters);
  std::vector<std::uint64_t> key(clusters);
  for (std::size_t c = 0; c < clusters; ++c)
  {
    key[c] = level.Model().SiteLabelSet(level.Clusters[c]);
  }
  const auto& mat = level.Grid().Material;
  for (std::size_t p = 0; p < level.ClusterId.size(); ++p)
  {
    const std::int32_t c = level.ClusterId[p];
    if (c < 0 || !labels[c].empty() || (key[c] != 0 && level.VoxelClass[p] < 2))
    {
      continue;
    }
    if (key[c] == 0)
    {
      labels[c].push_back(mat[p]);
      continue;
    }
    int ijk[3];
    level.Graph().IJK(p, ijk);
    if (level.MakeElement(p, ijk).LabelSet == key[c])
    {
      std::int32_t set[7];
      const int n = level.Graph().LabelSet(mat, p, ijk, set);
      labels[c].assign(set, set + n);
    }
  }
  return labels;
}

// The voxels of one component per cluster, counted as they are reached: one zero per cluster of
// scratch (Count), the clusters touched, and no entry per voxel (on the 200^3 sphere a list of the
// component's voxels took up to 48 MiB of the clustering's peak).
struct ClusterCounter
{
  std::vector<std::size_t> Count;
  std::vector<std::int32_t> Touched;

  void Add(std::int32_t c)
  {
    if (Count[c]++ == 0)
    {
      Touched.push_back(c);
    }
  }
  /// The clusters with their counts, in cluster order; Count left zero for the next component.
  std::vector<std::pair<std::int32_t, std::size_t>> Take()
  {
    std::sort(Touched.begin(), Touched.end());
    std::vector<std::pair<std::int32_t, std::size_t>> clusters;
    clusters.reserve(Touched.size());
    for (std::int32_t c : Touched)
    {
      clusters.emplace_back(c, Count[c]);
      Count[c] = 0;
    }
    Touched.clear();
    return clusters;
  }
};

// The resolvable 6-connected components of each label. No per-voxel component id (4 bytes per
// voxel at the clustering's peak) and no list of a component's voxels: its moments and counts
// are summed as the flood reaches them (in the same order as from a list), and the few flat
// ones are filled again from their Start.
std::vector<LabelComponent> FindLabelComponents(const CVDLevel& level)
{
  const std::vector<std::int32_t>& cluster = level.ClusterId;
  const std::size_t n = cluster.size();
  const double resolvable =
    ResolvableClusters * level.NumberOfDomainVoxels() / level.Clusters.size();
  std::vector<LabelComponent> list;
  std::vector<bool> seen(n, false);
  std::vector<std::size_t> queue;
  ClusterCounter counter;
  counter.Count.assign(level.Clusters.size(), 0);
  for (std::size_t start = 0; start < n; ++start)
  {
    if (cluster[start] < 0 || seen[start])
    {
      continue;
    }
    LabelComponent k;
    std::size_t voxels = 0;
    FillLabelComponent(level,
      start,
      seen,
      queue,
      [&](std::size_t p)
      {
        int ijk[3];
        level.Graph().IJK(p, ijk);
        k.Voxels.Add(level.Gamma(ijk));
        counter.Add(cluster[p]);
        ++voxels;
      });
    k.Clusters = counter.Take();
    if (static_cast<double>(voxels) < resolvable)
    {
      continue;
    }
    k.Material = level.Grid().Material[start];
    k.Start = start;
    list.push_back(std::move(k));
  }
  return list;
}

// The split source of a flat component k: of its voxels in cluster c, the one farthest from
// c's site (the first in voxel order on a tie).
void FindFarthest(const CVDLevel& level, std::int32_t c, LabelComponent& k)
{
  std::vector<bool> seen(level.ClusterId.size(), false);
  std::vector<std::size_t> queue;
  const Vec3 z = level.Model().Site(level.Clusters[c]);
  double far = -1;
  FillLabelComponent(level,
    k.Start,
    seen,
    queue,
    [&](std::size_t p)
    {
      if (level.ClusterId[p] != c)
      {
        return;
      }
      int ijk[3];
      level.Graph().IJK(p, ijk);
      const Vec3 g = level.Gamma(ijk);
      const double d = (g[0] - z[0]) * (g[0] - z[0]) + (g[1] - z[1]) * (g[1] - z[1]) +
                       (g[2] - z[2]) * (g[2] - z[2]);
      if (d > far || (d == far && p < k.Farthest))
      {
        far = d;
        k.Farthest = p;
      }
    });
}

// Marks the flat components (see the top of the file): their Farthest is the voxel of the
// component, in its cluster holding most of its voxels, farthest from that cluster's site.
// Returns per flat component that cluster.
std::vector<std::int32_t> MarkFlatComponents(const CVDLevel& level,
  std::vector<LabelComponent>& list)
{
  const std::vector<std::vector<std::int32_t>> labels = SiteLabels(level);
  Vec3 extent;
  for (int a = 0; a < 3; ++a)
  {
    extent[a] = level.Spacing()[a] * level.Spacing()[a] / 12; // a voxel is not a point
  }
  std::vector<std::int32_t> split(list.size(), -1);
  for (std::size_t k = 0; k < list.size(); ++k)
  {
    LabelComponent& component = list[k];
    Moments sites;
    std::pair<std::int32_t, std::size_t> most{ -1, 0 };
    for (const auto& [c, count] : component.Clusters)
    {
      const auto& l = labels[c];
      if (std::find(l.begin(), l.end(), component.Material) != l.end())
      {
        sites.Add(level.Model().Site(level.Clusters[c]));
      }
      most = count > most.second ? std::make_pair(c, count) : most;
    }
    bool flat = sites.Count < 4;
    if (!flat)
    {
      const Matrix3 s = sites.Covariance(extent);
      const Vec3 u = LeastDirection(s);
      flat = Along(s, u) < FlatVariance * Along(component.Voxels.Covariance(extent), u);
    }
    split[k] = flat ? most.first : -1;
  }
  for (std::size_t k = 0; k < list.size(); ++k)
  {
    if (split[k] >= 0)
    {
      FindFarthest(level, split[k], list[k]);
    }
  }
  return split;
}
} // namespace

int CVDLevel::SpreadLabelSites(const std::vector<std::int32_t>& component,
  const std::vector<int>& minimum)
{
  std::vector<LabelComponent> list = FindLabelComponents(*this);
  const std::vector<std::int32_t> split = MarkFlatComponents(*this, list);
  // Donors of an id: clusters of no flat component, in a domain component above its minimum.
  const std::size_t clusters = Clusters.size();
  std::vector<char> donor(clusters, 1);
  for (std::size_t k = 0; k < list.size(); ++k)
  {
    for (const auto& entry : list[k].Clusters)
    {
      donor[entry.first] = split[k] < 0 ? donor[entry.first] : 0;
    }
  }
  std::vector<int> count(minimum.size(), 0);
  for (std::size_t c = 0; c < clusters && !component.empty(); ++c)
  {
    if (Anchor[c] != None)
    {
      ++count[component[Anchor[c]]];
    }
  }
  for (std::size_t c = 0; c < clusters && !component.empty(); ++c)
  {
    const std::int32_t d = Anchor[c] != None ? component[Anchor[c]] : -1;
    donor[c] = donor[c] && d >= 0 && count[d] > minimum[d];
  }
  std::vector<std::int32_t> freeIds;
  std::vector<char> merged(clusters, 0);
  std::vector<std::pair<std::int32_t, std::size_t>> splits; // cluster, source voxel
  for (std::size_t k = 0; k < list.size(); ++k)
  {
    if (split[k] < 0 || list[k].Farthest == None || merged[split[k]] ||
        Clusters[split[k]].Size < 2 || !MergeSmallestCluster(freeIds, merged, &donor))
    {
      continue;
    }
    merged[split[k]] = 1; // one split per cluster and round
    splits.emplace_back(split[k], list[k].Farthest);
    const std::int32_t d = component.empty() ? -1 : component[Anchor[freeIds.back()]];
    if (d >= 0 && --count[d] <= minimum[d])
    {
      for (std::size_t c = 0; c < clusters; ++c) // d is at its minimum: no more donors there
      {
        donor[c] = donor[c] && (Anchor[c] == None || component[Anchor[c]] != d);
      }
    }
  }
  if (splits.empty())
  {
    return 0;
  }
  Reset();
  for (std::size_t s = 0; s < splits.size(); ++s)
  {
    SplitCluster(splits[s].first, freeIds[s], splits[s].second);
  }
  Reset();
  return static_cast<int>(splits.size());
}
} // namespace cvd
} // namespace voxeltet
