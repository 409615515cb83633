// The contraction (Documentation/Algorithm.md section 5, "contraction"; Flips/EdgeContraction.h)
// on duals of few-label cubes, where nearly every vertex is on an interface, a junction curve or
// a corner. Every contraction the checks accept, applied with its vertex's re-insertion, leaves
// a valid mesh of the same vertex count whose vertices keep their materials, and the default
// optimizer, which contracts where nothing else raised a flat tet, keeps N exact and the
// volumes near the dual's or nearer the voxels', and leaves fewer tets below 12 and 18 degrees than
// it did without the contraction (figures in the second test).
#include "Common/MeshValidity.h"
#include "Common/TetQuality.h"
#include "FlipTestUtilities.h"
#include "Flips/EdgeContraction.h"
#include "Flips/FastQuality.h"
#include "Flips/FlipOptimizer.h"
#include "Flips/SurfaceGuard.h"
#include "Flips/SurfaceTarget.h"
#include "Flips/TetTopology.h"
#include "SampleMeshes.h" // Testing/Common

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>

using namespace voxeltet;

namespace
{
/// Four labels around the z axis (the quadrants of x, y) in a cube of half-width 11: four
/// junction curves meet along the axis, and the boundary cuts them.
const LabelGrid& FourLabelCube()
{
  static const LabelGrid grid = MakeCentredGrid({ 32, 32, 32 },
    [](double x, double y, double z) -> long long
    {
      const bool in = std::max({ std::abs(x), std::abs(y), std::abs(z) }) < 11;
      return !in ? 0 : 1 + (x < 0) + 2 * (y < 0);
    });
  return grid;
}

/// Blocks of 8 voxels, five labels in a cube of half-width 12: many junction curves and corners
/// with few vertices between them, as in a brain atlas at a coarse N.
const LabelGrid& BlockCube()
{
  static const LabelGrid grid = MakeCentredGrid({ 32, 32, 32 },
    [](double x, double y, double z) -> long long
    {
      const bool in = std::max({ std::abs(x), std::abs(y), std::abs(z) }) < 12;
      const int i = int(std::floor((x + 12) / 6)), j = int(std::floor((y + 12) / 6)),
                k = int(std::floor((z + 12) / 6));
      return !in ? 0 : 1 + (i + 3 * j + 7 * k) % 5;
    });
  return grid;
}

FlipOptimizerResult Optimise(const LabelGrid& grid, int n)
{
  FlipOptimizerParameters p;
  p.NumberOfThreads = 1;
  return OptimiseDual(MakeDualMesh(grid, n), grid, p);
}

/// Applies contraction c and the re-insertion in of its removed vertex a: every other vertex
/// keeps its materials (around), and a's are read anew.
void ApplyAndCheckMaterials(TetTopology& topo,
  const EdgeContraction& c,
  const VertexInsertion& in,
  int a,
  std::vector<std::vector<std::int32_t>>& around)
{
  topo.Replace(c.Old, c.New);
  topo.SetPoint(a, in.Point);
  topo.Replace(in.Old, in.New);
  for (int w = 0; w < topo.NumberOfPoints(); ++w)
  {
    if (w != a)
    {
      ASSERT_EQ(MaterialsAround(topo, w), around[w]) << "vertex " << w;
    }
  }
  around[a] = MaterialsAround(topo, a);
}
} // namespace

