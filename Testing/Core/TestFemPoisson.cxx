// The benchmark's FEM measure (Benchmarks/FemPoisson.h) checked on analytic cases: the
// quadrature is exact to degree 5, and on a sequence of refined ball meshes the L2 error of
// the P1 solution of -Laplace(u) = 1 decreases at second order, so the benchmark can trust it.
#include "FemPoisson.h"
#include "MeshMeasures.h"

#include "Common/MeshValidity.h"
#include "Common/TetQuality.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace
{
using voxeltet::TetMesh;
using voxeltet::Vec3;

/// The cube [-1,1]^3 cut into n^3 cubes of 6 Kuhn tets each (mirrored per octant so that the
/// planes |x| = |y| etc. are tet faces), mapped radially onto the ball of the given radius:
/// x -> R x |x|_inf / |x|_2. The boundary vertices lie on the sphere.
TetMesh KuhnBall(int n, double radius)
{
  TetMesh mesh;
  auto id = [n](int i, int j, int k) { return (k * (n + 1) + j) * (n + 1) + i; };
  for (int k = 0; k <= n; ++k)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i)
      {
        Vec3 x{ -1.0 + 2.0 * i / n, -1.0 + 2.0 * j / n, -1.0 + 2.0 * k / n };
        const double inf = std::max({ std::abs(x[0]), std::abs(x[1]), std::abs(x[2]) });
        const double two = std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
        const double scale = two > 0 ? radius * inf / two : 0.0;
        mesh.Points.push_back({ x[0] * scale, x[1] * scale, x[2] * scale });
      }
  const int permutations[6][3] = {
    { 0, 1, 2 }, { 0, 2, 1 }, { 1, 0, 2 }, { 1, 2, 0 }, { 2, 0, 1 }, { 2, 1, 0 }
  };
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
      {
        const int corner[3] = { i, j, k };
        for (const auto& p : permutations)
        {
          // Walk from the corner nearest the centre outwards, one axis at a time.
          int step[3] = { 0, 0, 0 };
          std::array<int, 4> tet;
          for (int v = 0; v < 4; ++v)
          {
            if (v > 0)
              step[p[v - 1]] = 1;
            int c[3];
            for (int a = 0; a < 3; ++a)
            {
              const bool negative = 2 * corner[a] + 1 < n;
              c[a] = corner[a] + (negative ? 1 - step[a] : step[a]);
            }
            tet[v] = id(c[0], c[1], c[2]);
          }
          const auto& P = mesh.Points;
          if (voxeltet::SignedVolume(P[tet[0]], P[tet[1]], P[tet[2]], P[tet[3]]) < 0)
            std::swap(tet[2], tet[3]);
          mesh.Tets.push_back(tet);
          mesh.Material.push_back(0);
        }
      }
  return mesh;
}

double Factorial(int n)
{
  return n <= 1 ? 1.0 : n * Factorial(n - 1);
}

TEST(FemPoisson, QuadratureIsExactForBarycentricMonomialsUpToDegreeFive)
{
  // Mean of l0^a l1^b l2^c l3^d over a tet: 3! a! b! c! d! / (a + b + c + d + 3)!.
  const auto& rule = voxeltet::DegreeFiveTetRule();
  for (int a = 0; a <= 5; ++a)
    for (int b = 0; a + b <= 5; ++b)
      for (int c = 0; a + b + c <= 5; ++c)
        for (int d = 0; a + b + c + d <= 5; ++d)
        {
          double q = 0;
          for (const auto& p : rule)
            q += p.Weight * std::pow(p.Barycentric[0], a) * std::pow(p.Barycentric[1], b) *
                 std::pow(p.Barycentric[2], c) * std::pow(p.Barycentric[3], d);
          const double exact = 6.0 * Factorial(a) * Factorial(b) * Factorial(c) * Factorial(d) /
                               Factorial(a + b + c + d + 3);
          EXPECT_NEAR(q, exact, 1e-14) << a << b << c << d;
        }
}

TEST(FemPoisson, QuadratureIsNotExactAtDegreeSix)
{
  // The negative control: the rule has degree 5, not more.
  double q = 0;
  for (const auto& p : voxeltet::DegreeFiveTetRule())
    q += p.Weight * std::pow(p.Barycentric[0], 6);
  EXPECT_GT(std::abs(q - 6.0 * Factorial(6) / Factorial(9)), 1e-6);
}

