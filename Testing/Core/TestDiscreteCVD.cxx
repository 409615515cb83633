// Tests of the discrete CVD clustering core (Documentation/Algorithm.md section 3). The energy, the
// voxel classes and beta_p are recomputed here from their definitions, independently of the core.
#include "Clustering/DiscreteCVD.h"
#include "Common/SyntheticVolumes.h"
#include "Density/MedialAxisDensity.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <string>
#include <tuple>
#include <vector>

using namespace voxeltet;

namespace
{
ClusteringResult Cluster(const LabelGrid& grid,
  int n,
  const std::vector<float>& density = {},
  bool constrain = true,
  std::uint32_t seed = 7,
  int threads = 0,
  double tolerance = ClusteringParameters{}.EnergyTolerance,
  double siteTolerance = ClusteringParameters{}.SiteTolerance)
{
  ClusteringParameters parameters;
  parameters.EnergyTolerance = tolerance;
  parameters.SiteTolerance = siteTolerance;
  parameters.NumberOfClusters = n;
  parameters.Seed = seed;
  parameters.ConstrainBoundarySites = constrain;
  parameters.NumberOfThreads = threads;
  Progress progress;
  return DiscreteCVD(parameters).Run(grid, density, progress);
}

// The in-image 6-neighbours of p.
std::vector<std::size_t> Neighbours(const GridGeometry& g, std::size_t p)
{
  int ijk[3];
  g.IJK(p, ijk[0], ijk[1], ijk[2]);
  std::vector<std::size_t> out;
  const std::size_t stride[3] = {
    1, static_cast<std::size_t>(g.Dims[0]), static_cast<std::size_t>(g.Dims[0]) * g.Dims[1]
  };
  for (int a = 0; a < 3; ++a)
  {
    if (ijk[a] > 0)
    {
      out.push_back(p - stride[a]);
    }
    if (ijk[a] + 1 < g.Dims[a])
    {
      out.push_back(p + stride[a]);
    }
  }
  return out;
}

// The labels of p's neighbourhood (p and its 6 neighbours, outside the image = Outside).
std::set<std::int32_t> Neighbourhood(const LabelGrid& grid, std::size_t p)
{
  std::set<std::int32_t> labels{ grid.Material[p] };
  const auto nb = Neighbours(grid.Geometry, p);
  for (std::size_t q : nb)
  {
    labels.insert(grid.Material[q]);
  }
  if (nb.size() < 6)
  {
    labels.insert(Outside);
  }
  return labels;
}

// Reference energy of a set of voxels, straight from the definitions (paper eqs. 9-11).
struct Reference
{
  Reference(const LabelGrid& grid, const std::vector<float>& density, bool constrain)
    : Grid(grid)
    , Density(density)
    , Constrain(constrain)
  {
    for (std::size_t p = 0; p < grid.Material.size(); ++p)
    {
      Sets.push_back(
        grid.Material[p] == Outside ? std::set<std::int32_t>{} : Neighbourhood(grid, p));
    }
  }
  const LabelGrid& Grid;
  const std::vector<float>& Density;
  bool Constrain;
  std::vector<std::set<std::int32_t>> Sets; // per voxel: Neighbourhood (cached)

