// The smooth sub-voxel surface of a label image (Documentation/Algorithm.md section 5.1): per
// material m, phi_m = the indicator of m's voxels (Outside: the background, the space beyond the
// image included) convolved with an isotropic Gaussian of standard deviation sigma (world
// units). The patch between a and b is {phi_a = phi_b}, a curve where several phi are equal.
// Nothing is stored per voxel: phi and its gradient are computed on demand, exactly (the voxel
// is a box, so its convolution is a product of differences of error functions), from the labels
// in a stencil of +-3.5 sigma around the point. Memory: the label grid only, whatever the
// number of labels. Smoothing moves a curved surface toward its concave side by sigma^2 times
// its mean curvature (to first order); for a patch that shift is undone from the curvature of
// the level set itself (from the Hessian, also exact), limited to sigma / 4.
#pragma once

#include "Surface/ImplicitSurface.h"

#include <vector>

namespace voxeltet
{
class SmoothLabelSurface : public ImplicitSurface
{
public:
  /// labels: kept by reference (must outlive this). sigma: in voxels; the Gaussian is
  /// isotropic in world units, sigma times the geometric mean of the spacings. Clamped to
  /// [0.1, 4] voxels and to the stencil's size along the finest axis.
  SmoothLabelSurface(const LabelGrid& labels, double sigma);

  /// The smoothed indicator of material m at world point p.
  double Indicator(std::int32_t m, const Vec3& p) const;
  /// The standard deviation of the Gaussian in world units.
  double Sigma() const { return this->SigmaWorld; }

  /// Largest number of voxels of the stencil along one axis.
  static constexpr int MaximumStencil = 64;

protected:
  void Evaluate(const std::int32_t* materials,
    int count,
    const Vec3& x,
    double* values,
    Vec3* gradients) const override;
  std::int32_t VoxelMaterial(int i, int j, int k) const override;
  bool CentreNeedsNoRaise(int i, int j, int k, std::int32_t label) const override;
  bool CentreMassNeedsNoRaise(int i, int j, int k, std::int32_t label) const override;

private:
  struct AxisWeights
  {
    int First = 0, Count = 0; // First: the stencil's first voxel minus floor(u)
    // weight of each voxel, its first and second derivatives (per world unit)
    double W[MaximumStencil], D[MaximumStencil], D2[MaximumStencil];
    // at the voxel boundaries (Count + 1): the normal cdf, pdf and t pdf (voxel n spans
    // boundaries n and n + 1), so that a run of voxels sums to a difference of two boundaries
    double Cdf[MaximumStencil + 1], Pdf[MaximumStencil + 1], TPdf[MaximumStencil + 1];
  };
  /// The weights along `axis` at coordinate x: the table of the voxel centres (Centre) when x is
  /// one, else computed into scratch. first: the stencil's first voxel.
  const AxisWeights& Weights(int axis, double x, AxisWeights& scratch, int& first) const;
  /// Adds the row (j, k) of the stencil (Outside beyond the grid) to the sums of the x weights
  /// (sx), their first and second derivatives (sdx, sxx) of each material: a run of one label
  /// sums to the difference of its two boundaries (the weights are cdf differences), a whole
  /// row to `whole`; inX: the row's x range is inside the grid. False when no voxel of the row
  /// has one of the materials. N: count when > 0 (Sum).
  template<int N>
  bool RowSums(const AxisWeights& wx,
    int first,
    bool inX,
    int j,
    int k,
    const std::int32_t* materials,
    int count,
    const double* whole,
    double* sx,
    double* sdx,
    double* sxx) const;
  /// Evaluate's sums over the stencil's rows, into values, gradients and (count 2) h, the
  /// Hessian of phi_0 - phi_1 (xx yy zz xy xz yz); N: count when > 0 (see the definition).
  template<int N>
  void Sum(const std::int32_t* materials,
    int count,
    const AxisWeights* const* w,
    const int* first,
    double* values,
    Vec3* gradients,
    double* h) const;
  /// For a patch: values[0] += the first-order curvature shift (h: the Hessian of
  /// phi_0 - phi_1 as xx yy zz xy xz yz) times |grad(phi_0 - phi_1)|.
  void Deblur(double* values, const Vec3* gradients, const double* h) const;

  const LabelGrid& Labels;
  // Per voxel: the length of its label's run along +x from it (the voxel included), at most
  // 255 (longer than any stencil): a row of the stencil is walked run by run.
  std::vector<std::uint8_t> RunLength;
  // Per axis, the weights at a voxel centre (the same for every centre: the centre corrections
  // evaluate there), First relative to the centre; Count 0 until the constructor made them.
  AxisWeights Centre[3];
  double SigmaWorld = 1.0;
  Vec3 SigmaVoxels{ 1, 1, 1 }; // per axis, in that axis's voxels
  int Block = 0; // CentreNeedsNoRaise: the half-width (voxels) of a block that proves it, 0: none
  // CentreMassNeedsNoRaise: per axis, the half-width (voxels) of the block it sums, and the mass
  // of a label around a centre that proves it.
  int MassBlock[3] = { 0, 0, 0 };
  double NoRaiseMass = 1.0;
};
} // namespace voxeltet
