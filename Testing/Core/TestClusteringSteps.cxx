// Unit tests of the clustering's parts (issue 16): the energy model on three voxels (paper eqs.
// 9-11 against sums written out), and the abort of the passes after the final repair.
#include "Clustering/CVDLevel.h"
#include "Clustering/ClusterCap.h"
#include "Clustering/ClusterEnergy.h"
#include "Clustering/DiscreteCVD.h"
#include "Clustering/LevelSteps.h"
#include "Common/SyntheticVolumes.h"
#include "Density/MedialAxisDensity.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

using namespace voxeltet;
using namespace voxeltet::cvd;

namespace
{
Element Voxel(double mass,
  const Vec3& gamma,
  int cls = 1,
  const Vec3& beta = {},
  std::uint64_t set = 0)
{
  Element e;
  e.Mass = mass;
  e.Gamma = gamma;
  e.Inertia = mass * (gamma[0] * gamma[0] + gamma[1] * gamma[1] + gamma[2] * gamma[2]);
  e.Class = cls;
  e.Beta = beta;
  e.LabelSet = set;
  return e;
}

ClusterSums Sums(const EnergyModel& model, const std::vector<Element>& elements)
{
  ClusterSums c;
  for (const Element& e : elements)
  {
    c.Add(e, 1);
  }
  model.Refresh(c);
  return c;
}

// sum m_p |gamma_p - z|^2, written out (eq. 9).
double Direct(const std::vector<Element>& elements, const Vec3& z)
{
  double e = 0;
  for (const Element& v : elements)
  {
    for (int a = 0; a < 3; ++a)
    {
      e += v.Mass * (v.Gamma[a] - z[a]) * (v.Gamma[a] - z[a]);
    }
  }
  return e;
}

Vec3 Centroid(const std::vector<Element>& elements)
{
  Vec3 s{ 0, 0, 0 };
  double m = 0;
  for (const Element& v : elements)
  {
    m += v.Mass;
    for (int a = 0; a < 3; ++a)
    {
      s[a] += v.Mass * v.Gamma[a];
    }
  }
  return { s[0] / m, s[1] / m, s[2] / m };
}
} // namespace

TEST(ClusteringEnergy, ThreeInteriorVoxelsCentroidAndMoves)
{
  // Three voxels in a row with masses 1, 2, 3 (eq. 10: the site is the centroid).
  const EnergyModel model(true);
  const std::vector<Element> v{
    Voxel(1, { 0, 0, 0 }), Voxel(2, { 1, 0, 0 }), Voxel(3, { 2, 0, 0 })
  };
  const ClusterSums all = Sums(model, v);
  const Vec3 g = Centroid(v); // (0 + 2 + 6) / 6 = 4/3
  EXPECT_NEAR(g[0], 4.0 / 3.0, 1e-15);
  EXPECT_NEAR(model.Site(all)[0], g[0], 1e-15);
  EXPECT_NEAR(all.Energy, Direct(v, g), 1e-12);
  EXPECT_NEAR(all.Energy, 1 * 16.0 / 9 + 2 * 1.0 / 9 + 3 * 4.0 / 9, 1e-12);
  EXPECT_FALSE(all.Constrained);
  EXPECT_EQ(model.TopClass(all), 1);
  EXPECT_EQ(model.SiteLabelSet(all), 0u);
  // Delta: one voxel removed or added, against the energies written out.
  const std::vector<Element> firstTwo{ v[0], v[1] };
  const ClusterSums two = Sums(model, firstTwo);
  EXPECT_NEAR(model.Delta(all, v[2], -1), Direct(firstTwo, Centroid(firstTwo)) - all.Energy, 1e-12);
  EXPECT_NEAR(model.Delta(two, v[2], 1), all.Energy - two.Energy, 1e-12);
  EXPECT_NEAR(model.Energy(two, &v[2], 1), all.Energy, 1e-12);
  // The move gain of voxel 1 from {0, 1} to {2}: E({0}) + E({1, 2}) - E({0, 1}) - E({2}).
  const ClusterSums last = Sums(model, { v[2] });
  const std::vector<Element> moved{ v[1], v[2] };
  EXPECT_NEAR(
    model.MoveDelta(two, last, v[1]), 0 + Direct(moved, Centroid(moved)) - two.Energy - 0, 1e-12);
  EXPECT_EQ(model.MoveDelta(last, two, v[2]), std::numeric_limits<double>::infinity());
  // Add then remove returns to the same sums.
  ClusterSums c = two;
  c.Add(v[2], 1);
  c.Add(v[2], -1);
  model.Refresh(c);
  EXPECT_EQ(c.Size, 2);
  EXPECT_NEAR(c.Energy, two.Energy, 1e-12);
}

