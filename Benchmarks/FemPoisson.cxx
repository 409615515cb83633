#include "FemPoisson.h"

#include "MeshMeasures.h"

#include "Common/TetQuality.h"

#include <Eigen/Dense>
#include <Eigen/IterativeLinearSolvers>
#include <Eigen/Sparse>

#include <algorithm>
#include <cmath>

namespace voxeltet
{
namespace
{
using Triplets = std::vector<Eigen::Triplet<double>>;

double Factorial(int n)
{
  double f = 1;
  for (int k = 2; k <= n; ++k)
  {
    f *= k;
  }
  return f;
}

/// All (b0..b3) >= 0 with b0 + b1 + b2 + b3 = total, in lexicographic order.
std::vector<std::array<int, 4>> Compositions(int total)
{
  std::vector<std::array<int, 4>> out;
  for (int a = 0; a <= total; ++a)
    for (int b = 0; a + b <= total; ++b)
      for (int c = 0; a + b + c <= total; ++c)
      {
        out.push_back({ a, b, c, total - a - b - c });
      }
  return out;
}

/// Grundmann & Moeller 1978, degree d = 2s + 1 on the n-simplex (n = 3), normalised to sum 1.
std::vector<TetQuadraturePoint> GrundmannMoeller(int s)
{
  const int n = 3, d = 2 * s + 1;
  std::vector<TetQuadraturePoint> rule;
  double sum = 0;
  for (int i = 0; i <= s; ++i)
  {
    const double denominator = d + n - 2 * i;
    const double w =
      (i % 2 ? -1.0 : 1.0) * std::pow(denominator, d) / (Factorial(i) * Factorial(d + n - i));
    for (const auto& beta : Compositions(s - i))
    {
      TetQuadraturePoint q;
      for (int j = 0; j < 4; ++j)
      {
        q.Barycentric[j] = (2.0 * beta[j] + 1.0) / denominator;
      }
      q.Weight = w;
      rule.push_back(q);
      sum += w;
    }
  }
  for (auto& q : rule)
  {
    q.Weight /= sum;
  }
  return rule;
}

/// Vertices of the domain-boundary faces: the Dirichlet vertices.
std::vector<char> BoundaryVertexFlags(const TetMesh& mesh)
{
  std::vector<char> boundary(mesh.Points.size(), 0);
  for (const auto& f : DomainBoundaryFaces(mesh))
    for (int v : f)
    {
      boundary[v] = 1;
    }
  return boundary;
}

/// Gradients of the four barycentric functions of a tet (rows of the inverse Jacobian).
std::array<Eigen::Vector3d, 4> BarycentricGradients(const TetMesh& mesh,
  const std::array<int, 4>& t)
{
  Eigen::Matrix3d J;
  const Vec3& p0 = mesh.Points[t[0]];
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r)
    {
      J(r, c) = mesh.Points[t[c + 1]][r] - p0[r];
    }
  const Eigen::Matrix3d inv = J.inverse();
  std::array<Eigen::Vector3d, 4> g;
  for (int k = 0; k < 3; ++k)
  {
    g[k + 1] = inv.row(k).transpose();
  }
  g[0] = -(g[1] + g[2] + g[3]);
  return g;
}

/// Stiffness triplets (interior-interior only) and load vector b_i = sum of V/4, less the
/// stiffness times the known values (known[v], boundary vertices) of the Dirichlet vertices.
void Assemble(const TetMesh& mesh,
  const std::vector<int>& unknown,
  const std::vector<double>& known,
  Triplets& triplets,
  Eigen::VectorXd& b)
{
  for (const auto& t : mesh.Tets)
  {
    const auto& P = mesh.Points;
    const double V = SignedVolume(P[t[0]], P[t[1]], P[t[2]], P[t[3]]);
    const auto g = BarycentricGradients(mesh, t);
    for (int a = 0; a < 4; ++a)
    {
      const int ia = unknown[t[a]];
      if (ia < 0)
      {
        continue;
      }
      b[ia] += V / 4.0;
      for (int c = 0; c < 4; ++c)
        if (unknown[t[c]] >= 0)
        {
          triplets.emplace_back(ia, unknown[t[c]], V * g[a].dot(g[c]));
        }
        else
        {
          b[ia] -= V * g[a].dot(g[c]) * known[t[c]];
        }
    }
  }
}

double Exact(const PoissonParameters& p, const Vec3& x)
{
  double r2 = 0;
  for (int a = 0; a < 3; ++a)
  {
    r2 += (x[a] - p.Centre[a]) * (x[a] - p.Centre[a]);
  }
  return (p.Radius * p.Radius - r2) / 6.0;
}

/// || u_h - u ||^2 and || u ||^2 by the degree-5 rule on every tet.
void L2Errors(const TetMesh& mesh,
  const std::vector<double>& uh,
  const PoissonParameters& p,
  double& error2,
  double& norm2)
{
  error2 = norm2 = 0;
  const auto& rule = DegreeFiveTetRule();
  for (const auto& t : mesh.Tets)
  {
    const auto& P = mesh.Points;
    const double V = SignedVolume(P[t[0]], P[t[1]], P[t[2]], P[t[3]]);
    double e2 = 0, n2 = 0;
    for (const auto& q : rule)
    {
      Vec3 x{ 0, 0, 0 };
      double u = 0;
      for (int k = 0; k < 4; ++k)
      {
        for (int a = 0; a < 3; ++a)
        {
          x[a] += q.Barycentric[k] * P[t[k]][a];
        }
        u += q.Barycentric[k] * uh[t[k]];
      }
      const double exact = Exact(p, x);
      e2 += q.Weight * (u - exact) * (u - exact);
      n2 += q.Weight * exact * exact;
    }
    error2 += V * e2;
    norm2 += V * n2;
  }
}
} // namespace

