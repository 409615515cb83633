// TriangulateSites (SiteTriangulation.h): duplicate sites separated (QuantizeSites,
// SeparateDuplicateSites), CGAL's Delaunay triangulation read into the CellComplex in a
// canonical order (ReadCells, Canonicalize, BuildStars), so the result does not depend on CGAL's
// internal order.
#include "Dual/SiteTriangulation.h"

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Delaunay_triangulation_cell_base_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_cell_base_with_info_3.h>
#include <CGAL/Triangulation_data_structure_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

namespace voxeltet
{
namespace dual
{
namespace
{
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Triangulation_vertex_base_with_info_3<int, Kernel>;
using CellBase = CGAL::Triangulation_cell_base_with_info_3<int,
  Kernel,
  CGAL::Delaunay_triangulation_cell_base_3<Kernel>>;
using Tds = CGAL::Triangulation_data_structure_3<VertexBase, CellBase>;
using Delaunay = CGAL::Delaunay_triangulation_3<Kernel, Tds>;

// The 12 even permutations of 4 slots: applying one keeps a tet's orientation.
constexpr int EvenPermutations[12][4] = { { 0, 1, 2, 3 },
  { 0, 2, 3, 1 },
  { 0, 3, 1, 2 },
  { 1, 0, 3, 2 },
  { 1, 2, 0, 3 },
  { 1, 3, 2, 0 },
  { 2, 0, 1, 3 },
  { 2, 1, 3, 0 },
  { 2, 3, 0, 1 },
  { 3, 0, 2, 1 },
  { 3, 1, 0, 2 },
  { 3, 2, 1, 0 } };

// Canonical slot order of a cell: the lexicographically smallest even permutation of its vertex
// ids, so that the output does not depend on CGAL's internal cell layout.
std::array<int, 4> CanonicalSlots(const std::array<int, 4>& v)
{
  int best = 0;
  for (int p = 1; p < 12; ++p)
  {
    const auto* a = EvenPermutations[p];
    const auto* b = EvenPermutations[best];
    if (std::lexicographical_compare(
          a, a + 4, b, b + 4, [&v](int x, int y) { return v[x] < v[y]; }))
    {
      best = p;
    }
  }
  return { EvenPermutations[best][0],
    EvenPermutations[best][1],
    EvenPermutations[best][2],
    EvenPermutations[best][3] };
}

std::array<int, 4> SortedIds(std::array<int, 4> v)
{
  std::sort(v.begin(), v.end());
  return v;
}

// Reads the CGAL cells (finite and infinite) into arrays with CGAL's slot order.
void ReadCells(Delaunay& dt,
  std::vector<std::array<int, 4>>& cells,
  std::vector<std::array<int, 4>>& neighbors)
{
  int index = 0;
  for (auto c = dt.all_cells_begin(); c != dt.all_cells_end(); ++c)
  {
    c->info() = index++;
  }
  cells.resize(index);
  neighbors.resize(index);
  for (auto c = dt.all_cells_begin(); c != dt.all_cells_end(); ++c)
  {
    for (int i = 0; i < 4; ++i)
    {
      const auto v = c->vertex(i);
      cells[c->info()][i] = dt.is_infinite(v) ? InfiniteVertex : v->info();
      neighbors[c->info()][i] = c->neighbor(i)->info();
    }
  }
}

// Sorts the cells by their vertex sets and puts each cell's slots in canonical order.
void Canonicalize(const std::vector<std::array<int, 4>>& cells,
  const std::vector<std::array<int, 4>>& neighbors,
  CellComplex& complex)
{
  const std::size_t n = cells.size();
  std::vector<std::array<int, 4>> keys(n);
  for (std::size_t c = 0; c < n; ++c)
  {
    keys[c] = SortedIds(cells[c]);
  }
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&keys](int a, int b) { return keys[a] < keys[b]; });
  std::vector<int> newIndex(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    newIndex[order[i]] = static_cast<int>(i);
  }
  complex.Cells.resize(n);
  complex.Neighbors.resize(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    const int old = order[i];
    const auto slots = CanonicalSlots(cells[old]);
    for (int s = 0; s < 4; ++s)
    {
      complex.Cells[i][s] = cells[old][slots[s]];
      complex.Neighbors[i][s] = newIndex[neighbors[old][slots[s]]];
    }
  }
}

void BuildStars(CellComplex& complex)
{
  const int nv = complex.NumberOfVertices();
  complex.StarOffsets.assign(nv + 1, 0);
  for (const auto& cell : complex.Cells)
  {
    for (int v : cell)
    {
      if (v >= 0)
      {
        ++complex.StarOffsets[v + 1];
      }
    }
  }
  std::partial_sum(
    complex.StarOffsets.begin(), complex.StarOffsets.end(), complex.StarOffsets.begin());
  complex.StarCells.resize(complex.StarOffsets[nv]);
  std::vector<int> fill(complex.StarOffsets.begin(), complex.StarOffsets.end() - 1);
  for (int c = 0; c < complex.NumberOfCells(); ++c)
  {
    for (int v : complex.Cells[c])
    {
      if (v >= 0)
      {
        complex.StarCells[fill[v]++] = c;
      }
    }
  }
}
} // namespace