TEST(ClusteringEnergy, ConstrainedSiteOnTheHeaviestLabelSetOfTheTopClass)
{
  // Voxel 0 interior, voxels 1 and 2 on two interfaces (class 2, label sets 7 and 9); voxel 2
  // heavier: the site is beta_2 (eq. 11 refined). A junction voxel (class 3) would win.
  const EnergyModel model(true);
  const Vec3 beta1{ 1.5, 0, 0 }, beta2{ 2.5, 0, 0 };
  const std::vector<Element> v{
    Voxel(1, { 0, 0, 0 }), Voxel(1, { 1, 0, 0 }, 2, beta1, 7), Voxel(2, { 2, 0, 0 }, 2, beta2, 9)
  };
  const ClusterSums c = Sums(model, v);
  EXPECT_TRUE(c.Constrained);
  EXPECT_EQ(model.TopClass(c), 2);
  EXPECT_EQ(model.SiteLabelSet(c), 9u);
  EXPECT_DOUBLE_EQ(model.Site(c)[0], 2.5);
  EXPECT_NEAR(c.Energy, Direct(v, beta2), 1e-12);
  // An interior voxel does not move a constrained site: its Delta is its own term.
  const Element inner = Voxel(4, { 3, 1, 0 });
  EXPECT_NEAR(model.Delta(c, inner, 1), 4 * (0.25 + 1), 1e-12);
  std::vector<Element> w = v;
  w.push_back(inner);
  EXPECT_NEAR(model.Delta(c, inner, 1), Direct(w, beta2) - c.Energy, 1e-12);
  // Equal masses on the two sets: the smaller key wins.
  const ClusterSums tie =
    Sums(model, { Voxel(1, { 1, 0, 0 }, 2, beta1, 7), Voxel(1, { 2, 0, 0 }, 2, beta2, 9) });
  EXPECT_EQ(model.SiteLabelSet(tie), 7u);
  EXPECT_DOUBLE_EQ(model.Site(tie)[0], 1.5);
  // A boundary voxel that changes the choice: Delta against the energy of the sums it makes.
  const Element junction = Voxel(1, { 2, 1, 0 }, 3, { 2, 0.5, 0 }, 11);
  w = v;
  w.push_back(junction);
  EXPECT_NEAR(model.Delta(c, junction, 1), Direct(w, { 2, 0.5, 0 }) - c.Energy, 1e-12);
  EXPECT_NEAR(model.Delta(c, v[2], -1), Direct({ v[0], v[1] }, beta1) - c.Energy, 1e-12);
  // Unconstrained: the centroid, whatever the classes.
  const EnergyModel free(false);
  const ClusterSums u = Sums(free, v);
  EXPECT_FALSE(u.Constrained);
  EXPECT_NEAR(free.Site(u)[0], Centroid(v)[0], 1e-15);
  EXPECT_NEAR(u.Energy, Direct(v, Centroid(v)), 1e-12);
}

