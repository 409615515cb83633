// SmoothLabelSurface (SmoothLabelSurface.h): per material, the label indicator convolved with a
// Gaussian, evaluated from separable weights (Weights, Evaluate), with the deblurring correction
// (Deblur, Indicator).
#include "Surface/SmoothLabelSurface.h"

#include "Common/Parallel.h"

#include <algorithm>
#include <atomic>
#include <cmath>

namespace voxeltet
{
namespace
{
constexpr double Reach = 3.5; // stencil half-width in standard deviations
constexpr double InverseSqrt2 = 0.70710678118654752440;
constexpr double InverseSqrt2Pi = 0.39894228040143267794;
/// The largest change of phi_a - phi_b the deblurring makes: DeblurCap sigma times
/// |grad(phi_a - phi_b)| <= 2 / (sigma sqrt(2 pi)).
constexpr double DeblurBound = 2 * SmoothLabelSurface::DeblurCap * InverseSqrt2Pi;

double NormalCdf(double t)
{
  return 0.5 * std::erfc(-t * InverseSqrt2);
}

double NormalPdf(double t)
{
  return InverseSqrt2Pi * std::exp(-0.5 * t * t);
}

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

/// Per voxel, the length of the run of its label along +x from it, capped at 255.
std::vector<std::uint8_t> RunLengths(const LabelGrid& labels)
{
  const auto& d = labels.Geometry.Dims;
  std::vector<std::uint8_t> run(labels.Material.size(), 1);
  for (std::size_t row = 0; d[0] > 0 && row < run.size(); row += d[0])
  {
    for (int i = d[0] - 2; i >= 0; --i)
    {
      if (labels.Material[row + i] == labels.Material[row + i + 1])
      {
        run[row + i] = static_cast<std::uint8_t>(std::min(255, run[row + i + 1] + 1));
      }
    }
  }
  return run;
}
} // namespace

SmoothLabelSurface::SmoothLabelSurface(const LabelGrid& labels,
  double sigma,
  bool adaptive,
  int threads)
  : ImplicitSurface(labels.Geometry)
  , Labels(labels)
{
  const Vec3& s = labels.Geometry.Spacing;
  const double mean = std::cbrt(s[0] * s[1] * s[2]);
  double world = std::clamp(sigma, 0.1, 4.0) * mean;
  for (int a = 0; a < 3; ++a)
  {
    // The stencil 2 (Reach sigma + 1) + 1 voxels must fit in MaximumStencil.
    const double largest = ((MaximumStencil - 1) / 2 - 1) / Reach * s[a];
    world = std::min(world, largest);
  }
  this->SigmaWorld = world;
  this->RunLength = RunLengths(labels);
  for (int l = 0; l < Levels; ++l)
  {
    this->LevelSigma[l] = std::max(world * std::pow(0.5, 0.5 * l), std::min(world, 0.1 * mean));
    for (int a = 0; a < 3; ++a)
    {
      int first;
      // Centre[l][a].Count is 0: computed into it.
      this->Weights(a, 0.0, this->LevelSigma[l], -1, this->Centre[l][a], first);
    }
  }
  const Vec3 sigmaVoxels{ world / s[0], world / s[1], world / s[2] };
  // A centre whose block of (2 r + 1)^3 voxels all carry its label has phi_own >= the block's
  // Gaussian mass m, and every other phi <= 1 - m (the phi sum to at most 1); a patch's
  // deblurring shifts a value by at most DeblurBound (0.40). So with m >= (1 + Margin +
  // DeblurBound) / 2 (+ rounding) no raise is needed.
  // A smaller sigma (a lowered level) only adds to the block's mass.
  for (int r = 1; r <= 3 && this->Block == 0; ++r)
  {
    double mass = 1;
    for (int a = 0; a < 3; ++a)
    {
      const double t = (r + 0.5) / sigmaVoxels[a];
      mass *= NormalCdf(t) - NormalCdf(-t);
    }
    this->Block = mass >= 0.5 * (1.0 + CentreMargin + DeblurBound) + 1e-6 ? r : 0;
  }
  // The same bound from the mass of the label's voxels in a block reaching 2.5 sigma, whatever
  // their arrangement (the weights are not negative): 94 % of the centres the raise cache
  // missed needed no raise on aal N 5000, and 61 % of them have the mass; 5^3 voxels at sigma
  // 1 (mass 0.963 of 1) against the evaluation's 10^3 and its derivatives.
  this->NoRaiseMass = 0.5 * (1.0 + CentreMargin + DeblurBound) + 1e-6;
  for (int l = 0; l < Levels; ++l)
  {
    for (int a = 0; a < 3; ++a)
    {
      const int reach = static_cast<int>(std::ceil(2.5 * this->LevelSigma[l] / s[a] - 0.5));
      this->MassBlock[l][a] = std::clamp(reach, 1, -this->Centre[l][a].First);
    }
  }
  if (adaptive)
  {
    this->ChooseLevels(threads);
  }
}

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

int SmoothLabelSurface::LevelOf(int i, int j, int k) const
{
  if (this->Level.empty())
  {
    return 0;
  }
  const auto& d = this->Labels.Geometry.Dims;
  i = std::clamp(i, 0, d[0] - 1), j = std::clamp(j, 0, d[1] - 1), k = std::clamp(k, 0, d[2] - 1);
  return this->Level[this->Labels.Geometry.Index(i, j, k)];
}

std::size_t SmoothLabelSurface::NumberOfLoweredCentres() const
{
  return static_cast<std::size_t>(
    std::count_if(this->Level.begin(), this->Level.end(), [](std::uint8_t l) { return l > 0; }));
}

double SmoothLabelSurface::SigmaAt(const Vec3& x, Vec3& gradient, int& level) const
{
  gradient = { 0, 0, 0 };
  level = 0;
  if (this->Level.empty())
  {
    return this->SigmaWorld;
  }
  const Vec3& sp = this->Labels.Geometry.Spacing;
  int base[3];
  double f[3];
  for (int a = 0; a < 3; ++a)
  {
    const double u = x[a] / sp[a];
    base[a] = static_cast<int>(std::floor(u));
    f[a] = u - base[a];
  }
  int levels[8];
  bool uniform = true;
  for (int corner = 0; corner < 8; ++corner)
  {
    levels[corner] =
      this->LevelOf(base[0] + (corner & 1), base[1] + ((corner >> 1) & 1), base[2] + (corner >> 2));
    uniform = uniform && levels[corner] == levels[0];
  }
  if (uniform || (f[0] == 0 && f[1] == 0 && f[2] == 0))
  {
    level = levels[0];
    return this->LevelSigma[level];
  }
  level = -1;
  double sigma = 0;
  for (int corner = 0; corner < 8; ++corner)
  {
    const int di = corner & 1, dj = (corner >> 1) & 1, dk = corner >> 2;
    const double wx = di ? f[0] : 1 - f[0], wy = dj ? f[1] : 1 - f[1], wz = dk ? f[2] : 1 - f[2];
    const double value = this->LevelSigma[levels[corner]];
    sigma += wx * wy * wz * value;
    gradient[0] += (di ? 1 : -1) * wy * wz / sp[0] * value;
    gradient[1] += (dj ? 1 : -1) * wx * wz / sp[1] * value;
    gradient[2] += (dk ? 1 : -1) * wx * wy / sp[2] * value;
  }
  return sigma;
}

bool SmoothLabelSurface::CentreMassNeedsNoRaise(int i, int j, int k, std::int32_t label) const
{
  return this->MassProvesNoRaise(i, j, k, label, this->LevelOf(i, j, k));
}

bool SmoothLabelSurface::MassProvesNoRaise(int i, int j, int k, std::int32_t label, int level) const
{
  const int* r = this->MassBlock[level];
  const AxisWeights* w = this->Centre[level]; // voxel d of a centre's stencil: weight W[d - First]
  const auto& d = this->Labels.Geometry.Dims;
  const bool inX = i - r[0] >= 0 && i + r[0] < d[0];
  double x = 0; // the block's mass along x
  for (int a = -r[0]; a <= r[0]; ++a)
    x += w[0].W[a - w[0].First];
  double rest = 0; // the mass of the rows not summed yet
  for (int c = -r[2]; c <= r[2]; ++c)
    for (int b = -r[1]; b <= r[1]; ++b)
      rest += x * w[1].W[b - w[1].First] * w[2].W[c - w[2].First];
  double sum = 0;
  for (int c = -r[2]; c <= r[2]; ++c)
  {
    for (int b = -r[1]; b <= r[1]; ++b)
    {
      const double yz = w[1].W[b - w[1].First] * w[2].W[c - w[2].First];
      const int jj = j + b, kk = k + c;
      double row = 0;
      if (inX && jj >= 0 && kk >= 0 && jj < d[1] && kk < d[2])
      {
        const std::int32_t* m = &this->Labels.Material[this->Labels.Geometry.Index(i, jj, kk)];
        for (int a = -r[0]; a <= r[0]; ++a)
          row += m[a] == label ? w[0].W[a - w[0].First] : 0.0;
      }
      else
      {
        for (int a = -r[0]; a <= r[0]; ++a)
          row += this->VoxelMaterial(i + a, jj, kk) == label ? w[0].W[a - w[0].First] : 0.0;
      }
      sum += row * yz;
      rest -= x * yz;
      if (sum >= this->NoRaiseMass)
      {
        return true;
      }
      if (sum + rest < this->NoRaiseMass - 1e-9)
      {
        return false; // (1e-9: far above the rounding of rest)
      }
    }
  }
  return false;
}

bool SmoothLabelSurface::CentreNeedsNoRaise(int i, int j, int k, std::int32_t label) const
{
  const int r = this->Block;
  if (r == 0)
  {
    return false;
  }
  for (int c = k - r; c <= k + r; ++c)
    for (int b = j - r; b <= j + r; ++b)
      for (int a = i - r; a <= i + r; ++a)
        if (this->VoxelMaterial(a, b, c) != label)
          return false;
  return true;
}

const SmoothLabelSurface::AxisWeights& SmoothLabelSurface::Weights(int axis,
  double x,
  double sigma,
  int level,
  AxisWeights& out,
  int& first) const
{
  // Voxel i spans [i - 1/2, i + 1/2] in this axis's voxel units u = x / spacing; its weight is
  // the Gaussian mass over that span, its derivative (per world unit) the density difference.
  const double u = x / this->Labels.Geometry.Spacing[axis];
  const double s = sigma / this->Labels.Geometry.Spacing[axis];
  first = static_cast<int>(std::floor(u - Reach * s - 0.5));
  const int last = static_cast<int>(std::ceil(u + Reach * s + 0.5));
  const int count = std::min(last - first + 1, MaximumStencil);
  if (level >= 0)
  {
    const AxisWeights& centre = this->Centre[level][axis];
    if (u == std::floor(u) && first - u == centre.First && count == centre.Count)
    {
      return centre; // the same t (u - first is exact), hence the same weights bit for bit
    }
  }
  out.First = first - static_cast<int>(std::floor(u)); // relative, for the centre table
  out.Count = count;
  const double perWorld = 1.0 / sigma;
  for (int n = 0; n <= out.Count; ++n)
  {
    const double t = (u - (first + n - 0.5)) / s;
    out.Cdf[n] = NormalCdf(t);
    out.Pdf[n] = NormalPdf(t);
    out.TPdf[n] = t * out.Pdf[n];
  }
  for (int n = 0; n < out.Count; ++n)
  {
    out.W[n] = out.Cdf[n] - out.Cdf[n + 1];
    out.D[n] = (out.Pdf[n] - out.Pdf[n + 1]) * perWorld;
    out.D2[n] = (out.TPdf[n + 1] - out.TPdf[n]) * perWorld * perWorld; // pdf' = -t pdf
  }
  return out;
}

std::int32_t SmoothLabelSurface::VoxelMaterial(int i, int j, int k) const
{
  const auto& d = this->Labels.Geometry.Dims;
  if (i < 0 || j < 0 || k < 0 || i >= d[0] || j >= d[1] || k >= d[2])
  {
    return Outside;
  }
  return this->Labels.Material[this->Labels.Geometry.Index(i, j, k)];
}

template<int N>
bool SmoothLabelSurface::RowSums(const AxisWeights& wx,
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
  double* sxx) const
{
  const int n = N > 0 ? N : count;
  const auto indexOf = [&](std::int32_t label)
  {
    int q = 0;
    while (q < n && materials[q] != label)
      ++q;
    return q;
  };
  const auto wholeRow = [&](std::int32_t label)
  {
    const int q = indexOf(label);
    if (q < n)
      sx[q] = whole[0], sdx[q] = whole[1], sxx[q] = whole[2];
    return q < n;
  };
  const auto& d = this->Labels.Geometry.Dims;
  if (j < 0 || k < 0 || j >= d[1] || k >= d[2])
  {
    return wholeRow(Outside);
  }
  const std::size_t base = this->Labels.Geometry.Index(0, j, k);
  const std::int32_t* row = &this->Labels.Material[base];
  const std::uint8_t* length = &this->RunLength[base];
  if (inX && length[first] >= wx.Count)
  {
    return wholeRow(row[first]); // inside the grid, one run: read from the run lengths
  }
  // The runs of one label, in order (a run of Outside beyond the grid continues one inside it,
  // and a run longer than RunLength's cap continues itself): each added to its material's sums.
  bool any = false, open = false;
  std::int32_t label = Outside;
  int start = 0, position = 0;
  const auto flush = [&]()
  {
    const int q = indexOf(label);
    if (q < n)
    {
      sx[q] += wx.Cdf[start] - wx.Cdf[position];
      sdx[q] += (wx.Pdf[start] - wx.Pdf[position]) * perWorld;
      sxx[q] += (wx.TPdf[position] - wx.TPdf[start]) * perWorld * perWorld;
      any = true;
    }
  };
  const auto add = [&](std::int32_t next, int end)
  {
    if (open && next != label)
      flush();
    start = open && next == label ? start : position;
    label = next, position = end, open = true;
  };
  const int lo = std::min(std::max(0, -first), wx.Count);
  const int hi = std::min(wx.Count, d[0] - first);
  if (lo > 0)
    add(Outside, lo);
  for (int m = lo; m < hi;)
  {
    const int end = std::min(hi, m + length[first + m]);
    add(row[first + m], end);
    m = end;
  }
  if (hi < wx.Count)
    add(Outside, wx.Count);
  flush();
  return any;
}

template<int N>
void SmoothLabelSurface::Sum(const std::int32_t* materials,
  int count,
  const AxisWeights* const* w,
  const int* first,
  double sigma,
  double* values,
  Vec3* gradients,
  double* h,
  double* lap) const
{
  // N > 0: count == N, known here, so that the per-row sums stay in registers (a run-time count
  // spilled them to the stack and reloaded them wider than stored: a store-forwarding stall
  // per row). N == 0: any count. The sums are the same, operation for operation.
  constexpr int Size = N > 0 ? N : MaximumMaterials;
  const int n = N > 0 ? N : count;
  const bool patch = n == 2;
  const double perWorld = 1.0 / sigma;
  const AxisWeights& wx = *w[0];
  const auto& d = this->Labels.Geometry.Dims;
  const bool inX = first[0] >= 0 && first[0] + wx.Count <= d[0];
  // A row of one run sums to the whole stencil's boundaries (0 and Count).
  const double whole[3] = { 0.0 + (wx.Cdf[0] - wx.Cdf[wx.Count]),
    0.0 + (wx.Pdf[0] - wx.Pdf[wx.Count]) * perWorld,
    0.0 + (wx.TPdf[wx.Count] - wx.TPdf[0]) * perWorld * perWorld };
  for (int n2 = 0; n2 < w[2]->Count; ++n2)
  {
    for (int n1 = 0; n1 < w[1]->Count; ++n1)
    {
      // Per material, the row's sums of the x weights and their derivatives.
      double sx[Size] = {}, sdx[Size] = {}, sxx[Size] = {};
      const bool any = this->RowSums<N>(wx,
        first[0],
        inX,
        first[1] + n1,
        first[2] + n2,
        materials,
        n,
        perWorld,
        whole,
        sx,
        sdx,
        sxx);
      if (!any)
      {
        continue;
      }
      const double y = w[1]->W[n1], dy = w[1]->D[n1], z = w[2]->W[n2], dz = w[2]->D[n2];
      const double yz[6] = { y * z, w[1]->D2[n1] * z, y * w[2]->D2[n2], dy * z, y * dz, dy * dz };
      for (int q = 0; q < n; ++q)
      {
        values[q] += sx[q] * yz[0];
        gradients[q][0] += sdx[q] * yz[0];
        gradients[q][1] += sx[q] * yz[3];
        gradients[q][2] += sx[q] * yz[4];
      }
      if (patch)
      {
        const double dxx = sxx[0] - sxx[1], dx = sdx[0] - sdx[1], xx = sx[0] - sx[1];
        h[0] += dxx * yz[0];
        h[1] += xx * yz[1];
        h[2] += xx * yz[2];
        h[3] += dx * yz[3];
        h[4] += dx * yz[4];
        h[5] += xx * yz[5];
      }
      if (lap)
      {
        for (int q = 0; q < n; ++q)
          lap[q] += sxx[q] * yz[0] + sx[q] * (yz[1] + yz[2]);
      }
    }
  }
}

void SmoothLabelSurface::EvaluateAt(const std::int32_t* materials,
  int count,
  const Vec3& x,
  double sigma,
  int level,
  double* values,
  Vec3* gradients,
  double* lap) const
{
  AxisWeights scratch[3];
  const AxisWeights* w[3];
  int first[3];
  for (int a = 0; a < 3; ++a)
  {
    w[a] = &this->Weights(a, x[a], sigma, level, scratch[a], first[a]);
  }
  std::fill(values, values + count, 0.0);
  std::fill(gradients, gradients + count, Vec3{ 0, 0, 0 });
  if (lap)
  {
    std::fill(lap, lap + count, 0.0);
  }
  double h[6] = { 0, 0, 0, 0, 0, 0 }; // Hessian of phi_0 - phi_1: xx yy zz xy xz yz
  switch (count)
  {
    case 1:
      this->Sum<1>(materials, count, w, first, sigma, values, gradients, h, lap);
      break;
    case 2:
      this->Sum<2>(materials, count, w, first, sigma, values, gradients, h, lap);
      break;
    case 3:
      this->Sum<3>(materials, count, w, first, sigma, values, gradients, h, lap);
      break;
    default:
      this->Sum<0>(materials, count, w, first, sigma, values, gradients, h, lap);
  }
  if (count == 2)
  {
    this->Deblur(values, gradients, h, sigma);
  }
}

void SmoothLabelSurface::Evaluate(const std::int32_t* materials,
  int count,
  const Vec3& x,
  double* values,
  Vec3* gradients) const
{
  Vec3 grow;
  int level;
  const double sigma = this->SigmaAt(x, grow, level);
  if (grow[0] == 0 && grow[1] == 0 && grow[2] == 0)
  {
    this->EvaluateAt(materials, count, x, sigma, level, values, gradients, nullptr);
    return;
  }
  // Where the scale varies, phi also changes with it: d phi / d sigma = sigma Laplacian(phi)
  // (the heat equation, t = sigma^2 / 2). The deblurring's own change is left out, as its
  // gradient is (Solve's secant corrects the scale of the step).
  double lap[MaximumMaterials];
  this->EvaluateAt(materials, count, x, sigma, level, values, gradients, lap);
  for (int q = 0; q < count; ++q)
    for (int a = 0; a < 3; ++a)
      gradients[q][a] += sigma * lap[q] * grow[a];
}

void SmoothLabelSurface::Deblur(double* values,
  const Vec3* gradients,
  const double* h,
  double sigma) const
{
  // f = phi_0 - phi_1, g its gradient: the sum of the principal curvatures of the level set
  // (positive where material 0 is convex) is -div(g / |g|) = -(tr H / |g| - g'Hg / |g|^3).
  const Vec3 g{ gradients[0][0] - gradients[1][0],
    gradients[0][1] - gradients[1][1],
    gradients[0][2] - gradients[1][2] };
  const double g2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
  if (!(g2 > 1e-24))
  {
    return;
  }
  const double norm = std::sqrt(g2);
  const double gHg = h[0] * g[0] * g[0] + h[1] * g[1] * g[1] + h[2] * g[2] * g[2] +
                     2 * (h[3] * g[0] * g[1] + h[4] * g[0] * g[2] + h[5] * g[1] * g[2]);
  const double curvature = -((h[0] + h[1] + h[2]) / norm - gHg / (g2 * norm));
  const double s = sigma;
  const double shift = std::clamp(0.5 * s * s * curvature, -DeblurCap * s, DeblurCap * s);
  values[0] += shift * norm; // the zero level moves by shift toward material 1
}

double SmoothLabelSurface::Indicator(std::int32_t m, const Vec3& p) const
{
  double value;
  Vec3 gradient;
  this->Evaluate(&m, 1, this->Labels.Geometry.ToGrid(p), &value, &gradient);
  return value;
}
} // namespace voxeltet
