// The sub-voxel surface of a grey-value image meshed with an iso-value (Documentation/Algorithm.md
// section 5.1): the trilinear iso-surface {g = IsoValue} of the grey values g at the voxel
// centres. The domain is material 0 (g >= IsoValue, the label grid of UseIsoValue), the rest
// Outside; only the patch (Outside, 0) exists. Beyond the image the grey value is taken as
// min(minimum, 2 IsoValue - maximum), so the surface closes at the image border.
#pragma once

#include "Surface/ImplicitSurface.h"

#include <vector>

namespace voxeltet
{
class GreyIsoSurface : public ImplicitSurface
{
public:
  /// values: one per voxel of geometry (i fastest), kept by reference (must outlive this).
  GreyIsoSurface(const GridGeometry& geometry, const std::vector<float>& values, double isoValue);

  /// The trilinear grey value at world point p.
  double Value(const Vec3& p) const;

protected:
  void Evaluate(const std::int32_t* materials,
    int count,
    const Vec3& x,
    double* values,
    Vec3* gradients) const override;
  std::int32_t VoxelMaterial(int i, int j, int k) const override;
  /// Trilinear interpolation reproduces the centre values: the sign at every centre is its label.
  bool AgreesWithLabelsByConstruction() const override { return true; }

private:
  double At(int i, int j, int k) const;
  /// Trilinear value and gradient (grid coordinates) at grid point x.
  double Trilinear(const Vec3& x, Vec3& gradient) const;

  const std::vector<float>& Values;
  double Iso = 0;
  double Beyond = 0; // the value beyond the image
};
} // namespace voxeltet