TEST(ClusteringEnergy, ConstrainedSiteKeepsOneSideOfATwoVoxelSheet)
{
  // A cluster across a sheet two voxels thick (y = 0 and y = 1, faces on dO at y = -0.5 and
  // 1.5): all four voxels share one label set, two face -y and two +y. The mean of the four beta
  // is on the mid-plane y = 0.5, off the boundary; the site keeps the heavier side, y = 1.5.
  const EnergyModel model(true);
  const auto sheet = [](double mass, double x, int layer)
  {
    Element e = Voxel(mass, { x, double(layer), 0 }, 2, { x, layer ? 1.5 : -0.5, 0 }, 5);
    e.Normal = { 0, static_cast<std::int8_t>(layer ? 1 : -1), 0 };
    return e;
  };
  const std::vector<Element> v{ sheet(1, 0, 0), sheet(1, 1, 0), sheet(2, 0, 1), sheet(1, 1, 1) };
  const ClusterSums c = Sums(model, v);
  EXPECT_TRUE(c.Constrained);
  EXPECT_DOUBLE_EQ(model.Site(c)[1], 1.5);
  EXPECT_DOUBLE_EQ(model.Site(c)[0], 1.0 / 3.0);
  EXPECT_NEAR(c.Energy, Direct(v, model.Site(c)), 1e-12);
  // Delta against the energy of the sums it makes: removing the heavy upper voxel makes the
  // lower side the heavier one.
  const std::vector<Element> rest{ v[0], v[1], v[3] };
  EXPECT_NEAR(model.Delta(c, v[2], -1), Direct(rest, { 0.5, -0.5, 0 }) - c.Energy, 1e-12);
  // A cap around a pole: voxels facing +x and -x that both face +y are one side (mean kept).
  const auto cap = [](double x, int wayX)
  {
    Element e = Voxel(1, { x, 0, 0 }, 2, { x + 0.25 * wayX, 0.25, 0 }, 5);
    e.Normal = { static_cast<std::int8_t>(wayX), 1, 0 };
    return e;
  };
  const std::vector<Element> pole{ cap(-1, -1), cap(0, 0), cap(1, 1) };
  const ClusterSums p = Sums(model, pole);
  EXPECT_DOUBLE_EQ(model.Site(p)[0], 0.0);
  EXPECT_DOUBLE_EQ(model.Site(p)[1], 0.25);
}

TEST(ClusteringEnergy, EnergyWithAVoxelAddedOrRemovedIsThatOfTheChangedSums)
{
  // Energy(c, e, sign) applies e to c's label set on the fly (ClusterEnergy.cxx, BoundaryView):
  // it must be the energy of the sums that ClusterSums::Add makes (up to the rounding of the
  // site's division, a product with the inverse there), for each voxel removed and added, for a
  // voxel of a new label set, and when a removal empties a side or a label set. Two clusters: a
  // two-voxel sheet whose sides are told apart (its site on the heavier side) with an interior
  // voxel, and the same with a junction curve (its site on the curve).
  const EnergyModel model(true);
  const auto sheet = [](double mass, double x, int layer)
  {
    Element e = Voxel(mass, { x, double(layer), 0 }, 2, { x, layer ? 1.5 : -0.5, 0 }, 5);
    e.Normal = { 0, static_cast<std::int8_t>(layer ? 1 : -1), 0 };
    return e;
  };
  std::vector<Element> v{ sheet(1, 0, 0), sheet(1, 1, 0), sheet(2, 0, 1), sheet(1, 1, 1) };
  v.push_back(Voxel(1, { 0, 2, 0 }));
  for (int withCurve = 0; withCurve < 2; ++withCurve)
  {
    if (withCurve)
    {
      v.push_back(Voxel(0.5, { 2, 1, 0 }, 3, { 2.5, 1.5, 0 }, 9));
    }
    const ClusterSums c = Sums(model, v);
    const auto changed = [&](const Element& e, int sign)
    {
      ClusterSums d = c;
      d.Add(e, sign);
      model.Refresh(d);
      return d.Energy;
    };
    for (const Element& e : v)
    {
      EXPECT_NEAR(model.Energy(c, &e, -1), changed(e, -1), 1e-12);
      EXPECT_NEAR(model.Energy(c, &e, 1), changed(e, 1), 1e-12);
    }
    Element other = sheet(3, 2, 1); // a new interface, heavier than the sheet
    other.LabelSet = 7;
    EXPECT_NEAR(model.Energy(c, &other, 1), changed(other, 1), 1e-12);
    Element curve = Voxel(4, { 2, 2, 0 }, 3, { 2.5, 2.5, 0 }, 11); // a new junction curve
    EXPECT_NEAR(model.Energy(c, &curve, 1), changed(curve, 1), 1e-12);
  }
}

