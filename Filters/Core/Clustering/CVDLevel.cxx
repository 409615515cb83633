#include "Clustering/CVDLevel.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <queue>
#include <random>

namespace voxeltet
{
namespace cvd
{
namespace
{
constexpr std::uint8_t Visited = 2;
constexpr std::uint8_t Border = 4; // on the image border: some 6-neighbours are missing
// Visit's result bits: it moved a voxel; p stays queued for the next pass; p is deferred.
constexpr int VisitMoved = 1;
constexpr int VisitQueued = 2;
constexpr int VisitDeferred = 4;
constexpr std::size_t None = std::numeric_limits<std::size_t>::max();
// A move whose connectivity the 3x3x3 test cannot decide gets a BFS inside the cluster; past
// this many voxels it is refused (conservative: connectivity is never broken).
constexpr std::size_t BfsLimit = 1u << 10;

double Dot(const Vec3& a, const Vec3& b)
{
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

double Dist2(const Vec3& a, const Vec3& b)
{
  const Vec3 d{ a[0] - b[0], a[1] - b[1], a[2] - b[2] };
  return Dot(d, d);
}
} // namespace

void ClusterSums::Add(const Element& e, int sign)
{
  const double m = sign * e.m;
  M += m;
  Q += sign * e.q;
  for (int a = 0; a < 3; ++a)
  {
    S[a] += m * e.g[a];
  }
  Size += sign;
  if (e.cls < 2)
  {
    return;
  }
  auto it = std::find_if(
    Boundary.begin(), Boundary.end(), [&e](const BoundarySums& b) { return b.Key == e.key; });
  if (it == Boundary.end())
  {
    Boundary.push_back(BoundarySums{ e.key, e.cls, 0, 0, { 0, 0, 0 } });
    it = Boundary.end() - 1;
  }
  it->Count += sign;
  it->M += m;
  for (int a = 0; a < 3; ++a)
  {
    it->B[a] += m * e.beta[a];
  }
  if (it->Count == 0)
  {
    *it = Boundary.back();
    Boundary.pop_back();
  }
}

namespace
{
// The label set a constrained site lies on (a refinement of paper eq. 11): among the cluster's
// boundary voxels of the highest class, those of the heaviest label set (ties: smallest key),
// so that a cluster touching two separate interfaces of one class keeps its site on one of
// them instead of between them. `e` is added (sign 1) or removed (sign -1) first.
struct Choice
{
  int Class = 1;
  double M = 0;
  Vec3 B{ 0, 0, 0 };
  std::uint64_t Key = 0;