TEST(FemPoisson, KuhnBallMeshesAreValid)
{
  for (int n : { 4, 8 })
  {
    const TetMesh mesh = KuhnBall(n, 1.0);
    const auto report = voxeltet::CheckTetMesh(mesh);
    EXPECT_TRUE(report.Valid()) << n << ": " << report.Summary();
    for (const auto& f : voxeltet::DomainBoundaryFaces(mesh))
      for (int v : f)
      {
        const Vec3& x = mesh.Points[v];
        EXPECT_NEAR(std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]), 1.0, 1e-12);
      }
  }
}

TEST(FemPoisson, L2ErrorDecreasesAtSecondOrderUnderRefinement)
{
  std::vector<double> errors;
  for (int n : { 6, 12, 24 })
  {
    voxeltet::PoissonParameters p;
    p.Radius = 1.0;
    const auto r = voxeltet::SolvePoisson(KuhnBall(n, 1.0), p);
    ASSERT_TRUE(r.Converged) << r.Message;
    EXPECT_LT(r.Residual, 1e-10);
    EXPECT_EQ(r.BoundaryVertices, static_cast<std::size_t>(6 * n * n + 2));
    errors.push_back(r.L2Error);
  }
  // Measured orders 1.930 (6 -> 12) and 1.978 (12 -> 24): build-bench/bin/TestFemPoisson,
  // 2026-12-14. The band excludes first order and the 3+ of a wrong quadrature.
  for (std::size_t k = 1; k < errors.size(); ++k)
  {
    const double order = std::log2(errors[k - 1] / errors[k]);
    EXPECT_GT(order, 1.8) << "refinement " << k;
    EXPECT_LT(order, 2.3) << "refinement " << k;
  }
}

TEST(FemPoisson, ScalesWithTheRadiusAsTheExactSolution)
{
  // u scales as R^2 and the L2 norm adds R^1.5: the relative error does not depend on R.
  voxeltet::PoissonParameters unit, large;
  unit.Radius = 1.0;
  large.Radius = 100.0;
  const auto a = voxeltet::SolvePoisson(KuhnBall(8, 1.0), unit);
  const auto b = voxeltet::SolvePoisson(KuhnBall(8, 100.0), large);
  EXPECT_NEAR(a.RelativeL2Error, b.RelativeL2Error, 1e-6 * a.RelativeL2Error);
  EXPECT_NEAR(b.L2Error, a.L2Error * std::pow(100.0, 3.5), 1e-6 * b.L2Error);
  EXPECT_LT(a.RelativeL2Error, 0.05);
}

TEST(FemPoisson, ExactBoundaryValuesMeasureTheInteriorAlone)
{
  // A ball of radius 0.9 against the exact solution of radius 1: with u = 0 on its boundary
  // the error is that of the wrong domain (u is 0.19 / 6 there); with the exact u there it is
  // the interior elements' own, second order, as on the unit ball.
  voxeltet::PoissonParameters zero, exact;
  zero.Radius = exact.Radius = 1.0;
  exact.ExactBoundaryValues = true;
  const TetMesh small = KuhnBall(8, 0.9);
  const auto a = voxeltet::SolvePoisson(small, zero);
  const auto b = voxeltet::SolvePoisson(small, exact);
  ASSERT_TRUE(a.Converged && b.Converged);
  EXPECT_GT(a.RelativeL2Error, 0.1);
  EXPECT_LT(b.RelativeL2Error, 0.05);
  // On the unit ball the boundary vertices lie on the sphere, where u = 0: the same solution.
  const auto c = voxeltet::SolvePoisson(KuhnBall(8, 1.0), zero);
  const auto d = voxeltet::SolvePoisson(KuhnBall(8, 1.0), exact);
  EXPECT_NEAR(c.L2Error, d.L2Error, 1e-6 * c.L2Error);
}

TEST(FemPoisson, AMeshWithoutInteriorVertexIsReported)
{
  TetMesh one;
  one.Points = { { 0, 0, 0 }, { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 } };
  one.Tets = { { 0, 1, 2, 3 } };
  one.Material = { 0 };
  const auto r = voxeltet::SolvePoisson(one, {});
  EXPECT_FALSE(r.Converged);
  EXPECT_EQ(r.Unknowns, 0u);
  EXPECT_FALSE(r.Message.empty());
}
} // namespace