namespace
{
struct StopAfter : Progress
{
  long long Calls = 0;
  long long StopAt = std::numeric_limits<long long>::max(); // the call that answers true first
  bool ShouldStop() override { return ++Calls >= StopAt; }
};
} // namespace

TEST(ClusteringEnergy, TheTopSetsGiveTheScansChoiceForEveryVoxelAddedOrRemoved)
{
  // Refresh keeps the cluster's two label sets of highest key (ClusterSums::Top), from which
  // Energy decides the site's set with a voxel added or removed; the scan of every set
  // (TopValid false) must give the same energies to the bit: random clusters of up to five label
  // sets of classes 2-4 with sides, each voxel removed, voxels of their sets, of new sets and
  // interior ones added, and a set emptied.
  const EnergyModel model(true);
  std::mt19937 random(7);
  std::uniform_real_distribution<double> unit(0, 1);
  int compared = 0, fromTop = 0;
  for (int trial = 0; trial < 200; ++trial)
  {
    const int sets = 1 + trial % 5;
    const auto voxel = [&](std::uint64_t set)
    {
      const Vec3 gamma{ 4 * unit(random), 4 * unit(random), 4 * unit(random) };
      const int cls = set == 0 ? 1 : 2 + static_cast<int>(set % 3);
      // Masses from four values, so that ties of the set masses (the key's third part) occur.
      Element e = Voxel(1 + std::floor(4 * unit(random)) / 2,
        gamma,
        cls,
        { gamma[0] + 0.5, gamma[1] - 0.5, gamma[2] },
        set);
      for (int a = 0; cls == 2 && a < 3; ++a)
      {
        e.Normal[a] = static_cast<std::int8_t>(static_cast<int>(3 * unit(random)) - 1);
      }
      return e;
    };
    std::vector<Element> v;
    for (int i = 0; i < 12; ++i)
    {
      const std::uint64_t set = i % 4 == 3 ? 0 : 11 + 2 * (random() % sets);
      v.push_back(voxel(set));
    }
    const ClusterSums c = Sums(model, v);
    ASSERT_TRUE(c.TopValid);
    ClusterSums scan = c;
    scan.TopValid = false;
    std::vector<std::pair<Element, int>> changes;
    for (const Element& e : v)
    {
      changes.push_back({ e, -1 });
    }
    for (std::uint64_t set : { 0ull, 11ull, 13ull, 19ull, 25ull })
    {
      changes.push_back({ voxel(set), 1 });
    }
    for (const auto& [e, sign] : changes)
    {
      const double top = model.Energy(c, &e, sign);
      const double scanned = model.Energy(scan, &e, sign);
      EXPECT_EQ(std::memcmp(&top, &scanned, sizeof top), 0) << "trial " << trial;
      ++compared;
      fromTop += e.Class >= 2;
    }
    for (int a = 0; a < 3; ++a)
    {
      EXPECT_EQ(model.Site(c)[a], model.Site(scan)[a]);
    }
    EXPECT_EQ(model.SiteLabelSet(c), model.SiteLabelSet(scan));
  }
  EXPECT_EQ(compared, 200 * 17);
  EXPECT_GT(fromTop, 1000);
}

