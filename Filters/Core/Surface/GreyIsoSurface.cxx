// GreyIsoSurface (GreyIsoSurface.h): the trilinear interpolation of the grey values (Trilinear,
// Evaluate) behind the ImplicitSurface projections.
#include "Surface/GreyIsoSurface.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace voxeltet
{
GreyIsoSurface::GreyIsoSurface(const GridGeometry& geometry,
  const std::vector<float>& values,
  double isoValue)
  : ImplicitSurface(geometry)
  , Values(values)
  , Iso(isoValue)
{
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (float v : values)
  {
    lo = std::min(lo, static_cast<double>(v));
    hi = std::max(hi, static_cast<double>(v));
  }
  this->Beyond = values.empty() ? isoValue - 1.0 : std::min(lo, 2.0 * isoValue - hi);
  if (!(this->Beyond < isoValue))
  {
    this->Beyond = isoValue - 1.0; // a constant image: still below the iso-value
  }
}

double GreyIsoSurface::At(int i, int j, int k) const
{
  const auto& d = this->Geometry().Dims;
  if (i < 0 || j < 0 || k < 0 || i >= d[0] || j >= d[1] || k >= d[2])
  {
    return this->Beyond;
  }
  return this->Values[this->Geometry().Index(i, j, k)];
}

std::int32_t GreyIsoSurface::VoxelMaterial(int i, int j, int k) const
{
  return this->At(i, j, k) >= this->Iso ? 0 : Outside;
}

double GreyIsoSurface::Trilinear(const Vec3& x, Vec3& gradient) const
{
  int base[3];
  double f[3];
  for (int a = 0; a < 3; ++a)
  {
    const double u = x[a] / this->Geometry().Spacing[a];
    base[a] = static_cast<int>(std::floor(u));
    f[a] = u - base[a];
  }
  double c[2][2][2];
  for (int dk = 0; dk < 2; ++dk)
    for (int dj = 0; dj < 2; ++dj)
      for (int di = 0; di < 2; ++di)
        c[dk][dj][di] = this->At(base[0] + di, base[1] + dj, base[2] + dk);
  double value = 0;
  gradient = { 0, 0, 0 };
  for (int dk = 0; dk < 2; ++dk)
    for (int dj = 0; dj < 2; ++dj)
      for (int di = 0; di < 2; ++di)
      {
        const double wx = di ? f[0] : 1 - f[0], wy = dj ? f[1] : 1 - f[1],
                     wz = dk ? f[2] : 1 - f[2];
        const double v = c[dk][dj][di];
        value += wx * wy * wz * v;
        gradient[0] += (di ? 1 : -1) * wy * wz * v / this->Geometry().Spacing[0];
        gradient[1] += (dj ? 1 : -1) * wx * wz * v / this->Geometry().Spacing[1];
        gradient[2] += (dk ? 1 : -1) * wx * wy * v / this->Geometry().Spacing[2];
      }
  return value;
}

void GreyIsoSurface::Evaluate(const std::int32_t* materials,
  int count,
  const Vec3& x,
  double* values,
  Vec3* gradients) const
{
  Vec3 g;
  const double level = this->Trilinear(x, g) - this->Iso;
  for (int q = 0; q < count; ++q)
  {
    // Outside is the zero function: the patch (Outside, 0) is {g = IsoValue}. Other materials
    // do not exist here: a value far below every other, so no surface of theirs is found.
    values[q] = materials[q] == 0 ? level : (materials[q] == Outside ? 0.0 : -1e30);
    gradients[q] = materials[q] == 0 ? g : Vec3{ 0, 0, 0 };
  }
}

double GreyIsoSurface::Value(const Vec3& p) const
{
  Vec3 g;
  return this->Trilinear(this->Geometry().ToGrid(p), g);
}
} // namespace voxeltet
