// BalanceMaterialVolumes (VolumeBalance.h): the least-squares volume correction of the surface.
#include "Flips/VolumeBalance.h"

#include "Common/Vec3.h"
#include "Flips/SurfaceFitting.h"
#include "Flips/TetTopology.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace voxeltet
{
namespace
{
/// Tet vertex orders, each an even permutation with vertex i first: for a positive tet
/// (a, b, c, d) in that order, the gradient of the volume at a is (d - b) x (c - b) / 6.
constexpr int FirstOf[4][4] = { { 0, 1, 2, 3 }, { 1, 0, 3, 2 }, { 2, 3, 0, 1 }, { 3, 2, 1, 0 } };

/// The gradient of tet t's volume with respect to its vertex at index i.
Vec3 VolumeGradient(const TetTopology& topo, int t, int i)
{
  const auto& tet = topo.Tet(t);
  const Vec3& b = topo.Point(tet[FirstOf[i][1]]);
  const Vec3& c = topo.Point(tet[FirstOf[i][2]]);
  const Vec3& d = topo.Point(tet[FirstOf[i][3]]);
  const Vec3 g = Cross(Sub(d, b), Sub(c, b));
  return { g[0] / 6, g[1] / 6, g[2] / 6 };
}

/// The volume of each material index (0 .. count - 1) of the alive tets.
std::vector<double> MaterialVolumes(const TetTopology& topo, std::size_t count)
{
  std::vector<double> volume(count, 0.0);
  for (int t = 0; t < topo.NumberOfSlots(); ++t)
  {
    const std::int32_t m = topo.Material(t);
    if (topo.Alive(t) && m >= 0 && static_cast<std::size_t>(m) < count)
    {
      volume[m] += topo.Volume(t);
    }
  }
  return volume;
}

/// One material's gradient at one vertex (Material: the index among the balanced ones).
struct Gradient
{
  int Vertex;
  int Material;
  Vec3 G;
};

/// The gradients of the balanced materials (column[m] >= 0) at the movable vertices, in vertex
/// order and, per vertex, in material order.
std::vector<Gradient> Gradients(const TetTopology& topo,
  const std::vector<int>& column,
  const std::vector<std::uint8_t>& classes)
{
  std::vector<Gradient> all, star;
  for (int v = 0; v < topo.NumberOfPoints(); ++v)
  {
    if (v >= static_cast<int>(classes.size()) || classes[v] == 0)
    {
      continue;
    }
    star.clear();
    for (int t : topo.VertexTets(v))
    {
      const std::int32_t m = topo.Material(t);
      const int c = m >= 0 && static_cast<std::size_t>(m) < column.size() ? column[m] : -1;
      if (c < 0)
      {
        continue;
      }
      const Vec3 g = VolumeGradient(topo, t, topo.IndexOf(t, v));
      auto it =
        std::find_if(star.begin(), star.end(), [c](const Gradient& e) { return e.Material == c; });
      if (it == star.end())
      {
        star.push_back({ v, c, g });
      }
      else
      {
        it->G = { it->G[0] + g[0], it->G[1] + g[1], it->G[2] + g[2] };
      }
    }
    std::sort(star.begin(),
      star.end(),
      [](const Gradient& x, const Gradient& y) { return x.Material < y.Material; });
    all.insert(all.end(), star.begin(), star.end());
  }
  return all;
}

/// The sparse symmetric matrix M_mn = sum_v G_v^m . G_v^n (compressed rows).
struct SparseMatrix
{
  std::vector<std::size_t> Start; // row r: entries Start[r] .. Start[r + 1]
  std::vector<int> Column;
  std::vector<double> Value;

  void Multiply(const std::vector<double>& x, std::vector<double>& y) const
  {
    for (std::size_t r = 0; r + 1 < this->Start.size(); ++r)
    {
      double s = 0;
      for (std::size_t e = this->Start[r]; e < this->Start[r + 1]; ++e)
        s += this->Value[e] * x[this->Column[e]];
      y[r] = s;
    }
  }
};

SparseMatrix GramMatrix(const std::vector<Gradient>& gradients, int size)
{
  struct Triplet
  {
    int Row, Column;
    double Value;
  };
  std::vector<Triplet> entries;
  for (std::size_t first = 0; first < gradients.size();)
  {
    std::size_t last = first;
    while (last < gradients.size() && gradients[last].Vertex == gradients[first].Vertex)
      ++last;
    for (std::size_t i = first; i < last; ++i)
      for (std::size_t j = first; j < last; ++j)
        entries.push_back(
          { gradients[i].Material, gradients[j].Material, Dot(gradients[i].G, gradients[j].G) });
    first = last;
  }
  // A stable sort: the sums below add each entry's terms in vertex order, whatever the sort.
  std::stable_sort(entries.begin(),
    entries.end(),
    [](const Triplet& a, const Triplet& b)
    { return a.Row != b.Row ? a.Row < b.Row : a.Column < b.Column; });
  SparseMatrix m;
  m.Start.assign(size + 1, 0);
  for (std::size_t e = 0; e < entries.size(); ++e)
  {
    const bool same = !m.Column.empty() && e > 0 && entries[e - 1].Row == entries[e].Row &&
                      entries[e - 1].Column == entries[e].Column;
    if (same)
    {
      m.Value.back() += entries[e].Value;
      continue;
    }
    m.Column.push_back(entries[e].Column);
    m.Value.push_back(entries[e].Value);
    m.Start[entries[e].Row + 1] = m.Column.size();
  }
  for (int r = 0; r < size; ++r)
    m.Start[r + 1] = std::max(m.Start[r + 1], m.Start[r]);
  return m;
}

/// Solves M x = b by conjugate gradients with a Jacobi preconditioner; rows with a zero
/// diagonal (a material no movable vertex bounds) keep x = 0.
std::vector<double> Solve(const SparseMatrix& m, const std::vector<double>& b)
{
  const std::size_t n = b.size();
  std::vector<double> diagonal(n, 0.0), x(n, 0.0), r = b, z(n), p(n), q(n);
  double largest = 0;
  for (std::size_t row = 0; row < n; ++row)
    for (std::size_t e = m.Start[row]; e < m.Start[row + 1]; ++e)
      if (m.Column[e] == static_cast<int>(row))
        diagonal[row] = m.Value[e];
  for (double d : diagonal)
    largest = std::max(largest, d);
  for (std::size_t row = 0; row < n; ++row)
    if (!(diagonal[row] > 1e-12 * largest))
      r[row] = 0; // no movable vertex: its equation is dropped
  const auto dot = [](const std::vector<double>& a, const std::vector<double>& c)
  {
    double s = 0;
    for (std::size_t i = 0; i < a.size(); ++i)
      s += a[i] * c[i];
    return s;
  };
  const auto precondition = [&](const std::vector<double>& in, std::vector<double>& out)
  {
    for (std::size_t i = 0; i < n; ++i)
      out[i] = diagonal[i] > 1e-12 * largest ? in[i] / diagonal[i] : 0.0;
  };
  precondition(r, z);
  p = z;
  double rz = dot(r, z);
  const double stop = 1e-24 * dot(b, b);
  for (std::size_t iteration = 0; iteration < 4 * n + 20 && dot(r, r) > stop; ++iteration)
  {
    m.Multiply(p, q);
    for (std::size_t i = 0; i < n; ++i)
      q[i] = diagonal[i] > 1e-12 * largest ? q[i] : 0.0;
    const double pq = dot(p, q);
    if (!(pq > 0))
    {
      break; // the semi-definite direction: nothing more to gain
    }
    const double alpha = rz / pq;
    for (std::size_t i = 0; i < n; ++i)
    {
      x[i] += alpha * p[i];
      r[i] -= alpha * q[i];
    }
    precondition(r, z);
    const double next = dot(r, z);
    for (std::size_t i = 0; i < n; ++i)
      p[i] = z[i] + next / rz * p[i];
    rz = next;
  }
  return x;
}

double MedianError(const std::vector<double>& volume,
  const std::vector<double>& targets,
  const std::vector<int>& balanced)
{
  std::vector<double> e;
  for (int m : balanced)
    e.push_back(std::abs(volume[m] - targets[m]) / targets[m]);
  if (e.empty())
  {
    return 0;
  }
  std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
  return e[e.size() / 2];
}

/// v's goal: its displacement sum_m phi_m G_v^m, within `radius` of where it started.
Vec3 Goal(const TetTopology& topo,
  const std::vector<Gradient>& gradients,
  std::size_t first,
  std::size_t last,
  const std::vector<double>& phi,
  const Vec3& start,
  double radius)
{
  const int v = gradients[first].Vertex;
  Vec3 goal = topo.Point(v);
  for (std::size_t i = first; i < last; ++i)
    goal = Axpy(phi[gradients[i].Material], gradients[i].G, goal);
  const Vec3 away = Sub(goal, start);
  const double length = Norm(away);
  return length > radius ? Axpy(radius / length, away, start) : goal;
}
/// One round's moves: each vertex of gradients, in order, toward its Goal with the fit's
/// guarded move; the moved vertices (and the free ones relaxed with them) appended to moved.
/// Returns the number of vertices moved.
std::size_t MoveToGoals(TetTopology& topo,
  const std::vector<Gradient>& gradients,
  const std::vector<double>& phi,
  const std::vector<Vec3>& start,
  const SurfaceFittingParameters& move,
  double radius,
  std::vector<int>& moved)
{
  std::size_t moves = 0;
  std::vector<int> relaxed;
  for (std::size_t first = 0; first < gradients.size();)
  {
    std::size_t last = first;
    while (last < gradients.size() && gradients[last].Vertex == gradients[first].Vertex)
      ++last;
    const int v = gradients[first].Vertex;
    const Vec3 goal = Goal(topo, gradients, first, last, phi, start[v], radius);
    first = last;
    if (SquaredDistance(goal, topo.Point(v)) <= 1e-18 * radius * radius ||
        MoveSurfaceVertex(topo, move, v, goal, relaxed) < 0)
    {
      continue;
    }
    ++moves;
    moved.push_back(v);
    moved.insert(moved.end(), relaxed.begin(), relaxed.end());
  }
  return moves;
}
} // namespace

VolumeBalanceResult BalanceMaterialVolumes(TetTopology& topo,
  const std::vector<double>& targets,
  const std::vector<std::uint8_t>& classes,
  const VolumeBalanceParameters& parameters)
{
  VolumeBalanceResult result;
  std::vector<double> volume = MaterialVolumes(topo, targets.size());
  std::vector<int> column(targets.size(), -1), balanced;
  for (std::size_t m = 0; m < targets.size(); ++m)
  {
    if (targets[m] > 0 && volume[m] > 0)
    {
      column[m] = static_cast<int>(balanced.size());
      balanced.push_back(static_cast<int>(m));
    }
  }
  result.ErrorBefore = result.ErrorAfter = MedianError(volume, targets, balanced);
  if (balanced.empty() || !(parameters.MaximumOffset > 0))
  {
    return result;
  }
  std::vector<Vec3> start(topo.NumberOfPoints());
  for (int v = 0; v < topo.NumberOfPoints(); ++v)
    start[v] = topo.Point(v);
  SurfaceFittingParameters move;
  move.Measure = parameters.Measure;
  move.Floor = parameters.Floor;
  for (int round = 0; round < parameters.Rounds; ++round)
  {
    // Each material is brought to the nearer edge of its band target (1 +- Tolerance); one
    // within the band keeps its volume (deficit 0).
    std::vector<double> deficit(balanced.size());
    double worst = 0;
    for (std::size_t c = 0; c < balanced.size(); ++c)
    {
      const double target = targets[balanced[c]], off = target - volume[balanced[c]];
      const double excess = std::abs(off) - parameters.Tolerance * target;
      deficit[c] = excess > 0 ? std::copysign(excess, off) : 0.0;
      worst = std::max(worst, excess / target);
    }
    if (worst <= 1e-4)
    {
      break;
    }
    result.Rounds = round + 1;
    const std::vector<Gradient> gradients = Gradients(topo, column, classes);
    const std::vector<double> phi =
      Solve(GramMatrix(gradients, static_cast<int>(balanced.size())), deficit);
    const std::size_t moves =
      MoveToGoals(topo, gradients, phi, start, move, parameters.MaximumOffset, result.Moved);
    volume = MaterialVolumes(topo, targets.size());
    if (moves == 0)
    {
      break;
    }
  }
  result.ErrorAfter = MedianError(volume, targets, balanced);
  std::sort(result.Moved.begin(), result.Moved.end());
  result.Moved.erase(std::unique(result.Moved.begin(), result.Moved.end()), result.Moved.end());
  for (int v : result.Moved)
    for (int t : topo.VertexTets(v))
      result.Touched.insert(result.Touched.end(), topo.Tet(t).begin(), topo.Tet(t).end());
  std::sort(result.Touched.begin(), result.Touched.end());
  result.Touched.erase(
    std::unique(result.Touched.begin(), result.Touched.end()), result.Touched.end());
  return result;
}
} // namespace voxeltet