  void Offer(int cls, double m, const Vec3& b, std::uint64_t key)
  {
    if (cls > Class || (cls == Class && (m > M || (m == M && key < Key))))
    {
      Class = cls;
      M = m;
      B = b;
      Key = key;
    }
  }
};

Choice Choose(const ClusterSums& c, const Element* e, int sign)
{
  Choice best;
  bool matched = false;
  for (const BoundarySums& b : c.Boundary)
  {
    if (e && e->cls >= 2 && b.Key == e->key)
    {
      matched = true;
      if (b.Count + sign > 0)
      {
        const double m = sign * e->m;
        best.Offer(b.Class,
          b.M + m,
          { b.B[0] + m * e->beta[0], b.B[1] + m * e->beta[1], b.B[2] + m * e->beta[2] },
          b.Key);
      }
    }
    else
    {
      best.Offer(b.Class, b.M, b.B, b.Key);
    }
  }
  if (e && e->cls >= 2 && !matched && sign > 0)
  {
    best.Offer(e->cls, e->m, { e->m * e->beta[0], e->m * e->beta[1], e->m * e->beta[2] }, e->key);
  }
  return best;
}
} // namespace

CVDLevel::CVDLevel(const LabelGrid& grid,
  const float* density,
  float densityFloor,
  double unit,
  const Vec3& shift,
  bool constrain,
  int threads)
  : LevelGrid(grid)
  , Density(density)
  , DensityFloor(densityFloor)
  , LevelSpacing{ grid.Geometry.Spacing[0] / unit,
    grid.Geometry.Spacing[1] / unit,
    grid.Geometry.Spacing[2] / unit }
  , GridShift(shift)
  , Constrain(constrain)
  , Threads(std::max(1, threads))
  , VoxelVolume(LevelSpacing[0] * LevelSpacing[1] * LevelSpacing[2])
{
  const auto& d = grid.Geometry.Dims;
  Stride = { 1, d[0], static_cast<std::ptrdiff_t>(d[0]) * d[1] };
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(grid.Geometry.NumberOfVoxels());
  Flags.assign(n, 0);
#pragma omp parallel for num_threads(Threads) schedule(static)
  for (std::ptrdiff_t p = 0; p < n; ++p)
  {
    int i, j, k;
    grid.Geometry.IJK(p, i, j, k);
    if (i == 0 || j == 0 || k == 0 || i + 1 == d[0] || j + 1 == d[1] || k + 1 == d[2])
    {
      Flags[p] = Border;
    }
  }
}

double CVDLevel::SeedWeight(std::size_t p) const
{
  return Density ? std::pow(static_cast<double>(std::max(Density[p], DensityFloor)), 0.6) : 1.0;
}

double CVDLevel::Mass(std::size_t p) const
{
  return Density ? std::max(Density[p], DensityFloor) * VoxelVolume : VoxelVolume;
}

int CVDLevel::Neighbours(std::size_t p, std::size_t out[6]) const
{
  if (!(Flags[p] & Border)) // the common case, without the index division
  {
    for (int a = 0; a < 3; ++a)
    {
      out[2 * a] = p - Stride[a];
      out[2 * a + 1] = p + Stride[a];
    }
    return 6;
  }
  int ijk[3];
  IJK(p, ijk);
  int n = 0;
  for (int a = 0; a < 3; ++a)
  {
    if (ijk[a] > 0)
    {
      out[n++] = p - Stride[a];
    }
    if (ijk[a] + 1 < LevelGrid.Geometry.Dims[a])
    {
      out[n++] = p + Stride[a];
    }
  }
  return n;
}

void CVDLevel::Classify()
{
  const auto& geo = LevelGrid.Geometry;
  const auto& mat = LevelGrid.Material;
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(geo.NumberOfVoxels());
  VoxelClass.assign(n, 0);
  std::size_t domain = 0;
#pragma omp parallel for num_threads(Threads) schedule(static) reduction(+ : domain)
  for (std::ptrdiff_t p = 0; p < n; ++p)
  {
    if (mat[p] == Outside)
    {
      continue;
    }
    ++domain;
    int ijk[3];
    geo.IJK(p, ijk[0], ijk[1], ijk[2]);
    std::int32_t labels[7] = { mat[p] };
    int distinct = 1;
    for (int a = 0; a < 3; ++a)
    {
      for (int d = -1; d <= 1; d += 2)
      {
        const int c = ijk[a] + d;
        const std::int32_t l = c < 0 || c >= geo.Dims[a] ? ImageSide(a, d) : mat[p + d * Stride[a]];
        if (std::find(labels, labels + distinct, l) == labels + distinct)
        {
          labels[distinct++] = l;
        }
      }
    }
    VoxelClass[p] = static_cast<std::uint8_t>(std::min(distinct, 4));
  }
  DomainVoxels = domain;
}

void CVDLevel::IJK(std::size_t p, int ijk[3]) const
{
  // LabelGrid::IJK with 32-bit divisions when the index fits (they are several times faster).
  const auto& d = LevelGrid.Geometry.Dims;
  if (p <= std::numeric_limits<std::uint32_t>::max())
  {
    const std::uint32_t index = static_cast<std::uint32_t>(p);
    const std::uint32_t rest = index / static_cast<std::uint32_t>(d[0]);
    ijk[0] = static_cast<int>(index - rest * static_cast<std::uint32_t>(d[0]));
    ijk[1] = static_cast<int>(rest % static_cast<std::uint32_t>(d[1]));
    ijk[2] = static_cast<int>(rest / static_cast<std::uint32_t>(d[1]));
    return;
  }
  LevelGrid.Geometry.IJK(p, ijk[0], ijk[1], ijk[2]);
}

Element CVDLevel::MakeElement(std::size_t p) const
{
  int ijk[3];
  IJK(p, ijk);
  return MakeElement(p, ijk);
}

int CVDLevel::TopClass(const ClusterSums& c) const
{
  return Choose(c, nullptr, 0).Class;
}

std::uint64_t CVDLevel::SiteKey(const ClusterSums& c) const
{
  return Choose(c, nullptr, 0).Key;
}

Vec3 CVDLevel::Site(const ClusterSums& c) const
{
  const Choice choice = Constrain ? Choose(c, nullptr, 0) : Choice{};
  if (choice.Class >= 2) // paper eq. 11: the mean of beta_p on the chosen label set
  {
    return { choice.B[0] / choice.M, choice.B[1] / choice.M, choice.B[2] / choice.M };
  }
  return { c.S[0] / c.M, c.S[1] / c.M, c.S[2] / c.M }; // eq. 10: the centroid
}

void CVDLevel::Refresh(ClusterSums& c) const
{
  const Choice choice = Constrain ? Choose(c, nullptr, 0) : Choice{};
  c.Constrained = choice.Class >= 2 && c.Size > 0;
  if (c.Constrained)
  {
    c.Z = { choice.B[0] / choice.M, choice.B[1] / choice.M, choice.B[2] / choice.M };
  }
  c.G = { c.S[0] / c.M, c.S[1] / c.M, c.S[2] / c.M };
  c.E = Energy(c, nullptr, 0);
}

double CVDLevel::Energy(const ClusterSums& c, const Element* e, int sign) const
{
  // E_i = Q_i - 2 z_i.S_i + M_i |z_i|^2 of C_i with e added (sign 1) or removed (sign -1).
  const int size = c.Size + (e ? sign : 0);
  if (size <= 0)
  {
    return 0;
  }
  if (!e)
  {
    const Vec3 z = Site(c);
    return c.Q - 2 * Dot(z, c.S) + c.M * Dot(z, z);
  }
  const double m = sign * e->m;
  const double M = c.M + m;
  const double Q = c.Q + sign * e->q;
  const Vec3 S{ c.S[0] + m * e->g[0], c.S[1] + m * e->g[1], c.S[2] + m * e->g[2] };
  Vec3 z;
  if (Constrain && e->cls < 2 && c.Constrained)
  {
    z = c.Z; // an interior voxel does not move a constrained site
  }
  else
  {
    const Choice choice =
      Constrain && (e->cls >= 2 || !c.Boundary.empty()) ? Choose(c, e, sign) : Choice{};
    const double inverse = 1.0 / (choice.Class >= 2 ? choice.M : M);
    const Vec3& sum = choice.Class >= 2 ? choice.B : S;
    z = { sum[0] * inverse, sum[1] * inverse, sum[2] * inverse };
  }
  return Q - 2 * Dot(z, S) + M * Dot(z, z);
}

double CVDLevel::Delta(const ClusterSums& c, const Element& e, int sign) const
{
  // E(C_i with e added or removed) - E_i. An interior voxel leaves a constrained site where it
  // is (the change is then its own term) and moves a centroid G by a known amount:
  // E(C + p) - E(C) = m M / (M + m) |gamma_p - G|^2, and likewise for a removal. These closed
  // forms are also free of the cancellation of Q - 2 z.S + M |z|^2.
  if (e.cls >= 2 || c.Size + sign <= 0)
  {
    return Energy(c, &e, sign) - c.E;
  }
  if (c.Constrained && Constrain)
  {
    return sign * e.m * Dist2(e.g, c.Z);
  }
  return sign * e.m * c.M / (c.M + sign * e.m) * Dist2(e.g, c.G);
}

double CVDLevel::TotalEnergy() const
{
  double total = 0;
  for (const ClusterSums& c : Clusters)
  {
    total += c.E;
  }
  return total;
}

void CVDLevel::SeedAndGrow(int numberOfClusters, std::uint32_t seed)
{
  // Seed (Documentation/Algorithm.md section 3): N voxels drawn with probability w_p / sum w, by
  // one sweep over sorted uniforms; a draw that hits an already seeded voxel moves on to the next
  // voxel. w_p = rho_p^(3/5), the point density of a CVD of density rho in 3D (Gersho): seeds drawn
  // by m_p crowd the dense parts (by (rho ratio)^(2/5)) and the passes then spend most of their
  // time moving clusters out of them.
  const std::size_t n = LevelGrid.Geometry.NumberOfVoxels();
  const auto& mat = LevelGrid.Material;
  ClusterId.assign(n, Outside);
  double total = 0;
  for (std::size_t p = 0; p < n; ++p)
  {
    if (mat[p] != Outside)
    {
      ClusterId[p] = Unassigned;
      total += SeedWeight(p);
    }
  }
  std::mt19937 engine(seed);
  std::vector<double> draws(numberOfClusters);
  for (double& u : draws)
  {
    u = (engine() + 0.5) * (total / 4294967296.0);
  }
  std::sort(draws.begin(), draws.end());
  std::vector<std::size_t> seeds;
  seeds.reserve(numberOfClusters);
  std::size_t next = 0;
  std::size_t pending = 0;
  double accumulated = 0;
  for (std::size_t p = 0; p < n; ++p)
  {
    if (mat[p] == Outside)
    {
      continue;
    }
    accumulated += SeedWeight(p);
    for (; next < draws.size() && draws[next] < accumulated; ++next)
    {
      ++pending;
    }
    if (pending > 0)
    {
      ClusterId[p] = static_cast<std::int32_t>(seeds.size());
      seeds.push_back(p);
      --pending;
    }
  }
  pending += draws.size() - next;
  for (std::size_t p = 0; p < n && pending > 0; ++p) // draws carried past the last voxel
  {
    if (ClusterId[p] == Unassigned)
    {
      ClusterId[p] = static_cast<std::int32_t>(seeds.size());
      seeds.push_back(p);
      --pending;
    }
  }
  Clusters.assign(numberOfClusters, ClusterSums{});
  GrowInto(std::move(seeds));
}

void CVDLevel::GrowInto(std::vector<std::size_t> front)
{
  // Grow: all clusters at once, breadth first over the 6-connected voxel graph, so that each
  // cluster stays connected to its seed (or to the piece it grows from).
  std::vector<std::uint32_t> queue(front.begin(), front.end());
  for (std::size_t head = 0; head < queue.size(); ++head)
  {
    const std::size_t p = queue[head];
    std::size_t nb[6];
    const int k = Neighbours(p, nb);
    for (int t = 0; t < k; ++t)
    {
      if (ClusterId[nb[t]] == Unassigned)
      {
        ClusterId[nb[t]] = ClusterId[p];
        queue.push_back(static_cast<std::uint32_t>(nb[t]));
      }
    }
  }
}

void CVDLevel::ProjectFrom(const CVDLevel& coarse)
{
  const auto& geo = LevelGrid.Geometry;
  const auto& cgeo = coarse.Grid().Geometry;
  const auto& mat = LevelGrid.Material;
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(geo.NumberOfVoxels());
  ClusterId.assign(n, Outside);
#pragma omp parallel for num_threads(Threads) schedule(static)
  for (std::ptrdiff_t p = 0; p < n; ++p)
  {
    if (mat[p] != Outside)
    {
      int i, j, k;
      geo.IJK(p, i, j, k);
      const std::int32_t c = coarse.ClusterId[cgeo.Index(i / 2, j / 2, k / 2)];
      ClusterId[p] = c >= 0 ? c : Unassigned;
    }
  }
  Clusters.assign(coarse.Clusters.size(), ClusterSums{});
}

std::vector<std::size_t> CVDLevel::CollectCluster(std::size_t start)
{
  const std::int32_t c = ClusterId[start];
  std::vector<std::size_t> voxels{ start };
  Flags[start] |= Visited;
  for (std::size_t head = 0; head < voxels.size(); ++head)
  {
    std::size_t nb[6];
    const int k = Neighbours(voxels[head], nb);
    for (int t = 0; t < k; ++t)
    {
      if (ClusterId[nb[t]] == c && !(Flags[nb[t]] & Visited))
      {
        Flags[nb[t]] |= Visited;
        voxels.push_back(nb[t]);
      }
    }
  }
  for (std::size_t v : voxels)
  {
    Flags[v] &= static_cast<std::uint8_t>(~Visited);
  }
  return voxels;
}

long long CVDLevel::RepairConnectivity(bool sumsAreCurrent)
{
  // RepairConnectivity (Documentation/Algorithm.md section 3): each cluster keeps its heaviest
  // 6-connected piece; the other pieces are released and grown into by their neighbours; released
  // components that no cluster reaches get a free id (merging the smallest cluster into a
  // neighbour when none is free); ids left empty re-seed by splitting the worst clusters.
  const std::size_t n = LevelGrid.Geometry.NumberOfVoxels();
  const std::size_t numberOfClusters = Clusters.size();
  std::vector<double> mainMass(numberOfClusters, -1);
  std::vector<std::size_t> mainStart(numberOfClusters, None);
  std::vector<std::pair<std::size_t, double>> pieces;
  long long changed = 0;
  for (std::size_t p = 0; p < n; ++p)
  {
    changed += ClusterId[p] == Unassigned;
    if (ClusterId[p] < 0 || (Flags[p] & Visited))
    {
      continue;
    }
    const std::vector<std::size_t> voxels = CollectCluster(p);
    double mass = 0;
    for (std::size_t v : voxels)
    {
      mass += Mass(v);
      Flags[v] |= Visited;
    }
    const std::int32_t c = ClusterId[p];
    pieces.emplace_back(p, mass);
    if (mass > mainMass[c])
    {
      mainMass[c] = mass;
      mainStart[c] = p;
    }
  }
  for (std::uint8_t& f : Flags)
  {
    f &= static_cast<std::uint8_t>(~Visited);
  }
  for (const auto& piece : pieces)
  {
    if (mainStart[ClusterId[piece.first]] != piece.first)
    {
      const std::vector<std::size_t> voxels = CollectCluster(piece.first);
      for (std::size_t v : voxels)
      {
        ClusterId[v] = Unassigned;
      }
      changed += static_cast<long long>(voxels.size());
    }
  }
  std::vector<std::int32_t> freeIds;
  for (std::size_t c = 0; c < numberOfClusters; ++c)
  {
    if (mainStart[c] == None)
    {
      freeIds.push_back(static_cast<std::int32_t>(c));
    }
  }
  if (changed == 0 && freeIds.empty())
  {
    if (!sumsAreCurrent)
    {
      Reset();
    }
    return 0;
  }
  std::vector<std::size_t> front;
  for (std::size_t p = 0; p < n; ++p)
  {
    if (ClusterId[p] >= 0)
    {
      std::size_t nb[6];
      const int k = Neighbours(p, nb);
      for (int t = 0; t < k; ++t)
      {
        if (ClusterId[nb[t]] == Unassigned)
        {
          front.push_back(p);
          break;
        }
      }
    }
  }
  GrowInto(std::move(front));
  Reset();
  if (!AssignOrphanComponents(freeIds))
  {
    return -1;
  }
  Reset();
  if (!freeIds.empty())
  {
    changed += static_cast<long long>(freeIds.size());
    SplitWorstClusters(freeIds);
    Reset();
  }
  return changed;
}

bool CVDLevel::AssignOrphanComponents(std::vector<std::int32_t>& freeIds)
{
  // A released component that touches no cluster (an island of the domain) takes a free id.
  const std::size_t n = LevelGrid.Geometry.NumberOfVoxels();
  std::vector<char> merged(Clusters.size(), 0);
  std::reverse(freeIds.begin(), freeIds.end()); // pop_back gives the smallest id first
  for (std::size_t p = 0; p < n; ++p)
  {
    if (ClusterId[p] != Unassigned)
    {
      continue;
    }
    if (freeIds.empty() && !MergeSmallestCluster(freeIds, merged))
    {
      // Every cluster took part in a merge since the last sums: refresh them and go on.
      Reset();
      std::fill(merged.begin(), merged.end(), 0);
      if (!MergeSmallestCluster(freeIds, merged))
      {
        return false;
      }
    }
    const std::int32_t id = freeIds.back();
    freeIds.pop_back();
    ClusterId[p] = id;
    GrowInto({ p });
  }
  std::reverse(freeIds.begin(), freeIds.end());
  return true;
}

bool CVDLevel::MergeSmallestCluster(std::vector<std::int32_t>& freeIds,
  std::vector<char>& merged,
  const std::vector<char>* eligible)
{
  // Frees an id: the lightest cluster that has a neighbour joins the neighbour it shares the
  // most faces with (the union stays connected). Uses the sums of the last Reset().
  std::vector<std::int32_t> order;
  for (std::size_t c = 0; c < Clusters.size(); ++c)
  {
    if (!merged[c] && Clusters[c].Size > 0 && (!eligible || (*eligible)[c]))
    {
      order.push_back(static_cast<std::int32_t>(c));
    }
  }
  std::stable_sort(order.begin(),
    order.end(),
    [this](std::int32_t a, std::int32_t b) { return Clusters[a].M < Clusters[b].M; });
  for (std::int32_t c : order)
  {
    const std::vector<std::size_t> voxels = CollectCluster(Anchor[c]);
    std::vector<std::pair<std::int32_t, int>> faces;
    for (std::size_t v : voxels)
    {
      std::size_t nb[6];
      const int k = Neighbours(v, nb);
      for (int t = 0; t < k; ++t)
      {
        const std::int32_t o = ClusterId[nb[t]];
        if (o >= 0 && o != c)
        {
          faces.emplace_back(o, 1);
        }
      }
    }
    if (faces.empty())
    {
      continue;
    }
    std::sort(faces.begin(), faces.end());
    std::int32_t best = -1;
    int bestCount = 0;
    for (std::size_t a = 0; a < faces.size();)
    {
      std::size_t b = a;
      while (b < faces.size() && faces[b].first == faces[a].first)
      {
        ++b;
      }
      if (static_cast<int>(b - a) > bestCount)
      {
        bestCount = static_cast<int>(b - a);
        best = faces[a].first;
      }
      a = b;
    }
    for (std::size_t v : voxels)
    {
      ClusterId[v] = best;
    }
    merged[c] = 1;
    merged[best] = 1; // its anchor stays valid but its mass is stale: do not merge it again
    freeIds.push_back(c);
    return true;
  }
  return false;
}

void CVDLevel::SplitWorstClusters(std::vector<std::int32_t>& freeIds,
  const std::vector<char>* eligible)
{
  // Re-seed an empty cluster where the energy is worst: split the cluster of highest E_i
  // between its voxel a farthest from its site and the voxel b farthest from a, by a
  // two-source BFS inside the cluster (both halves stay connected).
  std::priority_queue<std::pair<double, std::int32_t>> heap;
  for (std::size_t c = 0; c < Clusters.size(); ++c)
  {
    if (Clusters[c].Size >= 2 && (!eligible || (*eligible)[c]))
    {
      heap.emplace(Clusters[c].E, static_cast<std::int32_t>(c));
    }
  }
  for (std::int32_t id : freeIds)
  {
    while (!heap.empty() && (Clusters[heap.top().second].Size < 2 ||
                              heap.top().first != Clusters[heap.top().second].E))
    {
      heap.pop();
    }
    if (heap.empty())
    {
      return;
    }
    const std::int32_t c = heap.top().second;
    heap.pop();
    const std::vector<std::size_t> voxels = CollectCluster(Anchor[c]);
    const Vec3 z = Site(Clusters[c]);
    std::size_t a = voxels[0];
    double far = -1;
    for (std::size_t v : voxels)
    {
      const double d = Dist2(MakeElement(v).g, z);
      if (d > far)
      {
        far = d;
        a = v;
      }
    }
    const Vec3 ga = MakeElement(a).g;
    std::size_t b = a;
    far = -1;
    for (std::size_t v : voxels)
    {
      const double d = Dist2(MakeElement(v).g, ga);
      if (d > far)
      {
        far = d;
        b = v;
      }
    }
    std::vector<std::size_t> queue{ a, b };
    Flags[a] |= Visited;
    Flags[b] |= Visited;
    ClusterId[b] = id;
    for (std::size_t head = 0; head < queue.size(); ++head)
    {
      std::size_t nb[6];
      const int k = Neighbours(queue[head], nb);
      for (int t = 0; t < k; ++t)
      {
        if (ClusterId[nb[t]] == c && !(Flags[nb[t]] & Visited))
        {
          Flags[nb[t]] |= Visited;
          ClusterId[nb[t]] = ClusterId[queue[head]];
          queue.push_back(nb[t]);
        }
      }
    }
    Clusters[c] = ClusterSums{};
    Clusters[id] = ClusterSums{};
    for (std::size_t v : voxels)
    {
      Flags[v] &= static_cast<std::uint8_t>(~Visited);
      Clusters[ClusterId[v]].Add(MakeElement(v), 1);
    }
    Refresh(Clusters[c]);
    Refresh(Clusters[id]);
    Anchor[c] = a;
    Anchor[id] = b;
    for (std::int32_t h : { c, id })
    {
      if (Clusters[h].Size >= 2)
      {
        heap.emplace(Clusters[h].E, h);
      }
    }
  }
}

int CVDLevel::EnsureMinimumClusters(const std::vector<std::int32_t>& component,
  const std::vector<int>& minimum)
{
  // Each cluster lies in one domain component (it is connected): count them per component.
  const std::size_t numberOfClusters = Clusters.size();
  std::vector<std::int32_t> of(numberOfClusters, -1);
  std::vector<int> count(minimum.size(), 0);
  for (std::size_t c = 0; c < numberOfClusters; ++c)
  {
    if (Anchor[c] != None)
    {
      of[c] = component[Anchor[c]];
      ++count[of[c]];
    }
  }
  int moved = 0;
  for (std::size_t k = 0; k < minimum.size(); ++k)
  {
    while (count[k] < minimum[k])
    {
      // An id from a cluster of a component above its minimum (merged into a neighbour of its
      // own component, which stays connected), then a split of the worst cluster of k.
      std::vector<char> donor(numberOfClusters, 0), target(numberOfClusters, 0);
      for (std::size_t c = 0; c < numberOfClusters; ++c)
      {
        donor[c] = of[c] >= 0 && count[of[c]] > minimum[of[c]];
        target[c] = of[c] == static_cast<std::int32_t>(k);
      }
      std::vector<std::int32_t> freeIds;
      std::vector<char> merged(numberOfClusters, 0);
      if (!MergeSmallestCluster(freeIds, merged, &donor))
      {
        return moved; // nothing to take: the minimums exceed the budget (not expected)
      }
      Reset();
      --count[of[freeIds[0]]];
      of[freeIds[0]] = static_cast<std::int32_t>(k);
      ++count[k];
      SplitWorstClusters(freeIds, &target);
      Reset();
      ++moved;
    }
  }
  return moved;
}

void CVDLevel::Reset()
{
  const std::size_t n = LevelGrid.Geometry.NumberOfVoxels();
  std::fill(Clusters.begin(), Clusters.end(), ClusterSums{});
  Anchor.assign(Clusters.size(), None);
  const std::size_t words = n / 64 + 1;
  Current.assign(words, 0);
  Next.assign(words, 0);
  LastEvaluation.assign(n, 0);
  Deferred.assign(words, 0);
  for (std::size_t p = 0; p < n; ++p)
  {
    const std::int32_t c = ClusterId[p];
    if (c < 0)
    {
      continue;
    }
    Clusters[c].Add(MakeElement(p), 1);
    if (Anchor[c] == None)
    {
      Anchor[c] = p;
    }
    std::size_t nb[6];
    const int k = Neighbours(p, nb);
    for (int t = 0; t < k; ++t)
    {
      if (ClusterId[nb[t]] >= 0 && ClusterId[nb[t]] != c)
      {
        Enqueue(p);
        break;
      }
    }
  }
  for (ClusterSums& c : Clusters)
  {
    Refresh(c);
  }
  Changed.assign(Clusters.size(), 1); // newer than the queued voxels' evaluation time 0
  Phase = 0;
}

void CVDLevel::Enqueue(std::size_t p)
{
  // Atomic: the workers of a parallel phase share the bit set (OR commutes: deterministic).
  __atomic_fetch_or(&Next[p >> 6], std::uint64_t(1) << (p & 63), __ATOMIC_RELAXED);
}

void CVDLevel::EnqueueAround(std::size_t p)
{
  // The voxels whose boundary status or neighbour clusters a move at p changed; the clusters
  // involved carry a newer change time, so these voxels will be evaluated again.
  Enqueue(p);
  std::size_t nb[6];
  const int k = Neighbours(p, nb);
  for (int t = 0; t < k; ++t)
  {
    if (IdOf(nb[t]) >= 0)
    {
      Enqueue(nb[t]);
    }
  }
}

void CVDLevel::AssignOwners(bool shifted)
{
  // Slabs of z layers: S = min(4, layers / 8) of them, or S + 1 shifted by half a slab (their
  // inner bounds are the middles of the first ones). Each cluster belongs to the slab holding
  // its centroid. Everything depends on the grid only, never on the thread count.
  const int layers = LevelGrid.Geometry.Dims[2];
  const int s = std::max(1, std::min(4, layers / 8));
  SlabBounds.clear();
  SlabBounds.push_back(0);
  for (int b = 1; b < (shifted ? s + 1 : s); ++b)
  {
    SlabBounds.push_back(shifted ? (2 * b - 1) * layers / (2 * s) : b * layers / s);
  }
  SlabBounds.push_back(layers);
  Owner.resize(Clusters.size());
  for (std::size_t c = 0; c < Clusters.size(); ++c)
  {
    const ClusterSums& sums = Clusters[c];
    const double z = sums.M > 0 ? sums.S[2] / sums.M : 0;
    const int layer = static_cast<int>(std::lround((z - GridShift[2]) / LevelSpacing[2]));
    const auto above = std::upper_bound(SlabBounds.begin() + 1, SlabBounds.end() - 1, layer);
    Owner[c] = static_cast<std::uint8_t>(above - SlabBounds.begin() - 1);
  }
}

long long CVDLevel::ParallelPhase(const std::vector<std::uint64_t>& queue, bool shifted)
{
  // One parallel phase: each slab visits the queued voxels of its layers and moves voxels
  // between the clusters it owns only; the voxels touching another slab's cluster go to
  // Deferred. No cluster is read or written by two slabs: the result does not depend on the
  // threads (the bit sets are updated with atomic ORs, which commute).
  AssignOwners(shifted);
  Deferred.assign(queue.size(), 0);
  const std::uint64_t phase = ++Phase;
  const std::size_t layer = static_cast<std::size_t>(Stride[2]);
  const int slabs = static_cast<int>(SlabBounds.size()) - 1;
  long long moves = 0;
#pragma omp parallel for num_threads(Threads) schedule(dynamic, 1) reduction(+ : moves)
  for (int slab = 0; slab < slabs; ++slab)
  {
    const std::size_t from = layer * static_cast<std::size_t>(SlabBounds[slab]);
    const std::size_t to = layer * static_cast<std::size_t>(SlabBounds[slab + 1]);
    std::uint64_t counter = phase << 32;
    for (std::size_t w = from / 64; w * 64 < to; ++w)
    {
      std::uint64_t bits = queue[w];
      if (w * 64 < from)
      {
        bits &= ~std::uint64_t(0) << (from - w * 64);
      }
      if (w * 64 + 64 > to)
      {
        bits &= ~(~std::uint64_t(0) << (to - w * 64));
      }
      moves += VisitWord(w, bits, slab, counter);
    }
  }
  return moves;
}

long long CVDLevel::SwapPass(int pass)
{
  // SwapPass (ACVD): visit the queued cluster-boundary voxels (a bit set, in voxel order). A
  // voxel is evaluated again only when its cluster or a neighbouring one changed since its last
  // evaluation (its moves, their energies and their connectivity depend on nothing else), so a
  // pass without moves proves a local minimum. Voxels that stay or become boundary go to the
  // next queue. Three phases: slabs in parallel, the voxels they deferred by shifted slabs in
  // parallel, and the rest sequentially.
  std::swap(Current, Next);
  std::fill(Next.begin(), Next.end(), 0);
  long long moves = ParallelPhase(Current, false);
  const std::vector<std::uint64_t> deferred = Deferred;
  moves += ParallelPhase(deferred, true);
  MoveCount = ++Phase << 32;
  for (std::size_t w = 0; w < Deferred.size(); ++w)
  {
    moves += VisitWord(w, Deferred[w], -1, MoveCount);
  }
  (void)pass;
  return moves;
}

int CVDLevel::VisitWord(std::size_t w, std::uint64_t bits, int slab, std::uint64_t& counter)
{
  // The voxels of one word of a queue; the bits they keep in Next and Deferred are gathered and
  // set with one atomic OR per word (another slab may set bits of the same word: OR commutes).
  std::uint64_t next = 0;
  std::uint64_t deferred = 0;
  int moves = 0;
  for (; bits != 0; bits &= bits - 1)
  {
    const int bit = __builtin_ctzll(bits);
    const int result = Visit(w * 64 + static_cast<std::size_t>(bit), slab, counter);
    moves += result & VisitMoved;
    next |= static_cast<std::uint64_t>((result & VisitQueued) != 0) << bit;
    deferred |= static_cast<std::uint64_t>((result & VisitDeferred) != 0) << bit;
  }
  if (next)
  {
    __atomic_fetch_or(&Next[w], next, __ATOMIC_RELAXED);
  }
  if (deferred)
  {
    __atomic_fetch_or(&Deferred[w], deferred, __ATOMIC_RELAXED);
  }
  return moves;
}

int CVDLevel::Visit(std::size_t p, int slab, std::uint64_t& counter)
{
  // One queued voxel; slab >= 0: only the clusters of that slab (the others defer p).
  const std::int32_t ci = IdOf(p);
  if (ci < 0)
  {
    return 0;
  }
  if (slab >= 0 && Owner[ci] != slab)
  {
    return VisitDeferred;
  }
  std::size_t nb[6];
  int k = 6;
  if (!(Flags[p] & Border)) // the common case: the 6 neighbours without Neighbours()' branches
  {
    nb[0] = p - 1;
    nb[1] = p + 1;
    nb[2] = p - static_cast<std::size_t>(Stride[1]);
    nb[3] = p + static_cast<std::size_t>(Stride[1]);
    nb[4] = p - static_cast<std::size_t>(Stride[2]);
    nb[5] = p + static_cast<std::size_t>(Stride[2]);
  }
  else
  {
    k = Neighbours(p, nb);
  }
  // First the mask of the neighbours in other clusters, without branches (which ones are is
  // unpredictable), then the slab and change time of those only.
  std::int32_t ids[6];
  unsigned others = 0;
  for (int t = 0; t < k; ++t)
  {
    ids[t] = IdOf(nb[t]);
    others |= static_cast<unsigned>(ids[t] >= 0 && ids[t] != ci) << t;
  }
  if (others == 0)
  {
    return 0;
  }
  bool foreign = false;
  std::uint64_t changed = Changed[ci];
  for (; others != 0; others &= others - 1)
  {
    const std::int32_t cq = ids[__builtin_ctz(others)];
    if (slab >= 0 && Owner[cq] != slab)
    {
      foreign = true;
    }
    else
    {
      changed = std::max(changed, Changed[cq]);
    }
  }
  if (changed > LastEvaluation[p])
  {
    if (TryMoves(p, slab, counter))
    {
      return VisitMoved | (foreign ? VisitDeferred : 0);
    }
    if (!foreign)
    {
      LastEvaluation[p] = counter; // fully evaluated now (a deferred voxel is not yet)
    }
  }
  return foreign ? VisitDeferred : VisitQueued;
}

int CVDLevel::NeighbourhoodLabels(std::size_t p, const int ijk[3], std::int32_t labels[7]) const
{
  const auto& geo = LevelGrid.Geometry;
  labels[0] = LevelGrid.Material[p];
  int n = 1;
  for (int a = 0; a < 3; ++a)
  {
    for (int d = -1; d <= 1; d += 2)
    {
      const int c = ijk[a] + d;
      const std::int32_t l =
        c < 0 || c >= geo.Dims[a] ? ImageSide(a, d) : LevelGrid.Material[p + d * Stride[a]];
      int at = n;
      while (at > 0 && labels[at - 1] > l) // insertion into the sorted distinct list
      {
        --at;
      }
      if (at > 0 && labels[at - 1] == l)
      {
        continue;
      }
      for (int b = n; b > at; --b)
      {
        labels[b] = labels[b - 1];
      }
      labels[at] = l;
      ++n;
    }
  }
  return n;
}

Element CVDLevel::MakeElement(std::size_t p, const int ijk[3]) const
{
  Element e;
  for (int a = 0; a < 3; ++a)
  {
    e.g[a] = ijk[a] * LevelSpacing[a] + GridShift[a];
  }
  e.m = Density ? std::max(Density[p], DensityFloor) * VoxelVolume : VoxelVolume; // Mass(p)
  e.q = e.m * Dot(e.g, e.g);
  e.cls = VoxelClass[p];
  if (e.cls >= 2)
  {
    AddBoundaryTerms(p, ijk, e);
  }
  return e;
}

void CVDLevel::AddBoundaryTerms(std::size_t p, const int ijk[3], Element& e) const
{
  // Out of line, so that MakeElement stays small for the interior voxels of TryMoves.
  const auto& geo = LevelGrid.Geometry;
  // beta_p: the mean of the centres of the faces that lie on dO (Documentation/Algorithm.md section
  // 3).
  const std::int32_t own = LevelGrid.Material[p];
  Vec3 sum{ 0, 0, 0 };
  int faces = 0;
  for (int a = 0; a < 3; ++a)
  {
    for (int d = -1; d <= 1; d += 2)
    {
      const int c = ijk[a] + d;
      if (c < 0 || c >= geo.Dims[a] || LevelGrid.Material[p + d * Stride[a]] != own)
      {
        sum[a] += 0.5 * d * LevelSpacing[a];
        ++faces;
      }
    }
  }
  for (int b = 0; b < 3; ++b)
  {
    e.beta[b] = e.g[b] + sum[b] / faces;
  }
  // The label set's key: the sorted labels hashed (FNV-1a over 32-bit words); never 0.
  std::int32_t labels[7];
  const int n = NeighbourhoodLabels(p, ijk, labels);
  std::uint64_t key = 1469598103934665603ull;
  for (int t = 0; t < n; ++t)
  {
    key = (key ^ static_cast<std::uint32_t>(labels[t])) * 1099511628211ull;
  }
  e.key = key | 1;
}

bool CVDLevel::TryMoves(std::size_t p, int slab, std::uint64_t& counter)
{
  // For each graph edge (p, q) across clusters: the lowest of {as is, p -> C_j, q -> C_i}.
  const std::int32_t ci = IdOf(p);
  int ijk[3];
  IJK(p, ijk);
  const Element ep = MakeElement(p, ijk);
  const double inf = std::numeric_limits<double>::infinity();
  const double eiWithoutP = Clusters[ci].Size > 1 ? Delta(Clusters[ci], ep, -1) : inf;
  std::int32_t seen[6];
  double ejWithP[6];
  int distinct = 0;
  for (int a = 0; a < 3; ++a)
  {
    for (int d = -1; d <= 1; d += 2)
    {
      int qijk[3] = { ijk[0], ijk[1], ijk[2] };
      qijk[a] += d;
      if (qijk[a] < 0 || qijk[a] >= LevelGrid.Geometry.Dims[a])
      {
        continue;
      }
      const std::size_t q = p + d * Stride[a];
      const std::int32_t cj = IdOf(q);
      if (cj < 0 || cj == ci || (slab >= 0 && Owner[cj] != slab))
      {
        continue;
      }
      const ClusterSums& Ci = Clusters[ci];
      const ClusterSums& Cj = Clusters[cj];
      int slot = 0;
      while (slot < distinct && seen[slot] != cj)
      {
        ++slot;
      }
      if (slot == distinct) // E(C_j + p) once per neighbouring cluster
      {
        seen[distinct] = cj;
        ejWithP[distinct++] = Delta(Cj, ep, 1);
      }
      const double base = Ci.E + Cj.E;
      const double tolerance = 1e-11 * std::abs(base); // no cycling on rounding noise
      const double movePToJ = eiWithoutP + ejWithP[slot];
      const Element eq = MakeElement(q, qijk);
      const double moveQToI = Cj.Size > 1 ? Delta(Cj, eq, -1) + Delta(Ci, eq, 1) : inf;
      const bool pFirst = movePToJ <= moveQToI;
      for (int option = 0; option < 2; ++option)
      {
        const bool moveP = (option == 0) == pFirst;
        const double delta = moveP ? movePToJ : moveQToI;
        if (delta < -tolerance && CanRemove(moveP ? p : q))
        {
          if (moveP)
          {
            Move(p, ep, cj, ++counter);
          }
          else
          {
            Move(q, eq, ci, ++counter);
          }
          return true;
        }
      }
    }
  }
  return false;
}

void CVDLevel::Move(std::size_t p, const Element& e, std::int32_t to, std::uint64_t stamp)
{
  const std::int32_t from = IdOf(p);
  Clusters[from].Add(e, -1);
  Clusters[to].Add(e, 1);
  Refresh(Clusters[from]);
  Refresh(Clusters[to]);
  SetId(p, to);
  Changed[from] = stamp;
  Changed[to] = stamp;
  EnqueueAround(p);
}

bool CVDLevel::CanRemove(std::size_t p)
{
  // Removing p keeps C_i 6-connected iff p's 6-neighbours in C_i stay connected without p.
  const std::int32_t c = IdOf(p);
  if (Clusters[c].Size <= 1)
  {
    return false; // a move never empties a cluster
  }
  std::size_t nb[6];
  const int k = Neighbours(p, nb);
  std::size_t targets[6];
  int n = 0;
  for (int t = 0; t < k; ++t)
  {
    if (IdOf(nb[t]) == c)
    {
      targets[n++] = nb[t];
    }
  }
  if (n <= 1)
  {
    return n == 1;
  }
  return BlockConnected(p, c) || LocallyConnected(p, c, 2) || GloballyConnected(p, c, targets, n);
}

bool CVDLevel::BlockConnected(std::size_t p, std::int32_t c) const
{
  // The radius-1 test with bit masks: bit x + 3y + 9z of the 3x3x3 block around p, flooded
  // along the 6 directions (masks stop the x and y shifts from wrapping).
  std::uint32_t in = 0;
  if (Flags[p] & Border)
  {
    return LocallyConnected(p, c, 1);
  }
  for (int z = 0, bit = 0; z < 3; ++z)
  {
    for (int y = 0; y < 3; ++y)
    {
      const std::size_t row = p + (y - 1) * Stride[1] + (z - 1) * Stride[2] - 1;
      for (int x = 0; x < 3; ++x, ++bit)
      {
        in |= static_cast<std::uint32_t>(IdOf(row + x) == c) << bit;
      }
    }
  }
  in &= ~(1u << 13);
  constexpr std::uint32_t notX0 = 0x6DB6DB6u; // x != 0
  constexpr std::uint32_t notX2 = 0x36DB6DBu; // x != 2
  constexpr std::uint32_t notY0 = 0x7E3F1F8u; // y != 0
  constexpr std::uint32_t notY2 = 0x0FC7E3Fu; // y != 2
  constexpr std::uint32_t faces =
    (1u << 4) | (1u << 10) | (1u << 12) | (1u << 14) | (1u << 16) | (1u << 22);
  const std::uint32_t targets = in & faces;
  std::uint32_t reached = targets & (~targets + 1); // the lowest face neighbour
  for (;;)
  {
    const std::uint32_t grown = reached | ((reached & notX2) << 1) | ((reached & notX0) >> 1) |
                                ((reached & notY2) << 3) | ((reached & notY0) >> 3) |
                                (reached << 9) | (reached >> 9);
    const std::uint32_t next = grown & in;
    if (next == reached)
    {
      return (reached & targets) == targets;
    }
    reached = next;
  }
}

bool CVDLevel::LocallyConnected(std::size_t p, std::int32_t c, int radius) const
{
  // Sufficient test in the block of the given radius around p: a path through p enters and
  // leaves by two 6-neighbours, which a path inside the block can then replace.
  const auto& dims = LevelGrid.Geometry.Dims;
  const int w = 2 * radius + 1;
  int ijk[3];
  IJK(p, ijk);
  bool in[125];
  for (int z = 0; z < w; ++z)
    for (int y = 0; y < w; ++y)
      for (int x = 0; x < w; ++x)
      {
        const int i = ijk[0] + x - radius, j = ijk[1] + y - radius, k = ijk[2] + z - radius;
        const bool inside = i >= 0 && j >= 0 && k >= 0 && i < dims[0] && j < dims[1] && k < dims[2];
        in[(z * w + y) * w + x] =
          inside && IdOf(p + (x - radius) * Stride[0] + (y - radius) * Stride[1] +
                         (z - radius) * Stride[2]) == c;
      }
  const int centre = (radius * w + radius) * w + radius;
  in[centre] = false;
  const int step[3] = { 1, w, w * w };
  int faceCells[6];
  for (int a = 0; a < 3; ++a)
  {
    faceCells[2 * a] = centre - step[a];
    faceCells[2 * a + 1] = centre + step[a];
  }
  int stack[125];
  int top = 0;
  int wanted = 0;
  for (int f : faceCells)
  {
    wanted += in[f];
    if (in[f] && top == 0)
    {
      stack[top++] = f;
      in[f] = false;
    }
  }
  bool reached[125] = {};
  while (top > 0)
  {
    const int cell = stack[--top];
    reached[cell] = true;
    const int xyz[3] = { cell % w, (cell / w) % w, cell / (w * w) };
    for (int a = 0; a < 3; ++a)
    {
      for (int d = -1; d <= 1; d += 2)
      {
        const int v = xyz[a] + d;
        const int other = cell + d * step[a];
        if (v >= 0 && v < w && in[other])
        {
          in[other] = false;
          stack[top++] = other;
        }
      }
    }
  }
  int found = 0;
  for (int f : faceCells)
  {
    found += reached[f];
  }
  return found == wanted;
}

bool CVDLevel::GloballyConnected(std::size_t p, std::int32_t c, const std::size_t* targets, int n)
{
  std::vector<std::size_t> visited{ p, targets[0] };
  Flags[p] |= Visited;
  Flags[targets[0]] |= Visited;
  int found = 1;
  for (std::size_t head = 1; head < visited.size() && found < n && visited.size() < BfsLimit;
       ++head)
  {
    std::size_t nb[6];
    const int k = Neighbours(visited[head], nb);
    for (int t = 0; t < k; ++t)
    {
      const std::size_t v = nb[t];
      if (IdOf(v) == c && !(Flags[v] & Visited))
      {
        Flags[v] |= Visited;
        visited.push_back(v);
        found += static_cast<int>(std::count(targets, targets + n, v));
      }
    }
  }
  for (std::size_t v : visited)
  {
    Flags[v] &= static_cast<std::uint8_t>(~Visited);
  }
  return found == n;
}
} // namespace cvd
} // namespace voxeltet
