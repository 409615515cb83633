// SmoothLabelSurface's thickness-adaptive scale (SmoothLabelSurface.h, Algorithm.md section
// 5.1): the ladder's level of each voxel centre from its label's thickness (ChooseLevels,
// CentreLevel), dilated by one voxel (DilateLevels).
#include "Surface/SmoothLabelSurface.h"

#include "Common/Parallel.h"

#include <algorithm>
#include <atomic>
#include <cmath>

namespace voxeltet
{
namespace
{
/// The 13 lattice directions, one of each +- pair.
constexpr int Directions[13][3] = { { 1, 0, 0 },
  { -1, 1, 0 },
  { 0, 1, 0 },
  { 1, 1, 0 },
  { -1, -1, 1 },
  { 0, -1, 1 },
  { 1, -1, 1 },
  { -1, 0, 1 },
  { 0, 0, 1 },
  { 1, 0, 1 },
  { -1, 1, 1 },
  { 0, 1, 1 },
  { 1, 1, 1 } };

} // namespace

int SmoothLabelSurface::CentreLevel(int i, int j, int k, const double* lengths) const
{
  const auto& geometry = this->Labels.Geometry;
  const auto& d = geometry.Dims;
  const Vec3& sp = geometry.Spacing;
  const std::int32_t label = this->Labels.Material[geometry.Index(i, j, k)];
  // Inside the label (its 3 x 3 x 3 block one label: the nine rows' runs along x)?
  bool inside = i > 0 && i + 1 < d[0] && j > 0 && j + 1 < d[1] && k > 0 && k + 1 < d[2];
  for (int c = -1; c <= 1 && inside; ++c)
    for (int b = -1; b <= 1 && inside; ++b)
    {
      const std::size_t w = geometry.Index(i - 1, j + b, k + c);
      inside = this->Labels.Material[w] == label && this->RunLength[w] >= 3;
    }
  if (inside)
  {
    return 0;
  }
  // The outward normal of the label at the centre, from its 26 neighbours of another label
  // (Outside beyond the grid).
  Vec3 normal{ 0, 0, 0 };
  bool boundary = false;
  for (int c = -1; c <= 1; ++c)
    for (int b = -1; b <= 1; ++b)
      for (int a = -1; a <= 1; ++a)
        if (this->VoxelMaterial(i + a, j + b, k + c) != label)
        {
          const double w = 1.0 / std::hypot(a * sp[0], b * sp[1], c * sp[2]);
          normal[0] += a * sp[0] * w, normal[1] += b * sp[1] * w, normal[2] += c * sp[2] * w;
          boundary = true;
        }
  if (!boundary)
  {
    return 0;
  }
  // The label's thickness through the centre along the lattice direction nearest to the normal
  // (the tangent ones cross a thick label near its surface in a short chord): the run of the
  // label's voxels through it, counted up to `thick`. Without a normal (neighbours all round)
  // the thinnest direction.
  const double thick = ThicknessPerSigma * this->SigmaWorld;
  const double norm = std::hypot(normal[0], normal[1], normal[2]);
  double best = -1, thickness = 0;
  for (int q = 0; q < 13; ++q)
  {
    const int* u = Directions[q];
    const double along =
      norm > 1e-9 * lengths[0]
        ? std::abs(u[0] * sp[0] * normal[0] + u[1] * sp[1] * normal[1] + u[2] * sp[2] * normal[2]) /
            (lengths[q] * norm)
        : 0.0;
    if (along < best)
    {
      continue;
    }
    const int reach = static_cast<int>(std::ceil(thick / lengths[q]));
    int steps = 1;
    for (int side = -1; side <= 1; side += 2)
      for (int t = 1; t <= reach && steps <= reach; ++t, ++steps)
        if (this->VoxelMaterial(i + side * t * u[0], j + side * t * u[1], k + side * t * u[2]) !=
            label)
          break;
    const double run = steps * lengths[q];
    thickness = along > best ? run : std::min(thickness, run); // ties: the thinnest
    best = along;
  }
  // The largest sigma of the ladder that counts the label as thick (or the last).
  int level = 0;
  while (level < Levels - 1 && ThicknessPerSigma * this->LevelSigma[level] > thickness)
    ++level;
  return level;
}

void SmoothLabelSurface::ChooseLevels(int threads)
{
  const auto& geometry = this->Labels.Geometry;
  const auto& d = geometry.Dims;
  const Vec3& sp = geometry.Spacing;
  double lengths[13]; // of the lattice directions, world units
  for (int q = 0; q < 13; ++q)
    lengths[q] =
      std::hypot(Directions[q][0] * sp[0], Directions[q][1] * sp[1], Directions[q][2] * sp[2]);
  std::vector<std::uint8_t> own(geometry.NumberOfVoxels(), 0);
  std::atomic<bool> lowered{ false };
  ParallelFor(0,
    static_cast<std::int64_t>(d[1]) * d[2],
    64,
    threads,
    nullptr,
    [&](std::int64_t lo, std::int64_t hi, int)
    {
      bool any = false;
      for (std::int64_t row = lo; row < hi; ++row)
      {
        const int j = static_cast<int>(row % d[1]), k = static_cast<int>(row / d[1]);
        for (int i = 0; i < d[0]; ++i)
        {
          const int level = this->CentreLevel(i, j, k, lengths);
          own[geometry.Index(i, j, k)] = static_cast<std::uint8_t>(level);
          any = any || level > 0;
        }
      }
      if (any)
      {
        lowered = true;
      }
    });
  if (lowered)
  {
    this->Level = std::move(own); // else nothing stored
    this->DilateLevels();
  }
}

void SmoothLabelSurface::DilateLevels()
{
  // The largest level within one voxel (26-neighbourhood), separably along x, y, z: the cells
  // around a lowered centre are evaluated at its scale throughout.
  const auto& d = this->Labels.Geometry.Dims;
  const std::size_t total = this->Level.size();
  std::vector<std::uint8_t> line;
  for (int axis = 0; axis < 3; ++axis)
  {
    const std::size_t stride = axis == 0 ? 1 : axis == 1 ? d[0] : std::size_t(d[0]) * d[1];
    const int length = d[axis];
    line.resize(length);
    for (std::size_t v = 0; v < total; ++v)
    {
      int ijk[3];
      this->Labels.Geometry.IJK(v, ijk[0], ijk[1], ijk[2]);
      if (ijk[axis] != 0)
      {
        continue; // each line once, from its first voxel
      }
      for (int t = 0; t < length; ++t)
        line[t] = this->Level[v + t * stride];
      for (int t = 0; t < length; ++t)
      {
        std::uint8_t m = line[t];
        if (t > 0)
          m = std::max(m, line[t - 1]);
        if (t + 1 < length)
          m = std::max(m, line[t + 1]);
        this->Level[v + t * stride] = m;
      }
    }
  }
}

} // namespace voxeltet