TEST(ClusteringSteps, AbortDuringThePassesAfterTheFinalRepairIsReported)
{
  // A level whose clusters converged, then one voxel moved into a cluster it does not touch: the
  // final repair changes something and runs extra passes; a stop during them is an abort.
  const LabelGrid grid = MakeVolume("sphere", 20);
  const auto prepare = [&grid](CVDLevel& level)
  {
    level.Classify();
    level.SeedAndGrow(12, 1);
    ASSERT_EQ(level.RepairConnectivity(), 0);
    const std::size_t p = grid.Geometry.Index(10, 10, 10); // the centre, inside the ball
    const std::int32_t own = level.ClusterId[p];
    const auto& d = grid.Geometry.Dims;
    const std::size_t strides[3] = { 1, std::size_t(d[0]), std::size_t(d[0]) * d[1] };
    const auto touches = [&](std::int32_t c)
    {
      bool found = false;
      for (std::size_t s : strides)
      {
        found = found || level.ClusterId[p - s] == c || level.ClusterId[p + s] == c;
      }
      return found;
    };
    std::int32_t other = -1;
    for (std::size_t q = 0; q < grid.Material.size() && other < 0; ++q)
    {
      const std::int32_t c = level.ClusterId[q];
      other = c >= 0 && c != own && !touches(c) ? c : -1;
    }
    ASSERT_GE(other, 0);
    level.ClusterId[p] = other;
    level.Reset();
  };
  CVDLevel stopped(grid, nullptr, 1.0f, grid.Geometry.Spacing[0], { 0, 0, 0 }, true, 1);
  prepare(stopped);
  StopAfter always;
  always.StopAt = 1;
  StopFlag stop(&always);
  PassOutcome outcome;
  RepairAfterPasses(stopped, PassTolerances{}, ProgressRange(&always), stop, nullptr, outcome);
  EXPECT_TRUE(outcome.Aborted);

  CVDLevel finished(grid, nullptr, 1.0f, grid.Geometry.Spacing[0], { 0, 0, 0 }, true, 1);
  prepare(finished);
  StopAfter never;
  StopFlag noStop(&never);
  PassOutcome completed;
  RepairAfterPasses(finished, PassTolerances{}, ProgressRange(&never), noStop, nullptr, completed);
  EXPECT_FALSE(completed.Aborted);
  EXPECT_GE(completed.Passes, 1);
  EXPECT_EQ(finished.RepairConnectivity(true), 0); // connected again
}

TEST(ClusteringSteps, AStopAtAnyPointOfTheRunIsAnAbort)
{
  // One thread: the stop is asked on the calling thread only, so the calls are deterministic.
  const LabelGrid grid = MakeVolume("two-materials", 20);
  ClusteringParameters parameters;
  parameters.NumberOfClusters = 30;
  parameters.NumberOfThreads = 1;
  StopAfter count;
  const ClusteringResult full = DiscreteCVD(parameters).Run(grid, {}, count);
  ASSERT_EQ(full.Reason, StopReason::Converged) << full.Message;
  const long long calls = count.Calls;
  ASSERT_GE(calls, 3);
  for (long long at : { 1LL, calls / 2, calls })
  {
    StopAfter stopping;
    stopping.StopAt = at;
    const ClusteringResult r = DiscreteCVD(parameters).Run(grid, {}, stopping);
    EXPECT_EQ(r.Reason, StopReason::Aborted) << "stop at call " << at << " of " << calls;
    EXPECT_TRUE(r.ClusterId.empty());
  }
}