TEST(EdgeContraction, AcceptedContractionsKeepTheMeshValidAndTheMaterialsAroundEveryVertex)
{
  const DualResult dual = MakeDualMesh(FourLabelCube(), 800);
  TetTopology topo(dual.Mesh);
  topo.EnableSurfaceGuard();
  std::vector<std::vector<std::int32_t>> around;
  for (int v = 0; v < topo.NumberOfPoints(); ++v)
  {
    around.push_back(MaterialsAround(topo, v));
  }
  std::vector<double> quality(topo.NumberOfSlots());
  int applied = 0, refused = 0, boundary = 0;
  for (int t = 0; t < topo.NumberOfSlots() && applied < 40; ++t)
  {
    for (int i = 0; i < 4 && topo.Alive(t); ++i)
    {
      for (int j = 0; j < 4 && topo.Alive(t); ++j)
      {
        const int a = topo.Tet(t)[i], b = topo.Tet(t)[j];
        EdgeContraction c;
        if (a == b || !ProposeContraction(topo, a, b, c))
        {
          continue;
        }
        if (!ContractionKeepsMaterials(topo, c) || !topo.IsValidContraction(c.Old, c.New))
        {
          ++refused;
          continue;
        }
        quality.resize(topo.NumberOfSlots());
        for (int s = 0; s < topo.NumberOfSlots(); ++s)
        {
          const auto& v = topo.Tet(s);
          quality[s] = QualityRank(QualityMeasure::MinDihedral,
            topo.Point(v[0]),
            topo.Point(v[1]),
            topo.Point(v[2]),
            topo.Point(v[3]));
        }
        VertexInsertion in;
        ASSERT_TRUE(ProposeInsertion(
          topo, a, c.Old, quality, -2.0, QualityMeasure::MinDihedral, 16, true, in));
        boundary += around[a].front() == Outside;
        // The kept vertex and the others keep their materials; the moved one has its edge's.
        ASSERT_NO_FATAL_FAILURE(ApplyAndCheckMaterials(topo, c, in, a, around));
        ++applied;
        EXPECT_GE(around[a].size(), 2u); // on an interface again
      }
    }
  }
  std::cout << "four-label cube at 800: " << applied << " contractions applied (" << boundary
            << " of a domain-boundary vertex), " << refused << " refused\n";
  EXPECT_EQ(applied, 40);
  EXPECT_GT(boundary, 0);
  EXPECT_GT(refused, 0);
  const TetMesh mesh = topo.ToMesh();
  EXPECT_EQ(mesh.Points.size(), dual.Mesh.Points.size());
  const ValidityReport report = CheckTetMesh(mesh);
  EXPECT_TRUE(report.Valid()) << report.Summary();
  EXPECT_EQ(topo.Guard()->CountImproperPairs(topo), 0u);
}

TEST(EdgeContraction, TheOptimizerKeepsNAndRaisesTheFlatTetsOfABlockCube)
{
  const LabelGrid& grid = BlockCube();
  const int n = 600;
  const DualResult dual = MakeDualMesh(grid, n);
  const FlipOptimizerResult r = Optimise(grid, n);
  ASSERT_NE(r.Reason, StopReason::Error) << r.Message;
  const ValidityReport report = CheckTetMesh(r.Mesh);
  EXPECT_TRUE(report.Valid()) << report.Summary();
  EXPECT_EQ(r.Mesh.Points.size(), dual.Mesh.Points.size()); // N exact, no unused vertex
  const std::map<std::int32_t, double> d = fliptest::Volumes(dual.Mesh),
                                       o = fliptest::Volumes(r.Mesh);
  std::map<std::int32_t, double> voxels;
  for (std::int32_t m : grid.Material)
  {
    voxels[m] += m == Outside ? 0.0 : grid.Geometry.VoxelVolume();
  }
  double worst = 0, dualToImage = 0, toImage = 0;
  double away = 0; // the largest change against the dual that takes a material from its voxels
  double summedDual = 0, summed = 0; // the materials' |volume - voxels' volume|, summed
  for (const auto& [m, v] : d)
  {
    worst = std::max(worst, std::abs(o.at(m) / v - 1.0));
    if (std::abs(o.at(m) - voxels.at(m)) > std::abs(v - voxels.at(m)))
    {
      away = std::max(away, std::abs(o.at(m) / v - 1.0));
    }
    summedDual += std::abs(v - voxels.at(m));
    summed += std::abs(o.at(m) - voxels.at(m));
    dualToImage = std::max(dualToImage, std::abs(v / voxels.at(m) - 1.0));
    toImage = std::max(toImage, std::abs(o.at(m) / voxels.at(m) - 1.0));
  }
  const std::size_t contractions = r.Flips[static_cast<int>(FlipKind::EdgeContraction)];
  std::cout << "block cube at " << n << ": " << contractions << " contractions, min dihedral "
            << r.Before.Q1.Min << " -> " << r.After.Q1.Min << ", below 6 / 12 / 18 deg "
            << r.After.Below6 << " / " << r.After.Below12 << " / " << r.After.Below18
            << ", mean Q4 " << r.After.Q4.Mean << ", largest volume change against the dual "
            << 100 * worst << " %, largest error against the voxels " << 100 * dualToImage << " -> "
            << 100 * toImage << " %\n";
  // Measured 2026-12-24 (session 9): 16 contractions; min dihedral 0.36 -> 0.40 deg with or
  // without them (the worst tet has no edge whose contraction keeps the materials and the
  // mesh); tets below 6 / 12 / 18 deg 23 / 59 / 166, without the contraction 23 / 79 / 204;
  // mean Q4 0.651 (0.644); largest volume change against the dual 1.87 % (2.60 %).
  // Session 11 (no area or net bound in the relocation budget, Algorithm.md section 5): 16
  // contractions, min 0.86 deg, 13 / 34 / 129, mean Q4 0.680; material 1 moves 4.90 % from
  // the dual toward its voxels (2557 -> 2682, 2808 voxels), the largest error against the
  // voxels 14.10 -> 13.73 %.
  // Session 12 (the voxel test instead of the volume bounds, Algorithm.md section 5): 14
  // contractions, min 2.78 deg, 2 / 4 / 20, mean Q4 0.740; the largest error against the
  // voxels 14.10 -> 8.47 %. The domain grows into the background where it gains more of its
  // labels' voxels (12823 -> 13779 of 13824): materials 1-4 move 5.4-8.4 % toward their voxels,
  // material 0 7.7 % away (2827 -> 3046, 2808 voxels; with no material above its voxels'
  // volume allowed to grow, tried: min 0.40 deg, 7 / 19 / 30, largest error 9.97 %).
  EXPECT_GT(contractions, 0u);
  EXPECT_LT(away, 0.1);
  EXPECT_LT(summed, summedDual);
  EXPECT_LT(toImage, dualToImage);
  EXPECT_GE(r.After.Q1.Min, r.Before.Q1.Min);
  EXPECT_LE(r.After.Below12, 68u);
  EXPECT_LE(r.After.Below18, 185u);
}

