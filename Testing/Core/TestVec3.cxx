// Common/Vec3.h: each helper is the plain expression, component by component, so replacing a
// hand-written expression by it keeps the bits (the cores rely on that for their hashes).
#include "Common/Vec3.h"

#include <gtest/gtest.h>

using namespace voxeltet;

namespace
{
const Vec3 A{ 0.1, -2.7, 3.3 };
const Vec3 B{ 1.0 / 3.0, 5.5e-3, -7.25 };
}

TEST(Vec3, HelpersAreTheHandWrittenExpressionsBitForBit)
{
  const Vec3 d{ A[0] - B[0], A[1] - B[1], A[2] - B[2] };
  EXPECT_EQ(Sub(A, B), d);
  EXPECT_EQ(Cross(A, B),
    (Vec3{ A[1] * B[2] - A[2] * B[1], A[2] * B[0] - A[0] * B[2], A[0] * B[1] - A[1] * B[0] }));
  EXPECT_EQ(Dot(A, B), A[0] * B[0] + A[1] * B[1] + A[2] * B[2]);
  EXPECT_EQ(SquaredDistance(A, B), d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  EXPECT_EQ(Distance(A, B), std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]));
  EXPECT_EQ(Axpy(0.75, A, B), (Vec3{ 0.75 * A[0] + B[0], 0.75 * A[1] + B[1], 0.75 * A[2] + B[2] }));
  const double l = std::sqrt(A[0] * A[0] + A[1] * A[1] + A[2] * A[2]);
  EXPECT_EQ(Normalized(A), (Vec3{ A[0] / l, A[1] / l, A[2] / l }));
}

TEST(Vec3, NormalizedZeroIsZeroAndFloatPointsWork)
{
  EXPECT_EQ(Normalized(Vec3{ 0, 0, 0 }), (Vec3{ 0, 0, 0 }));
  const std::array<float, 3> p{ 1.0f, 2.0f, 2.0f }, q{ 0.0f, 0.0f, 0.0f };
  EXPECT_EQ(Norm(p), 3.0);
  EXPECT_EQ(SquaredDistance(p, q), 9.0);
  EXPECT_FLOAT_EQ(Normalized(p)[2], 2.0f / 3.0f);
}