TEST(ClusteringSteps, SpreadLabelSitesSplitsALabelWhoseSitesAreFlat)
{
  // A hemisphere of label 1 (radius 9) standing on a box of label 2, cut into four quadrant
  // clusters, the box into 32 cubes: each quadrant has a piece of the rim where 1, 2 and the
  // background meet (a junction curve), so its site lies on the rim and all four sites of the
  // hemisphere lie in the plane of its base: the dual would give it no tet (fuzz seed 1 volume
  // 103). SpreadLabelSites splits a quadrant from its voxel farthest from the site: a site of
  // label 1 above the base afterwards.
  GridGeometry geometry;
  geometry.Dims = { 26, 26, 24 };
  std::vector<std::int32_t> raw(geometry.NumberOfVoxels(), 0);
  for (int k = 0; k < 24; ++k)
  {
    for (int j = 0; j < 26; ++j)
    {
      for (int i = 0; i < 26; ++i)
      {
        const double r2 = (i - 12.5) * (i - 12.5) + (j - 12.5) * (j - 12.5) + (k - 12) * (k - 12);
        const bool box = i >= 3 && i <= 22 && j >= 3 && j <= 22 && k >= 2 && k <= 11;
        raw[geometry.Index(i, j, k)] = box ? 2 : (k >= 12 && r2 <= 81 ? 1 : 0);
      }
    }
  }
  LabelGrid grid;
  grid.Geometry = geometry;
  grid.SetFromLabels(raw.data(), 0);
  CVDLevel level(grid, nullptr, 1.0f, 1.0, { 0, 0, 0 }, true, 1);
  level.Classify();
  level.ClusterId.assign(raw.size(), Outside);
  for (std::size_t p = 0; p < raw.size(); ++p)
  {
    int i, j, k;
    geometry.IJK(p, i, j, k);
    if (raw[p] == 1)
    {
      level.ClusterId[p] = (i < 13 ? 0 : 1) + (j < 13 ? 0 : 2);
    }
    else if (raw[p] == 2)
    {
      level.ClusterId[p] = 4 + (i - 3) / 5 + 4 * ((j - 3) / 5) + 16 * ((k - 2) / 5);
    }
  }
  level.Clusters.assign(36, ClusterSums{});
  level.Reset();
  const auto highestLabel1Site = [&level, &raw]()
  {
    double top = -1;
    for (std::size_t p = 0; p < raw.size(); ++p)
    {
      const std::int32_t c = level.ClusterId[p];
      if (raw[p] == 1 && c >= 0)
      {
        top = std::max(top, level.Model().Site(level.Clusters[c])[2]);
      }
    }
    return top;
  };
  EXPECT_LT(highestLabel1Site(), 12.0); // the rim: the base of the hemisphere
  EXPECT_EQ(level.SpreadLabelSites({}, {}), 1);
  EXPECT_GT(highestLabel1Site(), 15.0);
  EXPECT_EQ(level.Clusters.size(), 36u);
  EXPECT_EQ(level.RepairConnectivity(true), 0); // every cluster connected and non-empty
  // A ball clustered from seeds has sites all around it: nothing to split.
  const LabelGrid sphere = MakeVolume("sphere", 20);
  CVDLevel seeded(sphere, nullptr, 1.0f, sphere.Geometry.Spacing[0], { 0, 0, 0 }, true, 1);
  seeded.Classify();
  seeded.SeedAndGrow(12, 1);
  ASSERT_EQ(seeded.RepairConnectivity(), 0);
  EXPECT_EQ(seeded.SpreadLabelSites({}, {}), 0);
}

// The cap of the clustering's density per voxel (ClusterCap.h, Algorithm.md section 3): in a
// component of one label 24 where it is thick, down to 8 across a thin part (4 near its end); 24 in
// a component where labels meet. A 40^3 image: a 9 x 9 rod along x (x 0..19) and a 10 x 10 one,
// both of label 1, in a block of label 1 (x 20..29); apart from it, a 9 x 9 rod of labels 1 and 2
// (x 31..39, split at z = 35). Main's cap was 24 everywhere.
TEST(ClusterCap, TheMinimumClusterFollowsTheThicknessOfOneLabelParts)
{
  EXPECT_EQ(ClusterForThickness(1), 4);
  EXPECT_EQ(ClusterForThickness(6), 4);
  EXPECT_EQ(ClusterForThickness(7), 5);
  EXPECT_EQ(ClusterForThickness(8), 8);
  EXPECT_EQ(ClusterForThickness(9), 11);
  EXPECT_EQ(ClusterForThickness(10), 16);
  EXPECT_EQ(ClusterForThickness(11), 21);
  EXPECT_EQ(ClusterForThickness(12), 24);
  EXPECT_EQ(ClusterForThickness(100), 24);
  LabelGrid grid;
  grid.Geometry.Dims = { 40, 40, 40 };
  std::vector<int> raw(grid.Geometry.NumberOfVoxels(), 0);
  for (int k = 0; k < 40; ++k)
    for (int j = 0; j < 40; ++j)
      for (int i = 0; i < 40; ++i)
      {
        const bool block = i >= 20 && i < 30 && j >= 2 && j < 38 && k >= 2 && k < 38;
        const bool rod9 = i < 20 && j >= 4 && j < 13 && k >= 4 && k < 13;
        const bool rod10 = i < 20 && j >= 20 && j < 30 && k >= 20 && k < 30;
        const bool apart = i > 30 && j >= 4 && j < 13 && k >= 4 && k < 39;
        raw[grid.Geometry.Index(i, j, k)] = block || rod9 || rod10 ? 1 : apart ? 1 + (k < 35) : 0;
      }
  grid.SetFromLabels(raw.data(), 0);
  const std::vector<std::uint8_t> one = MinimumClusterSizes(grid, 1);
  EXPECT_EQ(MinimumClusterSizes(grid, 2), one);
  const auto at = [&](int i, int j, int k) { return int(one[grid.Geometry.Index(i, j, k)]); };
  EXPECT_EQ(at(0, 0, 0), 0);     // outside
  EXPECT_EQ(at(10, 8, 8), 11);   // the 9 x 9 rod: runs of 9 across
  EXPECT_EQ(at(10, 25, 25), 16); // the 10 x 10 rod: runs of 10
  EXPECT_EQ(at(25, 16, 16), 16); // the block: runs of 10 along x
  EXPECT_EQ(at(25, 33, 33), 16);
  // The rod of two labels: 9 across, but labels meet in it (the junctions' code: 24, or the
  // budget's cap at a coarse N).
  EXPECT_EQ(at(35, 8, 20), JunctionMinimumCluster);
  EXPECT_EQ(at(35, 8, 37), JunctionMinimumCluster);
}