void QuantizeSites(std::vector<Vec3>& points, double voxelSize)
{
  const double quantum = std::ldexp(1.0, std::ilogb(voxelSize) - 20); // exact power of two
  for (Vec3& p : points)
  {
    for (double& x : p)
    {
      // Beyond 2^52 quanta the coordinate is already coarser than the quantum.
      if (std::abs(x) < std::ldexp(quantum, 52))
      {
        x = std::round(x / quantum) * quantum;
      }
    }
  }
}

std::size_t SeparateDuplicateSites(std::vector<Vec3>& points, const std::vector<Vec3>& towards)
{
  std::size_t moved = 0;
  // A move can create a new coincidence in theory: repeat until none is left (a few rounds).
  for (int round = 0; round < 8; ++round)
  {
    std::vector<int> order(points.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(
      order.begin(), order.end(), [&points](int a, int b) { return points[a] < points[b]; });
    std::size_t movedThisRound = 0;
    for (std::size_t i = 1; i < order.size(); ++i)
    {
      const int p = order[i];
      if (points[p] != points[order[i - 1]])
      {
        continue;
      }
      // A quarter of the way to the fallback position (the cluster's centroid), or a fixed tiny
      // offset when the fallback is the same point; both keep the site inside its cluster. A
      // tiny step left the two vertices 1e-4 voxel apart: tets with a near-zero edge that the
      // optimizer cannot raise where it keeps the voxel faces (FitSurface off).
      Vec3 step{ 0, 0, 0 };
      double length = 0;
      for (int a = 0; a < 3; ++a)
      {
        step[a] = 0.25 * (towards[p][a] - points[p][a]);
        length += std::abs(step[a]);
      }
      const double scale =
        1e-9 * (1.0 + std::abs(points[p][0]) + std::abs(points[p][1]) + std::abs(points[p][2]));
      for (int a = 0; a < 3; ++a)
      {
        points[p][a] += length > scale ? step[a] : scale * (a + 1) * (round + 1);
      }
      ++movedThisRound;
    }
    moved += movedThisRound;
    if (movedThisRound == 0)
    {
      break;
    }
  }
  return moved;
}

bool TriangulateSites(const std::vector<Vec3>& points, CellComplex& complex, std::string& error)
{
  std::vector<std::pair<Kernel::Point_3, int>> input;
  input.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
  {
    input.emplace_back(
      Kernel::Point_3(points[i][0], points[i][1], points[i][2]), static_cast<int>(i));
  }
  Delaunay dt(input.begin(), input.end());
  if (dt.dimension() < 3)
  {
    error = "the sites do not span 3D (fewer than 4 sites, or all coplanar): no tetrahedron";
    return false;
  }
  if (dt.number_of_vertices() != points.size())
  {
    error = "two sites coincide: the triangulation would lose a vertex";
    return false;
  }
  std::vector<std::array<int, 4>> cells, neighbors;
  ReadCells(dt, cells, neighbors);
  complex.Points = points;
  Canonicalize(cells, neighbors, complex);
  BuildStars(complex);
  return true;
}
} // namespace dual
} // namespace voxeltet
