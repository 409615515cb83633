// The smooth sub-voxel surface of a label image (Documentation/Algorithm.md section 5.1): per
// material m, phi_m = the indicator of m's voxels (Outside: the background, the space beyond the
// image included) convolved with an isotropic Gaussian of standard deviation sigma (world
// units). The patch between a and b is {phi_a = phi_b}, a curve where several phi are equal.
// No phi is stored: phi and its gradient are computed on demand, exactly (the voxel is a box,
// so its convolution is a product of differences of error functions), from the labels in a
// stencil of +-3.5 sigma around the point. Memory: the label grid, a byte per voxel (the run
// lengths) and, where some label is thin, another (the levels below), whatever the number of
// labels. Smoothing moves a curved surface toward its concave side by sigma^2 times
// its mean curvature (to first order); for a patch that shift is undone from the curvature of
// the level set itself (from the Hessian, also exact), limited to sigma / 2.
// Thickness-adaptive scale: where a label is thinner along its normal than ThicknessPerSigma
// sigma (the smoothing would shrink it), sigma is lowered, down a ladder of Levels scales, to
// the largest at most a quarter of the thickness; the levels are dilated by one voxel and
// interpolated trilinearly between the centres (one byte per voxel, none when no centre is
// lowered).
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
  /// [0.1, 4] voxels and to the stencil's size along the finest axis. adaptive: lower sigma
  /// where a label is thin (see above); false: the one sigma everywhere. threads: for the scan
  /// of the thicknesses (the result does not depend on it).
  SmoothLabelSurface(const LabelGrid& labels, double sigma, bool adaptive = true, int threads = 1);

  /// The smoothed indicator of material m at world point p.
  double Indicator(std::int32_t m, const Vec3& p) const;
  /// The standard deviation of the Gaussian in world units (the largest, where not lowered).
  double Sigma() const { return this->SigmaWorld; }
  /// The local standard deviation (world units) at grid point x and its gradient; level: the
  /// ladder's level when uniform over x's cell of centres (or x is a centre), else -1.
  double SigmaAt(const Vec3& x, Vec3& gradient, int& level) const;
  /// The ladder's level of the centre (i, j, k) (0: the full sigma), clamped to the grid.
  int LevelOf(int i, int j, int k) const;
  /// The number of centres whose level is above 0 (after the dilation).
  std::size_t NumberOfLoweredCentres() const;

  /// Largest number of voxels of the stencil along one axis.
  static constexpr int MaximumStencil = 64;
  /// The scales of the ladder: sigma 2^(-l/2), l < Levels (not below 0.1 voxel): down to
  /// half the scale (JHU 2 mm N 20000 misclassified 0.66 % at a global half, 0.64 % at a
  /// quarter; the shapes' distances lose from the first step, BENCHMARKS.md session 20).
  static constexpr int Levels = 3;
  /// A label thinner than this many sigma along its normal gets the largest sigma of the
  /// ladder at most its thickness / ThicknessPerSigma: a square rod t = 4 sigma across keeps its
  /// faces within 0.06 sigma, one of 3 sigma loses 0.2 sigma, one of 2 sigma vanishes (the
  /// smoothed indicator below 1/2 everywhere).
  static constexpr double ThicknessPerSigma = 4.0;
  /// The deblurring's shift of a patch is at most this many sigma: the first-order shift
  /// sigma^2 H of a ball of radius 2 sigma. Rounder parts (a thin rod's end, an ear's apex) are
  /// where the Gaussian pulls the surface back the most; a quarter of sigma (until session 21)
  /// left the tail's apex 0.7 voxel short (Algorithm.md section 5.1).
  static constexpr double DeblurCap = 0.5;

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
  /// sigma: world units; level: its ladder's level, or -1 (no table).
  const AxisWeights& Weights(int axis,
    double x,
    double sigma,
    int level,
    AxisWeights& scratch,
    int& first) const;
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
    double perWorld,
    const double* whole,
    double* sx,
    double* sdx,
    double* sxx) const;
  /// Evaluate's sums over the stencil's rows, into values, gradients and (count 2) h, the
  /// Hessian of phi_0 - phi_1 (xx yy zz xy xz yz), and when not null lap, each material's
  /// Laplacian; N: count when > 0 (see the definition). sigma: world units.
  template<int N>
  void Sum(const std::int32_t* materials,
    int count,
    const AxisWeights* const* w,
    const int* first,
    double sigma,
    double* values,
    Vec3* gradients,
    double* h,
    double* lap) const;
  /// Evaluate at a given scale (world units; level: its ladder's level or -1); the gradients
  /// without the scale's own gradient.
  void EvaluateAt(const std::int32_t* materials,
    int count,
    const Vec3& x,
    double sigma,
    int level,
    double* values,
    Vec3* gradients,
    double* lap) const;
  /// For a patch: values[0] += the first-order curvature shift (h: the Hessian of
  /// phi_0 - phi_1 as xx yy zz xy xz yz) times |grad(phi_0 - phi_1)|.
  void Deblur(double* values, const Vec3* gradients, const double* h, double sigma) const;
  /// CentreMassNeedsNoRaise at the ladder's level.
  bool MassProvesNoRaise(int i, int j, int k, std::int32_t label, int level) const;
  /// The ladder's level of every centre (Level): for each centre with another label among its
  /// 26 neighbours, from its label's thickness along the lattice direction nearest to the
  /// label's normal there; then the largest level within one voxel.
  void ChooseLevels(int threads);
  /// ChooseLevels' level of one centre before the dilation; lengths: of Directions (world).
  int CentreLevel(int i, int j, int k, const double* lengths) const;
  /// ChooseLevels' dilation of Level.
  void DilateLevels();

  const LabelGrid& Labels;
  // Per voxel: the length of its label's run along +x from it (the voxel included), at most
  // 255 (longer than any stencil): a row of the stencil is walked run by run.
  std::vector<std::uint8_t> RunLength;
  // Per level and axis, the weights at a voxel centre (the same for every centre of a level:
  // the centre corrections evaluate there), First relative to the centre; Count 0 until the
  // constructor made them.
  AxisWeights Centre[Levels][3];
  double SigmaWorld = 1.0;
  double LevelSigma[Levels]; // world units, per level
  // Per voxel, its level (empty: all 0).
  std::vector<std::uint8_t> Level;
  int Block = 0; // CentreNeedsNoRaise: the half-width (voxels) of a block that proves it, 0: none
  // CentreMassNeedsNoRaise: per level and axis, the half-width (voxels) of the block it sums,
  // and the mass of a label around a centre that proves it.
  int MassBlock[Levels][3];
  double NoRaiseMass = 1.0;
};
} // namespace voxeltet
