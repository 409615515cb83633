// Tet meshes for the Flips tests and benchmark: the dual of a label grid through the core chain,
// a perturbed Kuhn grid (planar interface and boundary) and CGAL Delaunay triangulations of
// random points (deliberately bad meshes with slivers). Deterministic for a seed. A test
// fixture (Testing/Common, library voxeltet_test_fixtures), not part of voxeltet_core.
#pragma once

#include "Common/LabelGrid.h"
#include "Common/TetMesh.h"
#include "Dual/DualTetrahedralizer.h"
#include "Flips/FlipOptimizer.h"

#include <array>
#include <cstdint>
#include <functional>

namespace voxeltet
{
/// The cube [-1,1]^3 cut into n^3 cells of 6 Kuhn tets (n even); material 0 where x < 0,
/// 1 elsewhere. Vertices move by up to perturbation * cell size: interior ones freely,
/// the others only inside their plane(s) (x = 0 and the cube faces stay exactly flat).
TetMesh MakeKuhnGrid(int n, double perturbation, std::uint32_t seed);

/// Delaunay triangulation of n random points in the unit ball; material 1 for tets whose
/// centroid is within radius 0.5, 0 elsewhere.
TetMesh MakeDelaunayBall(int n, std::uint32_t seed);

/// Delaunay triangulation of n random points in [-1,1]^3 plus points on its faces (one
/// coordinate exactly +-1) and the corners, so that the boundary is exactly planar;
/// material 1 for tets whose centroid has x > 0.1, 0 elsewhere.
TetMesh MakeDelaunayCube(int n, std::uint32_t seed);

/// A label grid of dims voxels of unit size centred on the origin: label(x, y, z) at each voxel
/// centre, 0 the background.
LabelGrid MakeCentredGrid(const std::array<int, 3>& dims,
  const std::function<long long(double, double, double)>& label);

/// A label grid of dims unit voxels (origin 0): a rod along the unit axis from root, length long,
/// its radius tapering from rootRadius to endRadius, ending in the ball of its last section,
/// on a ball of ballRadius around root; label 1, 0 the background.
LabelGrid MakeTaperedRod(const std::array<int, 3>& dims,
  const Vec3& root,
  const Vec3& axis,
  double length,
  double rootRadius,
  double endRadius,
  double ballRadius);

/// The dual mesh of a label grid at n vertices: density -> clustering -> dual with default
/// parameters, one thread (the input of the optimizer tests on synthetic volumes).
DualResult MakeDualMesh(const LabelGrid& grid, int n);

/// The optimizer on a dual mesh of grid, with the dual's vertex classes (the chain's last
/// stage as the CLI runs it).
FlipOptimizerResult OptimiseDual(const DualResult& dual,
  const LabelGrid& grid,
  const FlipOptimizerParameters& p);
} // namespace voxeltet