const std::vector<TetQuadraturePoint>& DegreeFiveTetRule()
{
  static const std::vector<TetQuadraturePoint> rule = GrundmannMoeller(2);
  return rule;
}

PoissonResult SolvePoisson(const TetMesh& mesh, const PoissonParameters& parameters)
{
  PoissonResult result;
  const std::vector<char> boundary = BoundaryVertexFlags(mesh);
  std::vector<int> unknown(mesh.Points.size(), -1);
  int n = 0;
  for (std::size_t v = 0; v < boundary.size(); ++v)
  {
    if (boundary[v])
    {
      ++result.BoundaryVertices;
    }
    else
    {
      unknown[v] = n++;
    }
  }
  result.Unknowns = static_cast<std::size_t>(n);
  if (n == 0)
  {
    result.Message = "the mesh has no interior vertex";
    return result;
  }
  std::vector<double> known(mesh.Points.size(), 0.0);
  for (std::size_t v = 0; v < known.size() && parameters.ExactBoundaryValues; ++v)
  {
    known[v] = boundary[v] ? Exact(parameters, mesh.Points[v]) : 0.0;
  }
  Triplets triplets;
  Eigen::VectorXd b = Eigen::VectorXd::Zero(n);
  Assemble(mesh, unknown, known, triplets, b);
  Eigen::SparseMatrix<double> A(n, n);
  A.setFromTriplets(triplets.begin(), triplets.end());
  // Jacobi (diagonal) preconditioning: its iteration count follows the conditioning that the
  // element shapes give the matrix, which is the paper's argument; the same for every mesh.
  Eigen::ConjugateGradient<Eigen::SparseMatrix<double>,
    Eigen::Lower | Eigen::Upper,
    Eigen::DiagonalPreconditioner<double>>
    cg;
  cg.setTolerance(parameters.Tolerance);
  cg.setMaxIterations(parameters.MaximumIterations > 0 ? parameters.MaximumIterations : 10 * n);
  cg.compute(A);
  const Eigen::VectorXd x = cg.solve(b);
  result.Iterations = static_cast<int>(cg.iterations());
  result.Residual = cg.error();
  result.Converged = cg.info() == Eigen::Success;
  if (!result.Converged)
  {
    result.Message = "CG did not reach the tolerance";
  }
  std::vector<double> uh(mesh.Points.size(), 0.0);
  for (std::size_t v = 0; v < uh.size(); ++v)
  {
    uh[v] = unknown[v] >= 0 ? x[unknown[v]] : known[v];
  }
  double error2 = 0, norm2 = 0;
  L2Errors(mesh, uh, parameters, error2, norm2);
  result.L2Error = std::sqrt(error2);
  result.RelativeL2Error = norm2 > 0 ? std::sqrt(error2 / norm2) : 0;
  return result;
}
} // namespace voxeltet
