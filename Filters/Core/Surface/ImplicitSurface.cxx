// ImplicitSurface (ImplicitSurface.h): Newton projections onto a patch {f_a = f_b} or a curve
// (ProjectOntoPatch, ProjectOntoCurve, Solve with NewtonStep), on the corrected functions
// (Corrected) that order the materials at every voxel centre as the labels do.
#include "Surface/ImplicitSurface.h"

#include "Common/Parallel.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cmath>
#include <new>
#include <vector>

#include <sys/mman.h>

namespace voxeltet
{
namespace
{
constexpr int MaximumIterations = 30;
/// Solve: from a residual below Finish x its tolerance, the last whole step is taken unchecked.
constexpr double Finish = 10;
/// Solve: a solve whose residual fell by less than this factor over the last Lag steps stops.
constexpr double Stall = 0.7;
constexpr int Lag = 3;
constexpr double Margin = ImplicitSurface::CentreMargin;

double Dot(const Vec3& a, const Vec3& b)
{
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

double Distance(const Vec3& a, const Vec3& b)
{
  const Vec3 d{ a[0] - b[0], a[1] - b[1], a[2] - b[2] };
  return std::sqrt(Dot(d, d));
}

/// Solves the n x n system A y = r (n <= 3) by Gaussian elimination with partial pivoting;
/// false when A is (numerically) singular.
bool SolveSmall(int n, double a[3][3], double r[3], double y[3])
{
  double scale = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      scale = std::max(scale, std::abs(a[i][j]));
  for (int c = 0; c < n; ++c)
  {
    int pivot = c;
    for (int i = c + 1; i < n; ++i)
      pivot = std::abs(a[i][c]) > std::abs(a[pivot][c]) ? i : pivot;
    if (!(std::abs(a[pivot][c]) > 1e-12 * scale))
    {
      return false;
    }
    std::swap(a[c], a[pivot]);
    std::swap(r[c], r[pivot]);
    for (int i = c + 1; i < n; ++i)
    {
      const double f = a[i][c] / a[c][c];
      for (int j = c; j < n; ++j)
        a[i][j] -= f * a[c][j];
      r[i] -= f * r[c];
    }
  }
  for (int c = n - 1; c >= 0; --c)
  {
    double s = r[c];
    for (int j = c + 1; j < n; ++j)
      s -= a[c][j] * y[j];
    y[c] = s / a[c][c];
  }
  return true;
}

/// The Gauss-Newton step for J step = -e: minimum norm for up to three equations (a patch, a
/// curve, a point), least squares beyond.
bool NewtonStep(const Vec3* j, const double* e, int rows, Vec3& step)
{
  double a[3][3], r[3], y[3];
  if (rows <= 3)
  {
    for (int i = 0; i < rows; ++i)
    {
      for (int k = 0; k < rows; ++k)
        a[i][k] = Dot(j[i], j[k]);
      r[i] = -e[i];
    }
    if (!SolveSmall(rows, a, r, y))
    {
      return false;
    }
    step = { 0, 0, 0 };
    for (int i = 0; i < rows; ++i)
      for (int k = 0; k < 3; ++k)
        step[k] += y[i] * j[i][k];
    return true;
  }
  for (int i = 0; i < 3; ++i)
  {
    r[i] = 0;
    for (int k = 0; k < 3; ++k)
    {
      a[i][k] = 0;
      for (int q = 0; q < rows; ++q)
        a[i][k] += j[q][i] * j[q][k];
    }
    for (int q = 0; q < rows; ++q)
      r[i] -= j[q][i] * e[q];
  }
  if (!SolveSmall(3, a, r, y))
  {
    return false;
  }
  step = { y[0], y[1], y[2] };
  return true;
}
/// The equations of the set where the materials meet, e = 0 with Jacobian j (count - 1 rows).
/// Without Outside: f_0 = f_k for every k. With Outside (first) on a curve: the domain's
/// boundary f_Outside = sum of the others (as the patches against Outside are, where one
/// material is near), and f_1 = f_k among the others: the curve where the materials' interfaces
/// meet the boundary, not the point where all functions are equal (a third each, well inside
/// the domain for smoothed indicators).
void Equations(const std::int32_t* materials,
  int count,
  const double* values,
  const Vec3* gradients,
  double* e,
  Vec3* j)
{
  const bool boundary = materials[0] == Outside && count >= 3;
  const int first = boundary ? 1 : 0;
  for (int r = 0; r < count - 1; ++r)
  {
    const int a = r == 0 ? 0 : first, b = r + 1;
    e[r] = values[a] - values[b];
    for (int k = 0; k < 3; ++k)
      j[r][k] = gradients[a][k] - gradients[b][k];
  }
  if (boundary)
  {
    for (int b = 2; b < count; ++b)
    {
      e[0] -= values[b];
      for (int k = 0; k < 3; ++k)
        j[0][k] -= gradients[b][k];
    }
  }
}
/// The raises of voxel centres for sets of up to three materials (a pure function of both),
/// per thread, so that the projections near a centre evaluate it once: a four-way
/// set-associative table of 16-byte slots (the centre and the materials packed in one word),
/// the most recent entries of a set kept first; an old entry gives way to a new one. It starts
/// at 64 KiB and doubles while it is over half full, up to 8 MiB over the threads of the pool
/// (per thread 8 MiB / the pool's size rounded down to a power of two, at least 2 MiB; 16 MiB
/// until session 23: aal N 20000's peak at 2 threads 5 MiB lower for 1-5 % more CPU): a
/// surface that needs few centres (JHU 2 mm N 5000) does not pay the full table, and more
/// threads do not cost more tables. With 32-byte slots aal N 20000 (one thread) evaluated 5.26
/// million centres for 0.79 million distinct keys, each sweep of the fits evicting what the
/// next one asks again; the packed slots hold twice as many in the same memory. It holds one
/// surface's raises at a time (cleared, back to its first size, when another surface asks).
/// What it holds changes only how often a centre is evaluated, never a raise. The slots are one
/// anonymous mapping of the largest table (SlotStore), used from its front: a doubling splits
/// each set in place into itself and its twin in the untouched half (the same entries, in the
/// same order, as refiling them), so a table never holds its old and its new copy at once (with
/// two vectors each thread's doubling to 8 MiB held 12 MiB, jhu189 N 5000: 127 -> 119 MiB at
/// two threads), and the kernel provides the pages, zero, as the sets are first touched.
class RaiseCache
{
public:
  static constexpr int MaximumCount = 3;
  /// The slot holding the key, or null; on a miss, Insert files it. dims: the grid's.
  const double* Find(std::uint64_t surface,
    const std::array<int, 3>& dims,
    int i,
    int j,
    int k,
    const std::int32_t* m,
    int count)
  {
    this->Key.Packed = count <= MaximumCount ? Pack(dims, i, j, k, m, count) : 0;
    if (this->Key.Packed == 0)
    {
      return nullptr;
    }
    if (this->Slots.Empty() || surface != this->Surface)
    {
      this->Slots.Reset(Ways * MaximumSets(), Ways * FirstSets);
      this->Filled = 0;
      this->Surface = surface;
    }
    Slot* set = this->SetOf(this->Key.Packed);
    for (int w = 0; w < Ways; ++w)
    {
      if (set[w].Packed == this->Key.Packed)
      {
        std::rotate(set, set + w, set + w + 1); // the most recent first
        return &set[0].Raise;
      }
    }
    return nullptr;
  }
  /// Starts loading the set of the key (a set is a random place in megabytes: the eight
  /// corners of a cell, prefetched together, wait for memory once instead of eight times).
  void Prefetch(std::uint64_t surface,
    const std::array<int, 3>& dims,
    int i,
    int j,
    int k,
    const std::int32_t* m,
    int count)
  {
    const std::uint64_t packed = count <= MaximumCount ? Pack(dims, i, j, k, m, count) : 0;
    if (packed != 0 && !this->Slots.Empty() && surface == this->Surface)
    {
      const Slot* set = this->SetOf(packed);
      __builtin_prefetch(set);
      __builtin_prefetch(set + Ways - 1);
    }
  }
  /// After a Find that missed (same key): the raise filed first in its set.
  void Insert(double raise)
  {
    if (this->Key.Packed == 0)
    {
      return;
    }
    if (2 * this->Filled >= this->Slots.Size() && this->Slots.Size() < Ways * MaximumSets())
    {
      this->Grow();
    }
    this->Key.Raise = raise;
    this->File(this->Key);
  }

private:
  static constexpr std::size_t FirstSets = std::size_t(1) << 10;
  static std::size_t MaximumSets()
  {
    static const std::size_t sets = std::max(std::size_t(1) << 15,
      (std::size_t(1) << 17) / std::bit_floor(static_cast<unsigned>(ResolveThreads(0))));
    return sets;
  }
  static constexpr int Ways = 4;
  static constexpr int MaterialBits = 11; // per material, offset by one (Outside is -1)
  static constexpr std::uint64_t Unused = (std::uint64_t(1) << MaterialBits) - 1;
  struct Slot
  {
    std::uint64_t Packed = 0; // 0: empty (no key packs to 0)
    double Raise = 0;
  };
  /// The slots: an anonymous private mapping of `capacity` slots (zero bytes are empty slots),
  /// of which the first Size() are the table. The pages not yet touched take no memory.
  class SlotStore
  {
  public:
    SlotStore() = default;
    SlotStore(const SlotStore&) = delete;
    SlotStore& operator=(const SlotStore&) = delete;
    ~SlotStore() { this->Release(); }
    bool Empty() const { return this->Used == 0; }
    std::size_t Size() const { return this->Used; }
    Slot* Data() { return this->Base; }
    /// A fresh mapping (all slots empty) of which the first `size` are used.
    void Reset(std::size_t capacity, std::size_t size)
    {
      this->Release();
      void* memory = mmap(nullptr,
        capacity * sizeof(Slot),
        PROT_READ | PROT_WRITE,
        MAP_PRIVATE | MAP_ANONYMOUS,
        -1,
        0);
      if (memory == MAP_FAILED)
      {
        throw std::bad_alloc();
      }
      this->Base = static_cast<Slot*>(memory);
      this->Capacity = capacity;
      this->Used = size;
    }
    /// Twice the slots used (at most the capacity); the new half is empty.
    void Double() { this->Used = std::min(2 * this->Used, this->Capacity); }

  private:
    void Release()
    {
      if (this->Base)
      {
        munmap(this->Base, this->Capacity * sizeof(Slot));
      }
      this->Base = nullptr;
      this->Capacity = this->Used = 0;
    }
    Slot* Base = nullptr;
    std::size_t Capacity = 0;
    std::size_t Used = 0;
  };
  /// The key: 1 + the centre's index in the grid padded by one voxel (31 bits), then the three
  /// materials (11 bits each, Unused past count); 0 when it does not fit (then nothing is
  /// cached).
  static std::uint64_t Pack(const std::array<int, 3>& dims,
    int i,
    int j,
    int k,
    const std::int32_t* m,
    int count)
  {
    const std::uint64_t pi = dims[0] + 2ull, pj = dims[1] + 2ull, pk = dims[2] + 2ull;
    if (i < -1 || j < -1 || k < -1 || i > dims[0] || j > dims[1] || k > dims[2] ||
        pi * pj * pk >= (std::uint64_t(1) << 31) - 1)
    {
      return 0;
    }
    std::uint64_t packed = 1 + (i + 1) + pi * ((j + 1) + pj * static_cast<std::uint64_t>(k + 1));
    for (int q = 0; q < MaximumCount; ++q)
    {
      const std::int64_t value = q < count ? std::int64_t(m[q]) + 1 : std::int64_t(Unused);
      if (value < 0 || value > std::int64_t(Unused) || (q < count && value == std::int64_t(Unused)))
      {
        return 0;
      }
      packed = (packed << MaterialBits) | static_cast<std::uint64_t>(value);
    }
    return packed;
  }
  static std::uint64_t Hash(std::uint64_t packed)
  {
    const std::uint64_t h = packed * 0x9E3779B97F4A7C15ull;
    return h ^ (h >> 29);
  }
  Slot* SetOf(std::uint64_t packed)
  {
    const std::size_t sets = this->Slots.Size() / Ways; // a power of two
    return this->Slots.Data() + Ways * (Hash(packed) & (sets - 1));
  }
  /// Files `entry` first in its set (the least recent goes).
  void File(const Slot& entry)
  {
    Slot* set = this->SetOf(entry.Packed);
    this->Filled += set[Ways - 1].Packed == 0;
    std::copy_backward(set, set + Ways - 1, set + Ways);
    set[0] = entry;
  }
  /// Twice the sets: each set's entries split, in their order (the most recent first), between
  /// it and its twin in the new half (the two sets its keys hash to now), as refiling them would.
  void Grow()
  {
    const std::size_t sets = this->Slots.Size() / Ways;
    this->Slots.Double();
    Slot* slots = this->Slots.Data();
    for (std::size_t s = 0; s < sets; ++s)
    {
      Slot* set = slots + Ways * s;
      Slot* twin = slots + Ways * (s + sets);
      int kept = 0, moved = 0;
      for (int w = 0; w < Ways && set[w].Packed != 0; ++w)
      {
        if (Hash(set[w].Packed) & sets)
        {
          twin[moved++] = set[w];
        }
        else
        {
          set[kept++] = set[w];
        }
      }
      std::fill(set + kept, set + Ways, Slot());
    }
  }
  SlotStore Slots;
  std::size_t Filled = 0;    // slots holding an entry
  std::uint64_t Surface = 0; // ImplicitSurface::Serial of the slots (never 0, never reused)
  Slot Key;                  // the last Find's key (Packed 0: none)
};

std::atomic<std::uint64_t> NextSerial{ 1 };
} // namespace

ImplicitSurface::ImplicitSurface(const GridGeometry& geometry)
  : Grid(geometry)
  , MinimumSpacing(std::min({ geometry.Spacing[0], geometry.Spacing[1], geometry.Spacing[2] }))
  , Serial(NextSerial.fetch_add(1))
{
}

bool ImplicitSurface::Solve(const std::int32_t* materials,
  int count,
  const Vec3& p,
  double radius,
  Vec3& x) const
{
  if (count < 2 || count > MaximumMaterials)
  {
    return false;
  }
  const int rows = count - 1;
  double values[MaximumMaterials], e[MaximumMaterials];
  Vec3 gradients[MaximumMaterials], j[MaximumMaterials];
  const double tolerance = 1e-3 * this->MinimumSpacing;
  const double longest = 0.5 * this->MinimumSpacing; // per Newton step
  x = p;
  Cell cell;
  // A patch's function carries the deblurring shift, whose gradient the Jacobian leaves out
  // (it needs third derivatives): plain Newton converged only linearly there (aal N 5000: 5.5
  // evaluations per patch solve). The secant along the last step corrects the gradient's
  // scale (Algorithm.md section 5.1): `scale` is the change of e over the step against what
  // the Jacobian predicted, `before` e then, `predicted` that change.
  double scale = 1, before = 0, predicted = 0;
  double history[MaximumIterations]; // the residuals so far
  for (int iteration = 0; iteration < MaximumIterations; ++iteration)
  {
    this->Corrected(materials, count, x, cell, values, gradients);
    double residual = 0; // largest first-order distance to one of the equal-value sets
    Equations(materials, count, values, gradients, e, j);
    if (rows == 1 && predicted != 0)
    {
      const double observed = (e[0] - before) / predicted;
      scale = observed >= 0.25 && observed <= 4.0 ? observed : 1.0;
    }
    for (int r = 0; r < rows; ++r)
    {
      const double norm = std::sqrt(Dot(j[r], j[r]));
      if (!(norm > 1e-12))
      {
        return false; // flat: no surface in reach
      }
      residual = std::max(residual, std::abs(e[r]) / norm);
    }
    if (residual < tolerance && rows <= 3)
    {
      return Distance(x, p) <= radius;
    }
    // Stalled: the residual fell by less than Stall over Lag steps (aal N 5000: 2918 such
    // solves, of which 8 would have converged within MaximumIterations).
    history[iteration] = residual;
    if (iteration >= 2 * Lag && residual > Stall * history[iteration - Lag])
    {
      return false;
    }
    Vec3 step;
    if (!NewtonStep(j, e, rows, step))
    {
      return false;
    }
    const double length = std::sqrt(Dot(step, step)) / scale;
    const double shrink = (length > longest ? longest / length : 1.0) / scale;
    for (int k = 0; k < 3; ++k)
      x[k] += shrink * step[k];
    before = e[0];
    predicted = -shrink * e[0]; // j[0] . (shrink step), as the minimum-norm step solves it
    if (Distance(x, p) > radius + longest)
    {
      return false;
    }
    // Within Finish x tolerance, a whole step (on a patch, one the secant scaled) leaves an
    // error below the tolerance: taken without the evaluation that would confirm it.
    if (residual < Finish * tolerance && rows <= 3 && length <= longest &&
        (rows > 1 || iteration > 0))
    {
      return Distance(x, p) <= radius;
    }
  }
  return false;
}

void ImplicitSurface::FillRaises(const std::int32_t* materials,
  int count,
  const int base[3],
  Cell& cell) const
{
  cell.Valid = true;
  std::copy(base, base + 3, cell.Base);
  double v[MaximumMaterials];
  Vec3 g[MaximumMaterials];
  thread_local RaiseCache cache;
  // The corners that may need a raise (own: their material's place in `materials`, else
  // count), their cache sets prefetched; then each looked up, or evaluated and filed.
  int owns[8];
  for (int corner = 0; corner < 8; ++corner)
  {
    const int i = base[0] + (corner & 1), j = base[1] + ((corner >> 1) & 1),
              k = base[2] + ((corner >> 2) & 1);
    std::fill(cell.Raise[corner], cell.Raise[corner] + count, 0.0);
    const std::int32_t label = this->VoxelMaterial(i, j, k);
    const int own = static_cast<int>(std::find(materials, materials + count, label) - materials);
    // Another material's centre (not this surface's to order), or no raise.
    owns[corner] = own == count || this->CentreNeedsNoRaise(i, j, k, label) ? count : own;
    if (owns[corner] < count)
    {
      cache.Prefetch(this->Serial, this->Grid.Dims, i, j, k, materials, count);
    }
  }
  for (int corner = 0; corner < 8; ++corner)
  {
    const int i = base[0] + (corner & 1), j = base[1] + ((corner >> 1) & 1),
              k = base[2] + ((corner >> 2) & 1);
    const int own = owns[corner];
    if (own == count)
    {
      continue;
    }
    if (const double* known = cache.Find(this->Serial, this->Grid.Dims, i, j, k, materials, count))
    {
      cell.Raise[corner][own] = *known;
      continue;
    }
    if (this->CentreMassNeedsNoRaise(i, j, k, materials[own]))
    {
      cache.Insert(0.0);
      continue;
    }
    this->Evaluate(materials, count, this->Grid.Centre(i, j, k), v, g);
    double other = -1e300;
    for (int q = 0; q < count; ++q)
      other = q == own ? other : std::max(other, v[q]);
    cell.Raise[corner][own] = std::max(0.0, other + Margin - v[own]);
    cache.Insert(cell.Raise[corner][own]);
  }
}

void ImplicitSurface::Corrected(const std::int32_t* materials,
  int count,
  const Vec3& x,
  Cell& cell,
  double* values,
  Vec3* gradients) const
{
  this->Evaluate(materials, count, x, values, gradients);
  if (this->AgreesWithLabelsByConstruction())
  {
    return;
  }
  int base[3];
  double f[3];
  for (int a = 0; a < 3; ++a)
  {
    const double u = x[a] / this->Grid.Spacing[a];
    base[a] = static_cast<int>(std::floor(u));
    f[a] = u - base[a];
  }
  if (!cell.Valid || !std::equal(base, base + 3, cell.Base))
  {
    this->FillRaises(materials, count, base, cell);
  }
  for (int corner = 0; corner < 8; ++corner)
  {
    const int di = corner & 1, dj = (corner >> 1) & 1, dk = (corner >> 2) & 1;
    const double wx = di ? f[0] : 1 - f[0], wy = dj ? f[1] : 1 - f[1], wz = dk ? f[2] : 1 - f[2];
    const Vec3 dw{ (di ? 1 : -1) * wy * wz / this->Grid.Spacing[0],
      (dj ? 1 : -1) * wx * wz / this->Grid.Spacing[1],
      (dk ? 1 : -1) * wx * wy / this->Grid.Spacing[2] };
    for (int q = 0; q < count; ++q)
    {
      const double r = cell.Raise[corner][q];
      if (r != 0)
      {
        values[q] += wx * wy * wz * r;
        for (int a = 0; a < 3; ++a)
          gradients[q][a] += dw[a] * r;
      }
    }
  }
}

bool ImplicitSurface::InTransitionCell(const std::int32_t* materials,
  int count,
  const Vec3& x) const
{
  int base[3];
  for (int a = 0; a < 3; ++a)
  {
    base[a] = static_cast<int>(std::floor(x[a] / this->Grid.Spacing[a]));
  }
  unsigned present = 0;
  for (int corner = 0; corner < 8; ++corner)
  {
    const std::int32_t label = this->VoxelMaterial(
      base[0] + (corner & 1), base[1] + ((corner >> 1) & 1), base[2] + ((corner >> 2) & 1));
    const int own = static_cast<int>(std::find(materials, materials + count, label) - materials);
    present |= own < count ? 1u << own : 0u;
  }
  int kinds = 0;
  for (; present; present &= present - 1)
    ++kinds;
  return kinds >= 2;
}

bool ImplicitSurface::ProjectOntoPatch(std::int32_t a,
  std::int32_t b,
  const Vec3& p,
  double radius,
  Vec3& out) const
{
  return this->ProjectOntoCurve({ a, b }, p, radius, out);
}

bool ImplicitSurface::ProjectOntoCurve(const std::vector<std::int32_t>& materials,
  const Vec3& p,
  double radius,
  Vec3& out) const
{
  const int count = static_cast<int>(materials.size());
  Vec3 x;
  if (count > MaximumMaterials ||
      !this->Solve(materials.data(), count, this->Grid.ToGrid(p), radius, x) ||
      !this->InTransitionCell(materials.data(), count, x))
  {
    return false;
  }
  out = this->Grid.ToWorld(x);
  return true;
}

double ImplicitSurface::PatchLevel(std::int32_t a,
  std::int32_t b,
  const Vec3& p,
  Vec3& gradient) const
{
  const std::int32_t materials[2] = { a, b };
  double values[2];
  Vec3 g[2];
  Cell cell;
  this->Corrected(materials, 2, this->Grid.ToGrid(p), cell, values, g);
  const Vec3 d{ g[0][0] - g[1][0], g[0][1] - g[1][1], g[0][2] - g[1][2] };
  const Vec3 origin = this->Grid.ToWorld({ 0, 0, 0 });
  const Vec3 w = this->Grid.ToWorld(d);
  gradient = { w[0] - origin[0], w[1] - origin[1], w[2] - origin[2] };
  return values[0] - values[1];
}
} // namespace voxeltet