// The small floor (EndMinimumCluster, 4) acts only near the end of a thin part, within EndReach
// (6) voxels of the voxels farthest along it from the thicker rest: along the whole part (session
// 19) it drew the armadillo's sites off the rest (its armpits' vertices within 6 voxels 21 / 22 ->
// 17 / 19) and thinned its toes and fingers to a tet across (tets under 30 deg away from the ears
// and the tail 0 -> 51). A 5 x 5 rod (x 4..31) on a block (x 32..43); apart from them a 5 x 5 rod
// alone, which has no thicker rest and keeps the floor of 8.
TEST(ClusterCap, OnlyAThinPartsEndKeepsTheSmallFloor)
{
  LabelGrid grid;
  grid.Geometry.Dims = { 48, 40, 24 };
  std::vector<int> raw(grid.Geometry.NumberOfVoxels(), 0);
  for (int k = 0; k < 24; ++k)
    for (int j = 0; j < 40; ++j)
      for (int i = 0; i < 48; ++i)
      {
        const bool rod = i >= 4 && i < 32 && j >= 6 && j < 11 && k >= 8 && k < 13;
        const bool block = i >= 32 && i < 44 && j >= 2 && j < 20 && k >= 2 && k < 20;
        const bool alone = i >= 4 && i < 32 && j >= 30 && j < 35 && k >= 8 && k < 13;
        raw[grid.Geometry.Index(i, j, k)] = rod || block || alone;
      }
  grid.SetFromLabels(raw.data(), 0);
  const std::vector<std::uint8_t> one = MinimumClusterSizes(grid, 1);
  EXPECT_EQ(MinimumClusterSizes(grid, 2), one);
  const auto at = [&](int i, int j, int k) { return int(one[grid.Geometry.Index(i, j, k)]); };
  EXPECT_EQ(at(4, 8, 10), EndMinimumCluster);       // the rod's end face
  EXPECT_EQ(at(9, 8, 10), EndMinimumCluster);       // 5 voxels back
  EXPECT_EQ(at(4, 6, 8), EndMinimumCluster);        // the end's rim
  EXPECT_EQ(at(12, 8, 10), SmallestMinimumCluster); // 8 voxels back
  EXPECT_EQ(at(20, 8, 10), SmallestMinimumCluster);
  EXPECT_EQ(at(38, 10, 10), LargestMinimumCluster); // the block
  EXPECT_EQ(at(4, 32, 10), SmallestMinimumCluster); // the rod alone
  EXPECT_EQ(at(20, 32, 10), SmallestMinimumCluster);
}