TEST(EdgeContraction, ContractionsBetweenTheEndsKeepTheMeshValidAndReachWhatTheEndsDoNot)
{
  // Both ends of an edge onto one point between them (section 5, contraction): where a's star
  // cannot be seen whole from b nor b's from a, a point between often sees both.
  const LabelGrid& grid = FourLabelCube();
  const DualResult dual = MakeDualMesh(grid, 800);
  TetTopology topo(dual.Mesh);
  topo.EnableSurfaceGuard();
  std::vector<std::vector<std::int32_t>> around;
  for (int v = 0; v < topo.NumberOfPoints(); ++v)
  {
    around.push_back(MaterialsAround(topo, v));
  }
  const auto endPasses = [&](int a, int b)
  {
    EdgeContraction c;
    return ProposeContraction(topo, a, b, c) && ContractionKeepsMaterials(topo, c) &&
           topo.IsValidContraction(c.Old, c.New);
  };
  int applied = 0, onlyBetween = 0, refused = 0;
  for (int t = 0; t < topo.NumberOfSlots() && applied < 30; ++t)
  {
    for (int i = 0; i < 4 && topo.Alive(t); ++i)
    {
      for (int j = i + 1; j < 4 && topo.Alive(t); ++j)
      {
        const int a = topo.Tet(t)[i], b = topo.Tet(t)[j];
        if (around[a] != around[b] || around[a].size() > 3)
        {
          continue; // not both on one patch or curve (or interior)
        }
        Vec3 at{ 0, 0, 0 };
        const double worst =
          BestContractionPoint(topo, QualityMeasure::MinDihedral, a, b, topo.Point(a), at);
        const Vec3 from = topo.Point(b);
        EdgeContraction c;
        const bool ok = worst > InvalidRank && ProposeContractionBetween(topo, &grid, a, b, at, c);
        ASSERT_EQ(topo.Point(b), from); // the proposal leaves the mesh as it was
        if (!ok)
        {
          ++refused;
          continue;
        }
        onlyBetween += !endPasses(a, b) && !endPasses(b, a);
        // The new tets have the rank BestContractionPoint found as their worst.
        const std::vector<double> ranks = ContractionRanks(topo, QualityMeasure::MinDihedral, c);
        ASSERT_EQ(ranks.size(), c.New.size() + c.Moved.size());
        EXPECT_EQ(*std::min_element(ranks.begin(), ranks.end()), worst);
        std::vector<int> changed = c.Old;
        changed.insert(changed.end(), c.Moved.begin(), c.Moved.end());
        std::sort(changed.begin(), changed.end());
        std::vector<double> quality(topo.NumberOfSlots(), 0.0);
        VertexInsertion in;
        ASSERT_TRUE(ProposeInsertion(
          topo, a, changed, quality, -2.0, QualityMeasure::MinDihedral, 16, true, in));
        topo.SetPoint(b, at);
        ASSERT_NO_FATAL_FAILURE(ApplyAndCheckMaterials(topo, c, in, a, around));
        ++applied;
      }
    }
  }
  std::cout << "four-label cube at 800: " << applied << " contractions between the ends applied ("
            << onlyBetween << " where neither end's passes), " << refused << " refused\n";
  EXPECT_EQ(applied, 30);
  EXPECT_GT(onlyBetween, 0);
  EXPECT_GT(refused, 0);
  const TetMesh mesh = topo.ToMesh();
  EXPECT_EQ(mesh.Points.size(), dual.Mesh.Points.size());
  const ValidityReport report = CheckTetMesh(mesh);
  EXPECT_TRUE(report.Valid()) << report.Summary();
  EXPECT_EQ(topo.Guard()->CountImproperPairs(topo), 0u);
}

