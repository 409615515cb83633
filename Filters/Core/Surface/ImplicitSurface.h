// The sub-voxel target surfaces of the optimizer (Documentation/Algorithm.md section 5.1): one
// smooth function per material, larger where the material is; the patch between materials a and
// b is {f_a = f_b}, the curve where materials meet is where all their functions are equal.
// The functions are corrected so that they order the materials at every voxel centre as its
// label does (a trilinear correction from the centres: the target flips no centre's label).
// Points are projected by Newton steps (Gauss-Newton, minimum norm, for curves) and accepted only
// in a cell of voxel centres where two of the materials meet (the clamp of ProjectOnto*).
#pragma once

#include "Flips/SurfaceTarget.h"

#include <cstdint>
#include <vector>

namespace voxeltet
{
class ImplicitSurface : public SurfaceTarget
{
public:
  /// geometry: the voxel grid the functions live on (world <-> grid coordinates).
  explicit ImplicitSurface(const GridGeometry& geometry);

  bool ProjectOntoPatch(std::int32_t a,
    std::int32_t b,
    const Vec3& p,
    double radius,
    Vec3& out) const override;
  bool ProjectOntoCurve(const std::vector<std::int32_t>& materials,
    const Vec3& p,
    double radius,
    Vec3& out) const override;

  /// f_a - f_b and its gradient (world units) at world point p: the signed "level" of the
  /// patch (a, b), positive on a's side. For tests and diagnosis.
  double PatchLevel(std::int32_t a, std::int32_t b, const Vec3& p, Vec3& gradient) const;

  const GridGeometry& Geometry() const { return this->Grid; }

  /// How much a centre's own material must exceed the others after the centre correction (the
  /// functions are indicator-like, of range [0, 1]).
  static constexpr double CentreMargin = 0.05;
  /// Up to this many materials in one evaluation (a curve or a corner).
  static constexpr int MaximumMaterials = 8;

protected:
  /// values[k] and gradients[k] (grid coordinates) of the functions of materials[k] at the
  /// grid point x. Thread-safe.
  virtual void Evaluate(const std::int32_t* materials,
    int count,
    const Vec3& x,
    double* values,
    Vec3* gradients) const = 0;
  /// The material of voxel (i, j, k): Outside beyond the grid.
  virtual std::int32_t VoxelMaterial(int i, int j, int k) const = 0;
  /// True when the functions order the materials at every voxel centre as the labels do by
  /// construction (then no centre correction is needed).
  virtual bool AgreesWithLabelsByConstruction() const { return false; }
  /// True when the centre of voxel (i, j, k), labelled `label`, provably needs no raise for
  /// any set of materials (then Corrected neither evaluates nor caches it): a cheap exact
  /// shortcut, never a guess.
  virtual bool CentreNeedsNoRaise(int, int, int, std::int32_t) const { return false; }
  /// The same for a centre that CentreNeedsNoRaise left and no cache holds: a slower test,
  /// still exact, asked before the centre is evaluated.
  virtual bool CentreMassNeedsNoRaise(int, int, int, std::int32_t) const { return false; }

private:
  /// The corrections of one cell of eight voxel centres (see Corrected).
  struct Cell
  {
    bool Valid = false;
    int Base[3] = { 0, 0, 0 };
    double Raise[8][MaximumMaterials]; // per corner, per material
  };
  /// Evaluate plus the centre correction: at a centre labelled with one of the materials, that
  /// material's function is raised (if needed) to exceed the others by Margin; between the
  /// centres the raises are interpolated trilinearly. cell: the last cell's raises (a cache).
  void Corrected(const std::int32_t* materials,
    int count,
    const Vec3& x,
    Cell& cell,
    double* values,
    Vec3* gradients) const;
  /// Corrected's raises of the cell whose lowest centre is base, into cell.Raise.
  void FillRaises(const std::int32_t* materials, int count, const int base[3], Cell& cell) const;
  /// Newton from p (grid) onto the set where the functions of `materials` are equal.
  bool Solve(const std::int32_t* materials, int count, const Vec3& p, double radius, Vec3& x) const;
  /// The clamp: x lies in a cell of eight voxel centres holding at least two of the materials.
  bool InTransitionCell(const std::int32_t* materials, int count, const Vec3& x) const;

  GridGeometry Grid;
  double MinimumSpacing = 1.0;
  std::uint64_t Serial; // identifies this surface in the per-thread cache of centre raises
};
} // namespace voxeltet
