// The smooth sub-voxel surface of a label image (Documentation/Algorithm.md section 5.1): per
// material m, phi_m = the indicator of m's voxels (Outside: the background, the space beyond the
// image included) convolved with an isotropic Gaussian of standard deviation sigma (world
// units). The patch between a and b is {phi_a = phi_b}, a curve where several phi are equal.
// Nothing is stored per voxel: phi and its gradient are computed on demand, exactly (the voxel
// is a box, so its convolution is a product of differences of error functions), from the labels
// in a stencil of +-3.5 sigma around the point. Memory: the label grid only, whatever the
// number of labels. Smoothing moves a curved surface toward its concave side by sigma^2 times
// its mean curvature (to first order); for a patch that shift is undone from the curvature of
// the level set of a coarser Gaussian (CurvatureScale x sigma; from its Hessian, also exact;
// the fine one's where the coarse zero level is over sigma / 2 away), limited to sigma / 4: at
// sigma's own scale the level set still has the terraces' curvature.
#pragma once

#include "Surface/ImplicitSurface.h"

#include <memory>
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
  /// The deblurring's curvature is that of the level set of phi_a - phi_b smoothed by this
  /// many times sigma (Documentation/Algorithm.md section 5.1).
  static constexpr double CurvatureScale = 2.0;
  /// The coarse Gaussian's stencil reaches this many of its standard deviations (the fine
  /// one's 3.5), and its curvature is sampled at every CoarseStride-th voxel centre along each
  /// axis and interpolated trilinearly between them (Algorithm.md section 5.1).
  static constexpr double CoarseReach = 2.5;
  static constexpr int CoarseStride = 3;

protected:
  void Evaluate(const std::int32_t* materials,
    int count,
    const Vec3& x,
    double* values,
    Vec3* gradients) const override;
  std::int32_t VoxelMaterial(int i, int j, int k) const override;
  bool CentreNeedsNoRaise(int i, int j, int k, std::int32_t label) const override;

private:
  /// The coarse companion of Deblur: sigma in world units (not clamped to 4 voxels), the run
  /// lengths shared with the fine surface.
  SmoothLabelSurface(const LabelGrid& labels,
    double sigmaWorld,
    std::shared_ptr<const std::vector<std::uint8_t>> runLength);
  /// Sets the Gaussian (world units) and the centre tables.
  void SetSigma(double world);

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
  /// Evaluate's sums over the stencil's rows, into values, gradients and (count 2, h not null)
  /// h, the Hessian of phi_0 - phi_1 (xx yy zz xy xz yz); N: count when > 0 (see the
  /// definition).
  template<int N>
  void Sum(const std::int32_t* materials,
    int count,
    const AxisWeights* const* w,
    const int* first,
    double* values,
    Vec3* gradients,
    double* h) const;
  /// The coarse surface's level set at a voxel centre, for the patch (materials[0],
  /// materials[1]): the sum of its principal curvatures (NaN where its gradient vanishes) and
  /// the first-order signed distance to its zero level (world units).
  struct CoarseSample
  {
    double Curvature = 0, Distance = 0;
  };
  CoarseSample CoarseAt(const std::int32_t* materials, int i, int j, int k) const;
  /// For a patch at grid point x: values[0] += the first-order curvature shift times
  /// |grad(phi_0 - phi_1)|, the curvature that of the coarse surface's level set interpolated
  /// trilinearly from the centres of x's cell (blended into the fine one's, from hf its
  /// Hessian, where the coarse zero level is far).
  void Deblur(const std::int32_t* materials,
    const Vec3& x,
    double* values,
    const Vec3* gradients,
    const double* hf) const;

  const LabelGrid& Labels;
  // Per voxel: the length of its label's run along +x from it (the voxel included), at most
  // 255 (longer than any stencil): a row of the stencil is walked run by run.
  std::shared_ptr<const std::vector<std::uint8_t>> RunLength;
  // Per axis, the weights at a voxel centre (the same for every centre: the centre corrections
  // evaluate there), First relative to the centre; Count 0 until the constructor made them.
  AxisWeights Centre[3];
  double SigmaWorld = 1.0;
  Vec3 SigmaVoxels{ 1, 1, 1 }; // per axis, in that axis's voxels
  double ReachSigmas = 3.5;    // the stencil's half-width in standard deviations
  // The Gaussian of CurvatureScale x sigma whose level sets give the deblurring's curvature
  // (null in the coarse surface itself).
  std::unique_ptr<const SmoothLabelSurface> Coarse;
  int Block = 0; // CentreNeedsNoRaise: the half-width (voxels) of a block that proves it, 0: none
};
} // namespace voxeltet