TEST(EdgeContraction, AFlatIslandHangingByTwoEdgesGoesWholeAndTheMeshStaysValid)
{
  // HarvardOxford N 50000's worst tets: a flat tet of one material whose four faces are all on
  // the domain boundary, held by two opposite edges to tets of another material. Here tet 2
  // (material 2) hangs by edge (a, b) on tet 0 and by edge (c, d) on tet 1 (material 1).
  const double h = 0.05; // c and d this far above a and b: a sliver
  TetMesh mesh;
  mesh.Points = { { 0, 0, 0 },
    { 4, 0, 0 },
    { 2, -2, h },
    { 2, 2, h }, // a, b, c, d
    { 2, -1, -3 },
    { 2, 1, -3 },
    { 1.5, 0, h + 3 },
    { 2.5, 0, h + 3 } };
  const auto positive = [&](std::array<int, 4> v)
  {
    const auto& p = mesh.Points;
    if (SignedVolume(p[v[0]], p[v[1]], p[v[2]], p[v[3]]) < 0)
    {
      std::swap(v[2], v[3]);
    }
    return v;
  };
  mesh.Tets = { positive({ 0, 1, 4, 5 }), positive({ 2, 3, 6, 7 }), positive({ 0, 1, 2, 3 }) };
  mesh.Material = { 1, 1, 2 };
  ASSERT_TRUE(CheckTetMesh(mesh).Valid()) << CheckTetMesh(mesh).Summary();
  TetTopology topo(mesh);
  topo.EnableSurfaceGuard();
  const auto& p = mesh.Points;
  EXPECT_LT(ComputeQuality(QualityMeasure::MinDihedral, p[0], p[1], p[2], p[3]), 6.0);
  // Tets 0 and 1 have no face neighbour either, but vertices of their own: not islands.
  EXPECT_FALSE(IsIsland(topo, 0));
  EXPECT_FALSE(IsIsland(topo, 1));
  ASSERT_TRUE(IsIsland(topo, 2));
  topo.Replace({ 2 }, {});
  const TetMesh after = topo.ToMesh();
  EXPECT_EQ(after.Points.size(), mesh.Points.size()); // no vertex left unused
  EXPECT_EQ(after.Tets.size(), 2u);
  const ValidityReport report = CheckTetMesh(after);
  EXPECT_TRUE(report.Valid()) << report.Summary();
  EXPECT_EQ(topo.Guard()->CountImproperPairs(topo), 0u);
}