// Where the mean cluster is under the largest cap the density is uniform, but a thin part's end
// keeps its floor (UniformBesideThinEnds): a 5 x 5 rod's last 6 voxels on a block of 30 x 32 x 32
// voxels at 16 voxels a cluster (the end asks for 1.4 % of the sites over its uniform share).
// Uniform (before) the end had 7 sites (21.4 voxels a cluster), whose chords cut it; now 29.
TEST(ClusterCap, AThinPartsEndKeepsSmallClustersAtAFineBudget)
{
  LabelGrid grid;
  grid.Geometry.Dims = { 64, 40, 40 };
  std::vector<int> raw(grid.Geometry.NumberOfVoxels(), 0);
  for (int k = 0; k < 40; ++k)
    for (int j = 0; j < 40; ++j)
      for (int i = 0; i < 64; ++i)
      {
        const bool rod = i >= 4 && i < 32 && j >= 17 && j < 22 && k >= 17 && k < 22;
        const bool block = i >= 32 && i < 62 && j >= 4 && j < 36 && k >= 4 && k < 36;
        raw[grid.Geometry.Index(i, j, k)] = rod || block;
      }
  grid.SetFromLabels(raw.data(), 0);
  const std::size_t domain = grid.NumberOfDomainVoxels();
  Progress progress;
  MedialAxisDensityParameters dp;
  dp.NumberOfVertices = static_cast<int>(domain / 16);
  const MedialAxisDensityResult density = MedialAxisDensity(dp).Run(grid, {}, progress);
  ClusteringParameters parameters;
  parameters.NumberOfClusters = dp.NumberOfVertices;
  const ClusteringResult r = DiscreteCVD(parameters).Run(grid, density.Density, progress);
  ASSERT_EQ(r.Sites.size(), std::size_t(parameters.NumberOfClusters));
  std::size_t end = 0, sites = 0;
  for (std::size_t p = 0; p < r.ClusterId.size(); ++p)
  {
    int i, j, k;
    grid.Geometry.IJK(p, i, j, k);
    end += r.ClusterId[p] >= 0 && i < 10;
  }
  for (const ClusterSite& s : r.Sites)
    sites += s.Position[0] < 9.5;
  // The end's 150 voxels: about 9 uniform clusters; with the floor of 4 at least twice that.
  EXPECT_EQ(end, 150u);
  std::printf("the end: %zu sites, %.2f voxels a cluster\n", sites, double(end) / sites);
  EXPECT_GE(sites, 2 * end / 16) << "mean cluster at the end " << double(end) / sites;
}

// The thickness is read at the centres of the inscribed balls that hold the voxel: the layers of
// a thick ball tangent to a grid plane have short runs through them (its poles' layer a run of
// 7 voxels across), but the part is 27 voxels thick and keeps the cap of 24 everywhere. With the
// runs at the voxel itself (session 14) 2034 of its 10395 voxels had caps under 24 (the
// torus's tube of `SurfaceFitting.TorusVerticesLieOnTheTorus`, 25 voxels across: 6376 of
// 87376, which drew its sites into those layers).
TEST(ClusterCap, AThickBallKeepsTheLargestCapInItsTangentLayers)
{
  LabelGrid grid;
  grid.Geometry.Dims = { 33, 33, 33 };
  std::vector<int> raw(grid.Geometry.NumberOfVoxels(), 0);
  for (int k = 0; k < 33; ++k)
    for (int j = 0; j < 33; ++j)
      for (int i = 0; i < 33; ++i)
        raw[grid.Geometry.Index(i, j, k)] = std::hypot(i - 16, j - 16, k - 16) <= 13.5;
  grid.SetFromLabels(raw.data(), 0);
  const std::vector<std::uint8_t> caps = MinimumClusterSizes(grid, 2);
  std::size_t domain = 0, below = 0;
  for (std::size_t p = 0; p < caps.size(); ++p)
  {
    domain += grid.Material[p] != Outside;
    below += grid.Material[p] != Outside && caps[p] < LargestMinimumCluster;
  }
  EXPECT_GT(domain, 10000u);
  EXPECT_EQ(below, 0u);
}
