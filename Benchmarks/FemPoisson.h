// The paper's FEM argument, measured: P1 finite elements for -Laplace(u) = 1 on a tet mesh with
// u = 0 (or the exact u, ExactBoundaryValues) on the boundary vertices, solved by
// Jacobi-preconditioned conjugate gradients, and the L2 error against the exact solution on a ball,
// u = (R^2 - r^2) / 6.
#pragma once

#include "Common/TetMesh.h"

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace voxeltet
{
struct PoissonParameters
{
  Vec3 Centre{ 0, 0, 0 };    // centre of the exact solution's ball (world coordinates)
  double Radius = 100.0;     // R of the exact solution (mm)
  double Tolerance = 1e-10;  // CG stop: |r| / |b| below this (Eigen's relative residual)
  int MaximumIterations = 0; // 0: 10 x the number of unknowns
  /// Boundary vertices take the exact solution's value instead of 0: the error then measures
  /// the interior elements alone, not the boundary's distance from the sphere (issue 13).
  bool ExactBoundaryValues = false;
};

struct PoissonResult
{
  std::size_t Unknowns = 0;         // interior vertices (the Dirichlet ones are eliminated)
  std::size_t BoundaryVertices = 0; // vertices of the domain-boundary faces, u = 0 there
  int Iterations = 0;               // CG iterations to reach the tolerance
  double Residual = 0;              // relative residual CG reached
  bool Converged = false;
  double L2Error = 0;         // || u_h - u ||_L2 over the mesh (units of u times mm^1.5)
  double RelativeL2Error = 0; // L2Error / || u ||_L2
  std::string Message;        // why it failed, when Converged is false
};

/// Assembles and solves the P1 system on the mesh (all materials are one domain; tets must be
/// positively oriented). Boundary vertices: those of faces that belong to a single tet.
PoissonResult SolvePoisson(const TetMesh& mesh, const PoissonParameters& parameters);

/// A quadrature point of the tetrahedron: barycentric coordinates and weight (weights sum to
/// 1, so a rule gives the mean value; multiply by the volume).
struct TetQuadraturePoint
{
  std::array<double, 4> Barycentric;
  double Weight;
};
/// The Grundmann-Moeller rule of degree 5 (15 points, one negative weight): exact for the
/// degree-4 integrand (u_h - u)^2 of a quadratic u.
const std::vector<TetQuadraturePoint>& DegreeFiveTetRule();
} // namespace voxeltet