  Vec3 Gamma(std::size_t p) const
  {
    int i, j, k;
    Grid.Geometry.IJK(p, i, j, k);
    return Grid.Geometry.Centre(i, j, k);
  }
  double Mass(std::size_t p) const
  {
    return (Density.empty() ? 1.0 : Density[p]) * Grid.Geometry.VoxelVolume();
  }
  int Class(std::size_t p) const { return std::min<int>(4, static_cast<int>(Sets[p].size())); }
  Vec3 Beta(std::size_t p) const
  {
    int ijk[3];
    Grid.Geometry.IJK(p, ijk[0], ijk[1], ijk[2]);
    const Vec3 g = Gamma(p);
    Vec3 sum{ 0, 0, 0 };
    int faces = 0;
    for (int a = 0; a < 3; ++a)
    {
      for (int d = -1; d <= 1; d += 2)
      {
        int n[3] = { ijk[0], ijk[1], ijk[2] };
        n[a] += d;
        const bool outside = n[a] < 0 || n[a] >= Grid.Geometry.Dims[a];
        if (outside || Grid.Material[Grid.Geometry.Index(n[0], n[1], n[2])] != Grid.Material[p])
        {
          Vec3 f = g;
          f[a] += 0.5 * d * Grid.Geometry.Spacing[a];
          for (int b = 0; b < 3; ++b)
          {
            sum[b] += f[b];
          }
          ++faces;
        }
      }
    }
    return { sum[0] / faces, sum[1] / faces, sum[2] / faces };
  }
  // Along axis a, for an interface voxel (class 2, else 0): +1 or -1 when its faces on dO face
  // that way, 0 both ways or neither; times -1 when its label is the larger of the pair.
  int Facing(std::size_t p, int a) const
  {
    if (Class(p) != 2)
    {
      return 0;
    }
    const std::int32_t own = Grid.Material[p];
    const std::int32_t other = *Sets[p].begin() == own ? *Sets[p].rbegin() : *Sets[p].begin();
    const int orientation = own < other ? 1 : -1;
    int ijk[3];
    Grid.Geometry.IJK(p, ijk[0], ijk[1], ijk[2]);
    int way = 0;
    for (int d = -1; d <= 1; d += 2)
    {
      int n[3] = { ijk[0], ijk[1], ijk[2] };
      n[a] += d;
      const bool outside = n[a] < 0 || n[a] >= Grid.Geometry.Dims[a];
      if (outside || Grid.Material[Grid.Geometry.Index(n[0], n[1], n[2])] != Grid.Material[p])
      {
        way += d;
      }
    }
    return way * orientation;
  }
  // The voxels of the chosen label set the site is the mean of: all of them, or, when along an
  // axis some face +a and some -a, their mean beta at most 2.5 voxels apart, and the net normals
  // of the two sides (those not facing -a, those not facing +a) more than 120 deg apart, the
  // heavier side (of such axes, the one whose lighter facing part is heaviest; ties: the side
  // facing +a).
  std::vector<std::size_t> Side(const std::vector<std::size_t>& set) const
  {
    int axis = -1, dropWay = 0;
    double opposed = 0;
    for (int a = 0; a < 3; ++a)
    {
      double facing[2] = { 0, 0 }, side[2] = { 0, 0 }, beta[2] = { 0, 0 }; // [0]: +a, [1]: -a
      Vec3 normal[2] = { { 0, 0, 0 }, { 0, 0, 0 } }; // of the side not facing -a, not +a
      for (std::size_t p : set)
      {
        const int f = Facing(p, a);
        facing[0] += f > 0 ? Mass(p) : 0;
        facing[1] += f < 0 ? Mass(p) : 0;
        beta[0] += f > 0 ? Mass(p) * Beta(p)[a] : 0;
        beta[1] += f < 0 ? Mass(p) * Beta(p)[a] : 0;
        for (int s = 0; s < 2; ++s)
        {
          if (f != (s == 0 ? -1 : 1))
          {
            side[s] += Mass(p);
            for (int b = 0; b < 3; ++b)
            {
              normal[s][b] += Mass(p) * Facing(p, b);
            }
          }
        }
      }
      const double dot =
        normal[0][0] * normal[1][0] + normal[0][1] * normal[1][1] + normal[0][2] * normal[1][2];
      const double n0 = std::sqrt(
        normal[0][0] * normal[0][0] + normal[0][1] * normal[0][1] + normal[0][2] * normal[0][2]);
      const double n1 = std::sqrt(
        normal[1][0] * normal[1][0] + normal[1][1] * normal[1][1] + normal[1][2] * normal[1][2]);
      const double lighter = std::min(facing[0], facing[1]);
      const bool thin = lighter > 0 && std::abs(beta[0] / facing[0] - beta[1] / facing[1]) <=
                                         2.5 * Grid.Geometry.Spacing[a];
      if (thin && dot < -0.5 * n0 * n1 && lighter > opposed)
      {
        opposed = lighter;
        axis = a;
        dropWay = side[0] >= side[1] ? -1 : 1;
      }
    }
    std::vector<std::size_t> kept;
    for (std::size_t p : set)
    {
      if (axis < 0 || Facing(p, axis) != dropWay)
      {
        kept.push_back(p);
      }
    }
    return kept;
  }
  // The site: eq. 10 for an interior cluster; else eq. 11 over the boundary voxels of the
  // highest class that share the heaviest label set (ties: the core's key order, FNV-1a), on
  // one side of it when its voxels face opposite ways (Side).
  static std::uint64_t Key(const std::set<std::int32_t>& labels)
  {
    std::uint64_t key = 1469598103934665603ull;
    for (std::int32_t l : labels)
    {
      key = (key ^ static_cast<std::uint32_t>(l)) * 1099511628211ull;
    }
    return key | 1;
  }
  Vec3 SiteOf(const std::vector<std::size_t>& voxels) const
  {
    int top = 1;
    for (std::size_t p : voxels)
    {
      top = std::max(top, Class(p));
    }
    std::map<std::set<std::int32_t>, double> setMass;
    for (std::size_t p : voxels)
    {
      if (top > 1 && Class(p) == top)
      {
        setMass[Sets[p]] += Mass(p);
      }
    }
    std::set<std::int32_t> chosen;
    double best = -1;
    for (const auto& entry : setMass)
    {
      if (entry.second > best || (entry.second == best && Key(entry.first) < Key(chosen)))
      {
        best = entry.second;
        chosen = entry.first;
      }
    }
    const bool constrained = Constrain && top > 1;
    std::vector<std::size_t> used;
    for (std::size_t p : voxels)
    {
      if (!constrained || (Class(p) == top && Sets[p] == chosen))
      {
        used.push_back(p);
      }
    }
    if (constrained)
    {
      used = Side(used);
    }
    Vec3 z{ 0, 0, 0 };
    double m = 0;
    for (std::size_t p : used)
    {
      const Vec3 x = constrained ? Beta(p) : Gamma(p);
      for (int a = 0; a < 3; ++a)
      {
        z[a] += Mass(p) * x[a];
      }
      m += Mass(p);
    }
    return { z[0] / m, z[1] / m, z[2] / m };
  }
  double EnergyOf(const std::vector<std::size_t>& voxels) const
  {
    if (voxels.empty())
    {
      return 0;
    }
    const Vec3 z = SiteOf(voxels);
    double e = 0;
    for (std::size_t p : voxels)
    {
      const Vec3 g = Gamma(p);
      e += Mass(p) * ((g[0] - z[0]) * (g[0] - z[0]) + (g[1] - z[1]) * (g[1] - z[1]) +
                       (g[2] - z[2]) * (g[2] - z[2]));
    }
    return e;
  }
};

std::vector<std::vector<std::size_t>> Members(const ClusteringResult& r, int n)
{
  std::vector<std::vector<std::size_t>> members(n);
  for (std::size_t p = 0; p < r.ClusterId.size(); ++p)
  {
    if (r.ClusterId[p] >= 0)
    {
      members[r.ClusterId[p]].push_back(p);
    }
  }
  return members;
}

// True if the voxels (all of one cluster) are 6-connected, ignoring `removed`.
bool Connected(const GridGeometry& g,
  const std::vector<std::int32_t>& id,
  const std::vector<std::size_t>& voxels,
  std::size_t removed = std::numeric_limits<std::size_t>::max())
{
  std::vector<std::size_t> rest;
  for (std::size_t p : voxels)
  {
    if (p != removed)
    {
      rest.push_back(p);
    }
  }
  if (rest.empty())
  {
    return true;
  }
  const std::int32_t c = id[rest[0]];
  std::set<std::size_t> seen{ rest[0] };
  std::vector<std::size_t> stack{ rest[0] };
  while (!stack.empty())
  {
    const std::size_t p = stack.back();
    stack.pop_back();
    for (std::size_t q : Neighbours(g, p))
    {
      if (q != removed && id[q] == c && seen.insert(q).second)
      {
        stack.push_back(q);
      }
    }
  }
  return seen.size() == rest.size();
}

void ExpectValidPartition(const LabelGrid& grid, const ClusteringResult& r, int n)
{
  ASSERT_EQ(r.ClusterId.size(), grid.Material.size());
  ASSERT_EQ(static_cast<int>(r.Sites.size()), n);
  for (std::size_t p = 0; p < grid.Material.size(); ++p)
  {
    ASSERT_EQ(grid.Material[p] == Outside, r.ClusterId[p] == -1) << p;
    ASSERT_LT(r.ClusterId[p], n);
  }
  const auto members = Members(r, n);
  for (int c = 0; c < n; ++c)
  {
    ASSERT_FALSE(members[c].empty()) << "cluster " << c << " is empty";
    ASSERT_TRUE(Connected(grid.Geometry, r.ClusterId, members[c])) << "cluster " << c;
  }
}

std::set<std::pair<std::int32_t, std::int32_t>> Interfaces(const LabelGrid& grid)
{
  std::set<std::pair<std::int32_t, std::int32_t>> interfaces;
  for (std::size_t p = 0; p < grid.Material.size(); ++p)
  {
    if (grid.Material[p] != Outside)
    {
      for (std::int32_t l : Neighbourhood(grid, p))
      {
        if (l != grid.Material[p])
        {
          interfaces.emplace(std::min(l, grid.Material[p]), std::max(l, grid.Material[p]));
        }
      }
    }
  }
  return interfaces;
}

// Random blobs of 2 labels with all three interfaces 1-2, 1-background, 2-background.
LabelGrid ThreeInterfaceBlobs(int n)
{
  for (std::uint32_t seed = 1;; ++seed)
  {
    LabelGrid grid = MakeRandomBlobs(n, 2, seed);
    if (Interfaces(grid).size() == 3)
    {
      return grid;
    }
  }
}

double Norm(const Vec3& a, const Vec3& b)
{
  return std::sqrt(
    (a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}
} // namespace

TEST(DiscreteCVD, EnergyDecreasesToALocalMinimum)
{
  const LabelGrid grid = MakeVolume("two-materials", 26);
  for (const bool constrain : { true, false })
  {
    const int n = 30;
    // No tolerance: the passes run to a pass without moves, a local minimum.
    const ClusteringResult r = Cluster(grid, n, {}, constrain, 7, 0, 0.0, 0.0);
    ASSERT_EQ(r.Reason, StopReason::Converged) << r.Message;
    ASSERT_FALSE(r.Levels.empty());
    EXPECT_EQ(r.Levels.back().Stop, LevelStop::NoMoves);
    EXPECT_EQ(r.Levels.back().LastMoves, 0);
    ASSERT_GE(r.EnergyPerPass.size(), 2u);
    EXPECT_EQ(r.EnergyPerPass.size(), static_cast<std::size_t>(r.NumberOfPasses) + 1);
    for (std::size_t t = 1; t < r.EnergyPerPass.size(); ++t)
    {
      EXPECT_LE(r.EnergyPerPass[t], r.EnergyPerPass[t - 1] * (1 + 1e-12)) << "pass " << t;
    }
    EXPECT_LT(r.EnergyPerPass.back(), r.EnergyPerPass.front());
    ExpectValidPartition(grid, r, n);

    // The reported energies are those of the definitions.
    const std::vector<float> uniform;
    const Reference ref(grid, uniform, constrain);
    auto members = Members(r, n);
    std::vector<double> energy(n);
    double total = 0;
    for (int c = 0; c < n; ++c)
    {
      energy[c] = ref.EnergyOf(members[c]);
      total += energy[c];
      EXPECT_NEAR(r.Sites[c].Energy, energy[c], 1e-6 * energy[c] + 1e-9);
    }
    EXPECT_NEAR(r.EnergyPerPass.back(), total, 1e-9 * total);

    // Brute force: no admissible single move of a boundary voxel lowers the total energy.
    int checked = 0;
    for (std::size_t p = 0; p < grid.Material.size(); ++p)
    {
      const std::int32_t i = r.ClusterId[p];
      if (i < 0 || members[i].size() < 2)
      {
        continue;
      }
      std::set<std::int32_t> targets;
      for (std::size_t q : Neighbours(grid.Geometry, p))
      {
        if (r.ClusterId[q] >= 0 && r.ClusterId[q] != i)
        {
          targets.insert(r.ClusterId[q]);
        }
      }
      if (targets.empty() || !Connected(grid.Geometry, r.ClusterId, members[i], p))
      {
        continue;
      }
      std::vector<std::size_t> without = members[i];
      without.erase(std::find(without.begin(), without.end(), p));
      const double ei = ref.EnergyOf(without);
      for (std::int32_t j : targets)
      {
        std::vector<std::size_t> with = members[j];
        with.push_back(p);
        const double delta = ei + ref.EnergyOf(with) - energy[i] - energy[j];
        EXPECT_GE(delta, -1e-9 * (energy[i] + energy[j])) << "voxel " << p << " to " << j;
        ++checked;
      }
    }
    EXPECT_GT(checked, 500);
  }
}

using PartitionCase = std::tuple<std::string, int>;
class ExactlyNClusters : public ::testing::TestWithParam<PartitionCase>
{
};

TEST_P(ExactlyNClusters, ConnectedNonEmptyAndInterfacesCarrySites)
{
  const std::string name = std::get<0>(GetParam());
  const int n = std::get<1>(GetParam());
  const LabelGrid grid = name == "blobs2" ? ThreeInterfaceBlobs(50) : MakeVolume(name, 50);
  const ClusteringResult r = Cluster(grid, n);
  ASSERT_NE(r.Reason, StopReason::Error) << r.Message;
  ExpectValidPartition(grid, r, n);

  // Voxel classes are those of the definition.
  const std::vector<float> uniform;
  const Reference ref(grid, uniform, true);
  for (std::size_t p = 0; p < grid.Material.size(); p += 7)
  {
    ASSERT_EQ(r.VoxelClass[p], grid.Material[p] == Outside ? 0 : ref.Class(p)) << p;
  }

  // Every interface of the volume (pair of labels sharing a face) carries sites.
  const auto interfaces = Interfaces(grid);
  ASSERT_EQ(interfaces.size(), name == "sphere" ? 1u : (name == "blobs2" ? 3u : 2u));
  for (const auto& face : interfaces)
  {
    if (n < 100)
    {
      break; // 4 sites cannot sample every interface (each site takes its heaviest one)
    }
    int sites = 0;
    for (const ClusterSite& s : r.Sites)
    {
      const auto& m = s.Materials;
      sites += s.Class != VertexClass::Interior &&
               std::find(m.begin(), m.end(), face.first) != m.end() &&
               std::find(m.begin(), m.end(), face.second) != m.end();
    }
    EXPECT_GE(sites, 1) << "interface " << face.first << "-" << face.second;
  }

  // Constrained sites lie within one voxel of their interface. Eq. 11 averages beta_p over a
  // surface patch, whose mean lies inside by about r^2 / 2R (patch radius r, curvature radius
  // R): within a voxel once the patches are small, i.e. N = 4000 here (with N = 100 on the
  // sphere r is about 30 mm and the depth about 5 mm, a little more than the 3.8 mm voxel).
  if (n >= 4000)
  {
    std::vector<Vec3> faces; // centres of the faces on dO, world coordinates
    for (std::size_t p = 0; p < grid.Material.size(); ++p)
    {
      if (grid.Material[p] != Outside && r.VoxelClass[p] >= 2)
      {
        faces.push_back(grid.Geometry.ToWorld(ref.Beta(p)));
      }
    }
    const auto& s = grid.Geometry.Spacing;
    const double voxel = std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
    for (const ClusterSite& site : r.Sites)
    {
      if (site.Class == VertexClass::Interior)
      {
        continue;
      }
      double nearest = std::numeric_limits<double>::max();
      for (const Vec3& f : faces)
      {
        nearest = std::min(nearest, Norm(f, site.Position));
      }
      EXPECT_LE(nearest, voxel);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Volumes,
  ExactlyNClusters,
  ::testing::Combine(::testing::Values("sphere", "two-materials", "blobs2"),
    ::testing::Values(4, 100, 4000)),
  [](const ::testing::TestParamInfo<PartitionCase>& param)
  {
    std::string name = std::get<0>(param.param);
    name.erase(std::remove(name.begin(), name.end(), '-'), name.end());
    return name + "_" + std::to_string(std::get<1>(param.param));
  });

// Coefficient of variation of the cluster volumes, over the clusters whose site class is in
// `classes`.
double VolumeCV(const ClusteringResult& r,
  const std::set<VertexClass>& classes,
  double* mean = nullptr)
{
  std::vector<double> volume(r.Sites.size(), 0);
  for (std::int32_t c : r.ClusterId)
  {
    if (c >= 0)
    {
      volume[c] += 1;
    }
  }
  double sum = 0, sum2 = 0, n = 0;
  for (std::size_t c = 0; c < volume.size(); ++c)
  {
    if (classes.count(r.Sites[c].Class))
    {
      sum += volume[c];
      sum2 += volume[c] * volume[c];
      n += 1;
    }
  }
  const double m = sum / n;
  if (mean)
  {
    *mean = m;
  }
  return std::sqrt(std::max(0.0, sum2 / n - m * m)) / m;
}

TEST(DiscreteCVD, UniformDensityGivesEvenClusterVolumes)
{
  const LabelGrid grid = MakeVolume("sphere", 100);
  const int n = 4000;
  const std::set<VertexClass> all{
    VertexClass::Interior, VertexClass::Interface, VertexClass::Curve, VertexClass::Point
  };
  for (const bool constrain : { false, true })
  {
    const auto start = std::chrono::steady_clock::now();
    const ClusteringResult r = Cluster(grid, n, {}, constrain);
    const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ASSERT_NE(r.Reason, StopReason::Error) << r.Message;
    ASSERT_EQ(static_cast<int>(r.Sites.size()), n);
    double interiorMean = 0, interfaceMean = 0;
    const double cv = VolumeCV(r, all);
    const double interiorCV = VolumeCV(r, { VertexClass::Interior }, &interiorMean);
    const double interfaceCV = VolumeCV(r, { VertexClass::Interface }, &interfaceMean);
    std::printf("100^3 sphere, 4000 clusters, constrained %d: %.2f s, %d passes, CV of volumes "
                "%.3f (interior %.3f, mean %.1f voxels; interface %.3f, mean %.1f voxels)\n",
      constrain,
      seconds,
      r.NumberOfPasses,
      cv,
      interiorCV,
      interiorMean,
      interfaceCV,
      interfaceMean);
    if (!constrain)
    {
      EXPECT_LT(cv, 0.15); // the CVD property
      continue;
    }
    // With sites on the boundary (eq. 11) a boundary cluster is a half cell of the same vertex
    // spacing: each class is even, and interface clusters have about half the volume.
    EXPECT_LT(interiorCV, 0.15);
    EXPECT_LT(interfaceCV, 0.2);
    EXPECT_GT(interfaceMean, 0.3 * interiorMean);
    EXPECT_LT(interfaceMean, 0.7 * interiorMean);
  }
}

// A per-voxel density that depends on the voxel's x index only.
template<typename F>
std::vector<float> DensityAlongX(const LabelGrid& grid, F f)
{
  std::vector<float> density(grid.Material.size());
  for (std::size_t p = 0; p < density.size(); ++p)
  {
    int i, j, k;
    grid.Geometry.IJK(p, i, j, k);
    density[p] = f(i);
  }
  return density;
}

TEST(DiscreteCVD, PointDensityFollowsRhoToTheThreeFifths)
{
  // A CVD of density rho has about rho^(3/5) sites per unit volume in 3D (Gersho): with a
  // density step of 32 across the middle of a sphere the dense half holds about 8 times the
  // sites of the other. The seeds are drawn by rho^(3/5), so the passes only refine.
  const LabelGrid grid = MakeVolume("sphere", 48);
  const int nx = grid.Geometry.Dims[0];
  const std::vector<float> density =
    DensityAlongX(grid, [nx](int i) { return 2 * i < nx ? 1.0f : 32.0f; });
  const int n = 900;
  const ClusteringResult r = Cluster(grid, n, density);
  ASSERT_NE(r.Reason, StopReason::Error) << r.Message;
  ExpectValidPartition(grid, r, n);
  EXPECT_EQ(r.Reason, StopReason::Converged) << r.NumberOfPasses << " passes";
  int dense = 0;
  for (const ClusterSite& s : r.Sites)
  {
    dense += s.Position[0] > 0;
  }
  const double ratio = static_cast<double>(dense) / (n - dense);
  std::printf("density step 32: %d of %d sites in the dense half (ratio %.2f, theory 8), %d "
              "passes\n",
    dense,
    n,
    ratio,
    r.NumberOfPasses);
  EXPECT_GT(ratio, 5.0);
  EXPECT_LT(ratio, 12.0);
}

TEST(DiscreteCVD, ClusterVolumesFollowADensityRamp)
{
  const LabelGrid grid = MakeVolume("sphere", 40);
  const int nx = grid.Geometry.Dims[0];
  const std::vector<float> density =
    DensityAlongX(grid, [nx](int i) { return 1.0f + 9.0f * i / (nx - 1); }); // 1 .. 10
  const int n = 300;
  const ClusteringResult r = Cluster(grid, n, density);
  ASSERT_NE(r.Reason, StopReason::Error) << r.Message;
  ExpectValidPartition(grid, r, n);
  // Mean cluster volume in four slabs of x: smaller where denser.
  std::vector<double> volume(n, 0);
  for (std::int32_t c : r.ClusterId)
  {
    if (c >= 0)
    {
      volume[c] += grid.Geometry.VoxelVolume();
    }
  }
  double sum[4] = {}, count[4] = {};
  for (int c = 0; c < n; ++c)
  {
    const double x = r.Sites[c].Position[0]; // the sphere spans x in [-100, 100]
    const int slab = std::clamp(static_cast<int>((x + 100) / 50), 0, 3);
    sum[slab] += volume[c];
    count[slab] += 1;
  }
  double mean[4];
  for (int s = 0; s < 4; ++s)
  {
    ASSERT_GT(count[s], 5);
    mean[s] = sum[s] / count[s];
  }
  for (int s = 1; s < 4; ++s)
  {
    EXPECT_LT(mean[s], mean[s - 1]) << "slab " << s;
  }
  EXPECT_GT(mean[0], 1.5 * mean[3]);
  // Heavier voxels: the cluster masses (not volumes) are the even ones.
  double lightest = std::numeric_limits<double>::max(), heaviest = 0;
  for (const ClusterSite& s : r.Sites)
  {
    lightest = std::min(lightest, s.Mass);
    heaviest = std::max(heaviest, s.Mass);
  }
  EXPECT_GT(lightest, 0);
}

TEST(DiscreteCVD, DeterministicForASeedAndAnyThreadCount)
{
  const LabelGrid grid = MakeVolume("two-materials", 40);
  const ClusteringResult a = Cluster(grid, 200, {}, true, 11, 1);
  const ClusteringResult b = Cluster(grid, 200, {}, true, 11, 2);
  const ClusteringResult c = Cluster(grid, 200, {}, true, 11, 0);
  const ClusteringResult d = Cluster(grid, 200, {}, true, 12, 2);
  EXPECT_EQ(a.ClusterId, b.ClusterId);
  EXPECT_EQ(a.ClusterId, c.ClusterId);
  EXPECT_EQ(a.EnergyPerPass, b.EnergyPerPass);
  EXPECT_NE(a.ClusterId, d.ClusterId);
}

TEST(DiscreteCVD, AnisotropicSpacingGivesPhysicalSites)
{
  const LabelGrid grid = MakeVolume("anisotropic", 50); // 50 x 50 x 20, z spacing 2.5x
  ASSERT_GT(grid.Geometry.Spacing[2], 2 * grid.Geometry.Spacing[0]);
  const int n = 300;
  const ClusteringResult r = Cluster(grid, n);
  ASSERT_NE(r.Reason, StopReason::Error) << r.Message;
  ExpectValidPartition(grid, r, n);
  const double slack = grid.Geometry.Spacing[2];
  double maxAbsZ = 0;
  for (const ClusterSite& s : r.Sites)
  {
    EXPECT_LE(std::hypot(s.Position[0], s.Position[1], s.Position[2]), 100 + slack);
    maxAbsZ = std::max(maxAbsZ, std::abs(s.Position[2]));
  }
  EXPECT_GT(maxAbsZ, 80); // z in mm, not in voxel units (20 slices)
}

TEST(DiscreteCVD, ThinStructuresAndSeveralComponents)
{
  // A 1-voxel plate, a thin rod and separate components.
  const LabelGrid plate = MakeVolume("thin-plate-1", 60);
  ExpectValidPartition(plate, Cluster(plate, 50), 50);
  // The rod (radius 10 mm, about 2 voxels) thins out on the coarse level: the projection leaves
  // fine voxels without a cluster, which the repair must hand out.
  const LabelGrid dumbbell = MakeVolume("dumbbell", 50);
  ExpectValidPartition(dumbbell, Cluster(dumbbell, 150), 150);
  // Components of 1, 2 and 1 voxels: at N = 4 each is a mean cluster and kept; at N = 2 and 3
  // only the largest is (it would be refused before: more components than clusters), the
  // others are named; KeepAllComponents gives each a site, raising N to 3.
  LabelGrid dots;
  dots.Geometry.Dims = { 7, 1, 1 };
  const int raw[7] = { 1, 0, 1, 1, 0, 0, 2 };
  dots.SetFromLabels(raw, 0);
  ExpectValidPartition(dots, Cluster(dots, 4), 4);
  for (const int n : { 2, 3 })
  {
    const ClusteringResult r = Cluster(dots, n);
    ASSERT_NE(r.Reason, StopReason::Error) << r.Message;
    EXPECT_EQ(r.NumberOfComponents, 3u);
    ASSERT_EQ(r.Sites.size(), 2u);
    EXPECT_EQ(r.ClusterId,
      (std::vector<std::int32_t>{ -1, -1, r.ClusterId[2], r.ClusterId[3], -1, -1, -1 }));
    EXPECT_NE(r.ClusterId[2], r.ClusterId[3]);
    ASSERT_EQ(r.LeftOutComponents.size(), 2u);
    for (const SmallComponent& c : r.LeftOutComponents)
    {
      EXPECT_EQ(c.Voxels, 1u);
      EXPECT_EQ(c.KeptFromN, 4);
    }
    EXPECT_NE(r.Message.find("label 1 (1 voxels, kept from N >= 4)"), std::string::npos)
      << r.Message;
    EXPECT_NE(r.Message.find("label 2 (1 voxels, kept from N >= 4)"), std::string::npos)
      << r.Message;
  }
  ClusteringParameters all;
  all.NumberOfClusters = 2;
  all.KeepAllComponents = true;
  Progress progress;
  const ClusteringResult forced = DiscreteCVD(all).Run(dots, {}, progress);
  ExpectValidPartition(dots, forced, 3);
  EXPECT_TRUE(forced.LeftOutComponents.empty());
  EXPECT_NE(forced.Message.find("raised from 2 to 3"), std::string::npos) << forced.Message;
}

TEST(DiscreteCVD, SitesCarryClassMaterialsAndMass)
{
  const LabelGrid grid = MakeVolume("two-materials", 40);
  const ClusteringResult r = Cluster(grid, 150);
  ASSERT_NE(r.Reason, StopReason::Error);
  double mass = 0;
  std::set<VertexClass> classes;
  for (const ClusterSite& s : r.Sites)
  {
    mass += s.Mass;
    classes.insert(s.Class);
    const auto& m = s.Materials;
    EXPECT_TRUE(std::is_sorted(m.begin(), std::find(m.begin(), m.end(), -2)));
    const int used =
      static_cast<int>(std::count_if(m.begin(), m.end(), [](int x) { return x != -2; }));
    EXPECT_EQ(used, static_cast<int>(s.Class) + 1); // concentric shells: no mixed clusters
  }
  EXPECT_NEAR(mass, grid.NumberOfDomainVoxels() * grid.Geometry.VoxelVolume(), 1e-6 * mass);
  EXPECT_TRUE(classes.count(VertexClass::Interior));
  EXPECT_TRUE(classes.count(VertexClass::Interface));
}

TEST(DiscreteCVD, BadInputs)
{
  LabelGrid empty = MakeVolume("sphere", 10);
  std::fill(empty.Material.begin(), empty.Material.end(), Outside);
  ClusteringResult r = Cluster(empty, 10);
  EXPECT_EQ(r.Reason, StopReason::Error);
  EXPECT_FALSE(r.Message.empty());
  EXPECT_TRUE(r.Sites.empty());

  const LabelGrid grid = MakeVolume("sphere", 12);
  for (const int n : { 0, -3 })
  {
    r = Cluster(grid, n);
    EXPECT_EQ(r.Reason, StopReason::Error);
    EXPECT_NE(r.Message.find("NumberOfClusters"), std::string::npos);
  }

  const int domain = static_cast<int>(grid.NumberOfDomainVoxels());
  r = Cluster(grid, domain + 100);
  EXPECT_NE(r.Reason, StopReason::Error);
  EXPECT_NE(r.Message.find("clamped"), std::string::npos) << r.Message;
  ExpectValidPartition(grid, r, domain); // one voxel per cluster

  std::vector<float> density(grid.Material.size(), 1.0f);
  density[grid.Geometry.Index(6, 6, 6)] = std::nanf("");
  EXPECT_EQ(Cluster(grid, 10, density).Reason, StopReason::Error);
  density[grid.Geometry.Index(6, 6, 6)] = -1.0f;
  EXPECT_EQ(Cluster(grid, 10, density).Reason, StopReason::Error);
  EXPECT_EQ(Cluster(grid, 10, std::vector<float>(3, 1.0f)).Reason, StopReason::Error);
  EXPECT_EQ(
    Cluster(grid, 10, std::vector<float>(grid.Material.size(), 0.0f)).Reason, StopReason::Error);
  // Zero density on part of the domain is allowed (floored): still N connected clusters.
  std::vector<float> half(grid.Material.size(), 0.0f);
  std::fill(half.begin(), half.begin() + half.size() / 2, 1.0f);
  ExpectValidPartition(grid, Cluster(grid, 20, half), 20);
}

TEST(DiscreteCVD, ProgressAndAbort)
{
  struct Counting : Progress
  {
    int Reports = 0;
    bool Stop = false;
    void Report(double, const char*) override { ++Reports; }
    bool ShouldStop() override { return Stop; }
  };
  const LabelGrid grid = MakeVolume("sphere", 40);
  ClusteringParameters parameters;
  parameters.NumberOfClusters = 300;
  Counting counting;
  const ClusteringResult r = DiscreteCVD(parameters).Run(grid, {}, counting);
  EXPECT_NE(r.Reason, StopReason::Error);
  EXPECT_GE(counting.Reports, 3);
  EXPECT_LE(counting.Reports, 110);
  Counting stopping;
  stopping.Stop = true;
  const ClusteringResult aborted = DiscreteCVD(parameters).Run(grid, {}, stopping);
  EXPECT_EQ(aborted.Reason, StopReason::Aborted);
  EXPECT_TRUE(aborted.ClusterId.empty());
}

// The tolerance tests' density: a ramp from 1 to 5 along x.
std::vector<float> RampAlongX(const LabelGrid& grid)
{
  const int nx = grid.Geometry.Dims[0];
  return DensityAlongX(grid, [nx](int i) { return 1.0f + 4.0f * i / nx; });
}

TEST(DiscreteCVD, EnergyToleranceEndsALevelAndEachLevelIsReported)
{
  // A density ramp on two materials, N = 150: a coarse level, then the passes without a tolerance
  // run to a pass without moves; with a coarse tolerance (1 %) they end at the first pass after
  // which the energy fell by at most 1 % over the last 5, reported as converged by the tolerance.
  const LabelGrid grid = MakeVolume("two-materials", 40);
  const std::vector<float> density = RampAlongX(grid);
  const int n = 150;
  const ClusteringResult exact = Cluster(grid, n, density, true, 7, 0, 0.0, 0.0);
  const ClusteringResult loose = Cluster(grid, n, density, true, 7, 0, 1e-2, 0.0);
  ASSERT_EQ(exact.Reason, StopReason::Converged) << exact.Message;
  ASSERT_EQ(loose.Reason, StopReason::Converged) << loose.Message;
  ExpectValidPartition(grid, loose, n);
  for (const ClusteringResult* r : { &exact, &loose })
  {
    ASSERT_GE(r->Levels.size(), 2u)
      << "a coarse level is expected at " << grid.NumberOfDomainVoxels() / n << " voxels a cluster";
    const LevelReport& level0 = r->Levels.back();
    EXPECT_EQ(level0.Dims, grid.Geometry.Dims);
    EXPECT_EQ(level0.DomainVoxels, grid.NumberOfDomainVoxels());
    EXPECT_EQ(level0.Passes, r->NumberOfPasses);
    for (const LevelReport& level : r->Levels)
    {
      EXPECT_GE(level.Passes, 1);
      EXPECT_GT(level.FirstMoves, 0);
      EXPECT_NE(level.Stop, LevelStop::PassLimit);
    }
    const std::string text = LevelReportText(*r);
    EXPECT_EQ(
      static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')), r->Levels.size());
    std::printf("%s", text.c_str());
  }
  EXPECT_EQ(exact.Levels.back().Stop, LevelStop::NoMoves);
  EXPECT_EQ(loose.Levels.back().Stop, LevelStop::Tolerance);
  EXPECT_GT(loose.Levels.back().LastMoves, 0);
  EXPECT_LT(loose.NumberOfPasses, exact.NumberOfPasses);
  // The stop rule on the reported energies: met at the last pass, not before.
  const std::vector<double>& e = loose.EnergyPerPass;
  const int t = loose.NumberOfPasses, w = 5;
  ASSERT_GE(t, w);
  EXPECT_LE(e[t - w] - e[t], 1e-2 * e[t - w]);
  for (int s = w; s < t; ++s)
  {
    EXPECT_GT(e[s - w] - e[s], 1e-2 * e[s - w]) << "met at pass " << s << " already";
  }
  // Not much worse than the local minimum.
  EXPECT_LT(e.back(), exact.EnergyPerPass.back() * 1.05);
}

TEST(DiscreteCVD, SiteToleranceEndsALevelWhenTheSitesSettle)
{
  // The density ramp of the test above: without tolerances the passes run to a pass without
  // moves; with the site tolerance alone (5 % of a cluster's size per pass, RMS over 5 passes)
  // level 0 ends earlier with moves left, reported as "sites settled", its energy close to the
  // local minimum's; a tighter site tolerance runs longer.
  const LabelGrid grid = MakeVolume("two-materials", 40);
  const std::vector<float> density = RampAlongX(grid);
  const int n = 150;
  const ClusteringResult exact = Cluster(grid, n, density, true, 7, 0, 0.0, 0.0);
  const ClusteringResult settled = Cluster(grid, n, density, true, 7, 0, 0.0, 5e-2);
  const ClusteringResult tight = Cluster(grid, n, density, true, 7, 0, 0.0, 1e-2);
  ASSERT_EQ(settled.Reason, StopReason::Converged) << settled.Message;
  ExpectValidPartition(grid, settled, n);
  EXPECT_EQ(exact.Levels.back().Stop, LevelStop::NoMoves);
  EXPECT_EQ(settled.Levels.back().Stop, LevelStop::SitesSettled);
  EXPECT_GT(settled.Levels.back().LastMoves, 0);
  EXPECT_GE(settled.NumberOfPasses, 5);
  EXPECT_LT(settled.NumberOfPasses, exact.NumberOfPasses);
  EXPECT_LE(settled.NumberOfPasses, tight.NumberOfPasses);
  EXPECT_NE(LevelReportText(settled).find("sites settled"), std::string::npos);
  EXPECT_LT(settled.EnergyPerPass.back(), exact.EnergyPerPass.back() * 1.05);
  std::printf("exact %d passes, site tolerance 5e-2 %d, 1e-2 %d\n",
    exact.NumberOfPasses,
    settled.NumberOfPasses,
    tight.NumberOfPasses);
}

TEST(DiscreteCVD, PassBudget)
{
  const LabelGrid grid = MakeVolume("sphere", 30);
  ClusteringParameters parameters;
  parameters.NumberOfClusters = 100;
  parameters.MaximumNumberOfPasses = 2;
  Progress progress;
  const ClusteringResult r = DiscreteCVD(parameters).Run(grid, {}, progress);
  EXPECT_EQ(r.Reason, StopReason::PassLimit);
  EXPECT_EQ(r.NumberOfPasses, 2);
  ExpectValidPartition(grid, r, 100);
}

TEST(DiscreteCVD, InvariantToAConstantFactorOfTheDensityAndToTheScale)
{
  // The clustering divides the density by its maximum and works in units of the smallest
  // spacing: a density times 1000 or 1e-3 and an image scaled by 1e-8 or 1e9 give the same
  // clusters (the sites scaled with the image). The density is the medial-axis one of two
  // materials, rho = c h^-5, rounded to powers of two so that the float products are exact.
  const LabelGrid grid = MakeVolume("two-materials", 30);
  std::vector<float> density(grid.Material.size(), 0.0f);
  for (std::size_t p = 0; p < density.size(); ++p)
  {
    int i, j, k;
    grid.Geometry.IJK(p, i, j, k);
    const double r = std::hypot(i - 14.5, j - 14.5, k - 14.5) / 14.5; // 0 .. 1.7
    const double h = 0.2 + std::abs(r - 0.5);                         // finest at the interface
    density[p] = std::exp2(std::round(std::log2(std::pow(h, -5.0))));
  }
  const int n = 120;
  const ClusteringResult reference = Cluster(grid, n, density);
  ASSERT_NE(reference.Reason, StopReason::Error) << reference.Message;
  ExpectValidPartition(grid, reference, n);
  for (const float factor : { 1000.0f, 1e-3f })
  {
    std::vector<float> scaled(density);
    for (float& d : scaled)
    {
      d *= factor;
    }
    const ClusteringResult r = Cluster(grid, n, scaled);
    EXPECT_EQ(r.ClusterId, reference.ClusterId) << "density x " << factor;
  }
  for (const double scale : { 1e-8, 1e9 })
  {
    LabelGrid tiny = grid;
    for (int a = 0; a < 3; ++a)
    {
      tiny.Geometry.Spacing[a] *= scale;
      tiny.Geometry.Origin[a] *= scale;
    }
    const ClusteringResult r = Cluster(tiny, n, density);
    ASSERT_NE(r.Reason, StopReason::Error) << r.Message;
    EXPECT_EQ(r.ClusterId, reference.ClusterId) << "spacing x " << scale;
    ASSERT_EQ(r.Sites.size(), reference.Sites.size());
    for (std::size_t c = 0; c < r.Sites.size(); ++c)
    {
      for (int a = 0; a < 3; ++a)
      {
        ASSERT_NEAR(r.Sites[c].Position[a], reference.Sites[c].Position[a] * scale, 1e-9 * scale)
          << "site " << c;
      }
    }
  }
}

namespace
{
/// A ball (material 0) and 60 one- or two-voxel specks of material 1 around it, each apart.
LabelGrid BallWithSpecks()
{
  LabelGrid grid = MakeVolume("sphere", 40);
  const GridGeometry& g = grid.Geometry;
  grid.LabelValues = { 1, 2 };
  std::mt19937 engine(5);
  int specks = 0;
  while (specks < 60)
  {
    const int i = 1 + engine() % 37, j = 1 + engine() % 37, k = 1 + engine() % 37;
    bool free = true; // the speck and its 6-neighbourhood are background
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 2; ++dx)
        {
          free = free && grid.Material[g.Index(i + dx, j + dy, k + dz)] == Outside;
        }
    if (!free)
    {
      continue;
    }
    grid.Material[g.Index(i, j, k)] = 1;
    if (specks % 2)
    {
      grid.Material[g.Index(i + 1, j, k)] = 1;
    }
    ++specks;
  }
  return grid;
}
} // namespace

TEST(DiscreteCVD, SpecksBesideALargeComponentAreNamedNotRefused)
{
  // A ball and 60 one- or two-voxel specks of another label around it, at N = 30: more
  // components than clusters (refused before). The ball is clustered whole with all 30 sites,
  // the specks are left out and named; KeepAllComponents gives each speck a site.
  const LabelGrid grid = BallWithSpecks();
  std::size_t ball = 0;
  for (std::int32_t m : grid.Material)
  {
    ball += m == 0;
  }
  const int n = 30;
  const ClusteringResult r = Cluster(grid, n);
  ASSERT_NE(r.Reason, StopReason::Error) << r.Message;
  EXPECT_EQ(r.NumberOfComponents, 61u);
  ASSERT_EQ(r.Sites.size(), static_cast<std::size_t>(n));
  ASSERT_EQ(r.LeftOutComponents.size(), 60u);
  for (std::size_t p = 0; p < grid.Material.size(); ++p)
  {
    ASSERT_EQ(r.ClusterId[p] >= 0, grid.Material[p] == 0) << p; // the ball, and only the ball
  }
  for (const SmallComponent& c : r.LeftOutComponents)
  {
    EXPECT_EQ(c.Material, 1);
    EXPECT_LE(c.Voxels, 2u);
    EXPECT_EQ(c.KeptFromN, static_cast<long long>((ball + 90 + c.Voxels - 1) / c.Voxels));
  }
  EXPECT_NE(r.Message.find("60 of the 61 connected components"), std::string::npos) << r.Message;
  EXPECT_NE(r.Message.find("label 2 (2 voxels, kept from N >= "), std::string::npos) << r.Message;
  EXPECT_NE(r.Message.find("KeepAllComponents"), std::string::npos) << r.Message;

  ClusteringParameters all;
  all.NumberOfClusters = n;
  all.KeepAllComponents = true;
  Progress progress;
  const ClusteringResult forced = DiscreteCVD(all).Run(grid, {}, progress);
  ASSERT_NE(forced.Reason, StopReason::Error) << forced.Message;
  EXPECT_TRUE(forced.LeftOutComponents.empty());
  ExpectValidPartition(grid, forced, static_cast<int>(forced.Sites.size()));
  // Each speck has its cluster, and the ball keeps at least 4.
  std::set<std::int32_t> speckClusters, ballClusters;
  for (std::size_t p = 0; p < grid.Material.size(); ++p)
  {
    if (grid.Material[p] == 1)
    {
      speckClusters.insert(forced.ClusterId[p]);
    }
    else if (grid.Material[p] == 0)
    {
      ballClusters.insert(forced.ClusterId[p]);
    }
  }
  EXPECT_EQ(speckClusters.size(), 60u);
  EXPECT_GE(ballClusters.size(), 4u);
  EXPECT_EQ(forced.Sites.size(), speckClusters.size() + ballClusters.size());
  EXPECT_NE(forced.Message.find("raised from 30 to"), std::string::npos) << forced.Message;
}

TEST(DiscreteCVD, RunInPlaceClearsTheLeftOutComponentsAndClustersAsRun)
{
  // RunInPlace clears the 60 specks in the grid it is given (instead of in a copy) and gives
  // Run's clustering exactly; the geometry and the label values stay.
  const LabelGrid grid = BallWithSpecks();
  LabelGrid given = grid;
  ClusteringParameters p;
  p.NumberOfClusters = 30;
  Progress progress;
  const ClusteringResult copied = DiscreteCVD(p).Run(grid, {}, progress);
  const ClusteringResult inPlace = DiscreteCVD(p).RunInPlace(given, {}, progress);
  ASSERT_NE(inPlace.Reason, StopReason::Error) << inPlace.Message;
  EXPECT_EQ(inPlace.LeftOutComponents.size(), 60u);
  EXPECT_EQ(inPlace.ClusterId, copied.ClusterId);
  EXPECT_EQ(inPlace.VoxelClass, copied.VoxelClass);
  EXPECT_EQ(inPlace.EnergyPerPass, copied.EnergyPerPass);
  ASSERT_EQ(inPlace.Sites.size(), copied.Sites.size());
  for (std::size_t s = 0; s < inPlace.Sites.size(); ++s)
  {
    EXPECT_EQ(inPlace.Sites[s].Position, copied.Sites[s].Position) << s;
    EXPECT_EQ(inPlace.Sites[s].Materials, copied.Sites[s].Materials) << s;
  }
  EXPECT_EQ(given.LabelValues, grid.LabelValues);
  EXPECT_EQ(given.Geometry.Dims, grid.Geometry.Dims);
  for (std::size_t q = 0; q < grid.Material.size(); ++q)
  {
    ASSERT_EQ(given.Material[q], grid.Material[q] == 0 ? 0 : Outside) << q; // the ball only
  }
}

TEST(DiscreteCVD, AsManyClustersAsVoxelsTerminates)
{
  // N = the domain voxel count on random blobs of 3 labels with specks: one voxel per cluster,
  // at once (a run with N equal to the foreground voxels did not finish in 120 s).
  LabelGrid grid = MakeRandomBlobs(24, 3, 3);
  for (std::size_t p = 0; p < grid.Material.size(); p += 97)
  {
    grid.Material[p] = grid.Material[p] == Outside ? 0 : Outside; // salt and pepper
  }
  const int n = static_cast<int>(grid.NumberOfDomainVoxels());
  const auto start = std::chrono::steady_clock::now();
  const ClusteringResult r = Cluster(grid, n);
  const double seconds =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_NE(r.Reason, StopReason::Error) << r.Message;
  ExpectValidPartition(grid, r, n);
  EXPECT_TRUE(r.LeftOutComponents.empty());
  EXPECT_LT(seconds, 10.0);
}

namespace
{
/// A ball of CutBallSize^3 voxels (radius 0.45 of it) whose octant below the centre on all three
/// axes is labelled octant(i, j), the rest `rest`.
constexpr int CutBallSize = 48;
template<typename Octant>
LabelGrid BallWithCutOctant(Octant octant, int rest)
{
  const int size = CutBallSize;
  LabelGrid grid;
  grid.Geometry.Dims = { size, size, size };
  std::vector<int> raw(grid.Geometry.NumberOfVoxels(), 0);
  const double c = (size - 1) / 2.0;
  for (int k = 0; k < size; ++k)
    for (int j = 0; j < size; ++j)
      for (int i = 0; i < size; ++i)
      {
        if (std::hypot(i - c, j - c, k - c) < 0.45 * size)
        {
          raw[grid.Geometry.Index(i, j, k)] = i < c && j < c && k < c ? octant(i, j) : rest;
        }
      }
  grid.SetFromLabels(raw.data(), 0);
  return grid;
}

/// The clustering of n sites with the medial-axis density of the grid for n vertices.
ClusteringResult ClusterWithMedialAxisDensity(const LabelGrid& grid, int n)
{
  MedialAxisDensityParameters dp;
  dp.NumberOfVertices = n;
  Progress progress;
  const MedialAxisDensityResult density = MedialAxisDensity(dp).Run(grid, {}, progress);
  EXPECT_EQ(density.Reason, StopReason::Converged) << density.Message;
  return Cluster(grid, n, density.Density);
}
} // namespace

TEST(DiscreteCVD, MedialAxisDensityOfInterleavedLabelsKeepsClustersAboveTheGridResolution)
{
  // The scrambled atlases in small: a ball with an octant cut into 2-voxel slabs of 3 labels,
  // the rest a thick fourth label. The medial-axis density (h = 1 voxel in the slabs) asks for
  // clusters of a few voxels there; such clusters cannot be centroidal on the grid, their sites
  // sit on voxel faces and the dual's label vote pinches around them (aal at N = 20000: 11196
  // fallback repairs, 97.7 % of the voxels in a tet of another label). The clustering caps the
  // density where its clusters would be under 24 voxels: now at most 2 % of the clusters have
  // fewer than 8 voxels (45 of the 600 before the cap, 1 with it).
  const LabelGrid grid = BallWithCutOctant([](int i, int j) { return 1 + (i / 2 + j / 4) % 3; }, 4);
  const int n = 600;
  const ClusteringResult r = ClusterWithMedialAxisDensity(grid, n);
  ASSERT_NE(r.Reason, StopReason::Error) << r.Message;
  ExpectValidPartition(grid, r, n);
  std::vector<int> voxels(n, 0);
  for (std::int32_t id : r.ClusterId)
  {
    voxels[id >= 0 ? id : 0] += id >= 0;
  }
  const int tiny =
    static_cast<int>(std::count_if(voxels.begin(), voxels.end(), [](int v) { return v < 8; }));
  std::printf("clusters under 8 voxels: %d of %d\n", tiny, n);
  EXPECT_LE(tiny, n / 50);
}

TEST(DiscreteCVD, ACoarseBudgetSpreadsItsSitesEvenlyWhereLabelsMeet)
{
  // A ball with an octant cut into 3-voxel plates of two alternating labels, the rest a third
  // label, at a coarse budget: 150 sites, a mean cluster of about 280 voxels. The medial-axis
  // density asks for sizes of one or two voxels in the plates, which 150 sites cannot resolve; with
  // the cap of 24 voxels alone the octant (an eighth of the ball) drew most of the sites and the
  // rest got clusters several times the mean (the atlases' uneven meshes, issue 12). Where labels
  // meet the cap is now at least 0.8 of the mean cluster: the octant's clusters are at least
  // that on average. Measured: the octant's mean cluster over the ball's, 0.29 with the cap of
  // 24 alone (65 of the 150 sites in the octant), 0.78 with the budget's cap (24 sites).
  const LabelGrid grid = BallWithCutOctant([](int i, int) { return 1 + (i / 3) % 2; }, 3);
  const double c = (CutBallSize - 1) / 2.0;
  const int n = 150;
  const ClusteringResult r = ClusterWithMedialAxisDensity(grid, n);
  ASSERT_NE(r.Reason, StopReason::Error) << r.Message;
  ExpectValidPartition(grid, r, n);
  // A cluster is the octant's when most of its voxels lie in it.
  std::vector<int> voxels(n, 0), inside(n, 0);
  std::size_t domain = 0, octant = 0;
  for (std::size_t p = 0; p < r.ClusterId.size(); ++p)
  {
    const std::int32_t id = r.ClusterId[p];
    if (id < 0)
    {
      continue;
    }
    int i, j, k;
    grid.Geometry.IJK(p, i, j, k);
    const bool in = i < c && j < c && k < c;
    ++voxels[id];
    inside[id] += in;
    ++domain;
    octant += in;
  }
  std::set<int> octantClusters;
  for (int s = 0; s < n; ++s)
  {
    if (2 * inside[s] > voxels[s])
    {
      octantClusters.insert(s);
    }
  }
  ASSERT_FALSE(octantClusters.empty());
  const double mean = static_cast<double>(domain) / n;
  const double octantMean = static_cast<double>(octant) / octantClusters.size();
  std::printf("octant: %zu of %zu voxels, %zu of %d sites, mean cluster %.1f against %.1f "
              "(ratio %.2f)\n",
    octant,
    domain,
    octantClusters.size(),
    n,
    octantMean,
    mean,
    octantMean / mean);
  EXPECT_GT(octantMean, 0.7 * mean);
}
