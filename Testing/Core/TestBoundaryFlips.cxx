// The boundary 2-2 within the peel's turn (Documentation/Algorithm.md section 5, "boundary 2-2
// within the turn"; Session::TryBoundaryFlip) on a hand-built case with an exact answer. The
// domain's top is a quad (a, p, b, q) at z = 0 with two vertices c, d inside it, a thin rhombus
// (a, c, b, d) split along its long diagonal ab; below it one apex e. The two tets on ab, (a, b,
// c, e) and (a, b, d, e), are flat (9.5 deg: below a quarter of the target, where the flip
// within the turn applies); split along cd they are not (19.1 deg).
// d is lifted by a tenth of |cd| / 2, so the faces (a, b, c) and (a, b, d) turn by 5.7 deg: the
// exact 2-2 of TryFlips refuses them, and no other flip, peel or lens peel applies (the peel
// would open a crease at ab, the lens's exposed faces are steep). With the image, whose voxel
// centres the lens (a, b, c, d) misses, the flip within the turn is taken; without it the tets
// stay. Smoothing and the fit are off: no vertex moves.
#include "Common/MeshValidity.h"
#include "FlipTestUtilities.h"
#include "Flips/FlipOptimizer.h"
#include "SampleMeshes.h" // Testing/Common

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

using namespace voxeltet;

namespace
{
constexpr double W = 1.3; // half the rhombus' short diagonal cd (voxels)

TetMesh ThinRhombusOnTop()
{
  TetMesh mesh;
  // a, b, c, d, p, q, e (the enum below).
  mesh.Points = { { -10, 0, 0 },
    { 10, 0, 0 },
    { 0, -W, 0 },
    { 0, W, 0.1 * W },
    { 0, -12, 0 },
    { 0, 12, 0 },
    { 0, 0, -12 } };
  enum
  {
    a,
    b,
    c,
    d,
    p,
    q,
    e
  };
  const std::array<std::array<int, 4>, 6> tets = { { { a, b, c, e },
    { a, b, d, e },
    { a, c, p, e },
    { c, b, p, e },
    { a, d, q, e },
    { d, b, q, e } } };
  for (std::array<int, 4> t : tets)
  {
    const auto& x = mesh.Points;
    if (SignedVolume(x[t[0]], x[t[1]], x[t[2]], x[t[3]]) < 0)
    {
      std::swap(t[2], t[3]);
    }
    mesh.Tets.push_back(t);
    mesh.Material.push_back(1);
  }
  return mesh;
}

/// Label 1 below z = 0, the background above: every voxel centre in the mesh is of its label,
/// and the lens (a, b, c, d), between z = 0 and 0.15, holds none.
const LabelGrid& Below()
{
  static const LabelGrid grid = MakeCentredGrid(
    { 24, 28, 28 }, [](double, double, double z) -> long long { return z < 0 ? 1 : 0; });
  return grid;
}

FlipOptimizerResult Optimise(const TetMesh& mesh, const LabelGrid* labels, int threads)
{
  FlipOptimizerParameters p;
  p.NumberOfThreads = threads;
  p.Smoothing = false;
  p.FitSurface = false;
  Progress progress;
  return FlipOptimizer(p).Run(mesh, nullptr, labels, progress);
}
} // namespace

TEST(BoundaryFlips, AThinBoundaryRhombusFlipsWithinTheTurnWhereTheImageAllows)
{
  const TetMesh mesh = ThinRhombusOnTop();
  ASSERT_TRUE(CheckTetMesh(mesh).Valid()) << CheckTetMesh(mesh).Summary();
  const FlipOptimizerResult off = Optimise(mesh, nullptr, 1);
  const FlipOptimizerResult on = Optimise(mesh, &Below(), 1);
  ASSERT_NE(on.Reason, StopReason::Error) << on.Message;
  std::cout << "min dihedral: input " << on.Before.Q1.Min << ", without the image "
            << off.After.Q1.Min << ", with it " << on.After.Q1.Min << " deg\n";
  EXPECT_TRUE(CheckTetMesh(off.Mesh).Valid()) << CheckTetMesh(off.Mesh).Summary();
  EXPECT_TRUE(CheckTetMesh(on.Mesh).Valid()) << CheckTetMesh(on.Mesh).Summary();
  const int flip = static_cast<int>(FlipKind::Boundary22);
  EXPECT_EQ(off.Flips[flip], 0u);
  EXPECT_LT(off.After.Q1.Min, 12.0); // the two flat tets stay
  EXPECT_EQ(on.Flips[flip], 1u);
  EXPECT_GT(on.After.Q1.Min, 18.0);
  EXPECT_EQ(on.After.Below18, 0u);
  // The flip adds the lens (a, b, c, d) to the domain and nothing else: the vertices stay.
  EXPECT_EQ(on.Mesh.Points, mesh.Points);
  const auto& x = mesh.Points;
  const double lens = std::abs(SignedVolume(x[0], x[1], x[2], x[3]));
  EXPECT_NEAR(fliptest::Volumes(on.Mesh).at(1), fliptest::Volumes(mesh).at(1) + lens, 1e-9);
  const FlipOptimizerResult two = Optimise(mesh, &Below(), 2);
  EXPECT_EQ(two.Mesh.Tets, on.Mesh.Tets);
  EXPECT_EQ(two.Mesh.Points, on.Mesh.Points);
}
