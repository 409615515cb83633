// The 3-vector of the cores and its few operations (and the closest point of a triangle), in one
// place. Templates over the component type (double for Vec3, float for the medial axis' compact
// points); the products of Dot are taken in double. Each is the plain expression, component by
// component in order, so a result has the same bits as the same expression written out by hand.
#pragma once

#include <array>
#include <cmath>

namespace voxeltet
{
using Vec3 = std::array<double, 3>;

/// a - b.
template<typename T>
std::array<T, 3> Sub(const std::array<T, 3>& a, const std::array<T, 3>& b)
{
  return { a[0] - b[0], a[1] - b[1], a[2] - b[2] };
}

/// a x b.
template<typename T>
std::array<T, 3> Cross(const std::array<T, 3>& a, const std::array<T, 3>& b)
{
  return { a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0] };
}

/// a . b, in double.
template<typename T>
double Dot(const std::array<T, 3>& a, const std::array<T, 3>& b)
{
  return double(a[0]) * b[0] + double(a[1]) * b[1] + double(a[2]) * b[2];
}

/// |a|.
template<typename T>
double Norm(const std::array<T, 3>& a)
{
  return std::sqrt(Dot(a, a));
}

/// |a - b|.
template<typename T>
double Distance(const std::array<T, 3>& a, const std::array<T, 3>& b)
{
  return Norm(Sub(a, b));
}

/// |a - b|^2.
template<typename T>
double SquaredDistance(const std::array<T, 3>& a, const std::array<T, 3>& b)
{
  const std::array<T, 3> d = Sub(a, b);
  return Dot(d, d);
}

/// s a + b.
template<typename T>
std::array<T, 3> Axpy(T s, const std::array<T, 3>& a, const std::array<T, 3>& b)
{
  return { s * a[0] + b[0], s * a[1] + b[1], s * a[2] + b[2] };
}

/// a / |a|, or the zero vector for a zero a.
template<typename T>
std::array<T, 3> Normalized(const std::array<T, 3>& a)
{
  const T l = static_cast<T>(Norm(a));
  return l > 0 ? std::array<T, 3>{ a[0] / l, a[1] / l, a[2] / l } : std::array<T, 3>{ 0, 0, 0 };
}
/// The point of triangle (a, b, c) closest to p (Ericson, Real-Time Collision Detection 5.1.5).
inline Vec3 ClosestOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c)
{
  const Vec3 ab = Sub(b, a), ac = Sub(c, a), ap = Sub(p, a);
  const double d1 = Dot(ab, ap), d2 = Dot(ac, ap);
  if (d1 <= 0 && d2 <= 0)
  {
    return a;
  }
  const Vec3 bp = Sub(p, b);
  const double d3 = Dot(ab, bp), d4 = Dot(ac, bp);
  if (d3 >= 0 && d4 <= d3)
  {
    return b;
  }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0)
  {
    return Axpy(d1 / (d1 - d3), ab, a);
  }
  const Vec3 cp = Sub(p, c);
  const double d5 = Dot(ab, cp), d6 = Dot(ac, cp);
  if (d6 >= 0 && d5 <= d6)
  {
    return c;
  }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0)
  {
    return Axpy(d2 / (d2 - d6), ac, a);
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
  {
    return Axpy((d4 - d3) / ((d4 - d3) + (d5 - d6)), Sub(c, b), b);
  }
  const double denom = 1.0 / (va + vb + vc);
  return Axpy(vc * denom, ac, Axpy(vb * denom, ab, a));
}
} // namespace voxeltet
