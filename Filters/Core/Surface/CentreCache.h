// Per-thread tables of what the target surfaces compute at voxel centres (Documentation/
// Algorithm.md section 5.1): the centre raises of ImplicitSurface::Corrected and the coarse
// curvature samples of SmoothLabelSurface's deblurring. A pure function of its key, so what a
// table holds changes only how often a centre is evaluated, never a result.
#pragma once

#include "Common/Parallel.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <vector>

namespace voxeltet
{
/// Payloads of voxel centres for sets of up to three materials (a pure function of both), per
/// thread, so that the projections near a centre evaluate it once: a four-way set-associative
/// table of slots (the centre and the materials packed in one word, then the payload), the
/// most recent entries of a set kept first; an old entry gives way to a new one. It starts at
/// 1024 sets and doubles while it is over half full, up to 2^MostSetsLog2 sets over the threads
/// of the pool (per thread that over the pool's size rounded down to a power of two, at least
/// an eighth of it): a
/// surface that needs few centres (JHU 2 mm N 5000) does not pay the full table, and more
/// threads do not cost more tables (16 MiB of raises, 16-byte slots). With 32-byte slots aal N
/// 20000 (one thread) evaluated 5.26 million centres for 0.79 million distinct keys, each sweep
/// of the fits evicting what the next one asks again; the packed slots hold twice as many in
/// the same memory. It holds one surface's payloads at a time (cleared, back to its first size,
/// when another surface asks).
template<typename Payload, int MostSetsLog2 = 18>
class CentreCache
{
public:
  static constexpr int MaximumCount = 3;
  /// The slot holding the key, or null; on a miss, Insert files it. surface: the asking
  /// surface's identity (never 0, never reused); dims: its grid's.
  const Payload* Find(std::uint64_t surface,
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
    if (this->Slots.empty() || surface != this->Surface)
    {
      std::vector<Slot>(Ways * FirstSets).swap(this->Slots);
      this->Filled = 0;
      this->Surface = surface;
    }
    Slot* set = this->SetOf(this->Key.Packed);
    for (int w = 0; w < Ways; ++w)
    {
      if (set[w].Packed == this->Key.Packed)
      {
        std::rotate(set, set + w, set + w + 1); // the most recent first
        return &set[0].Value;
      }
    }
    return nullptr;
  }
  /// After a Find that missed (same key): the payload filed first in its set.
  void Insert(const Payload& value)
  {
    if (this->Key.Packed == 0)
    {
      return;
    }
    if (2 * this->Filled >= this->Slots.size() && this->Slots.size() < Ways * MaximumSets())
    {
      this->Grow();
    }
    this->Key.Value = value;
    this->File(this->Key);
  }

private:
  static constexpr std::size_t FirstSets = std::size_t(1) << 10;
  static std::size_t MaximumSets()
  {
    static const std::size_t sets = std::max(std::size_t(1) << (MostSetsLog2 - 3),
      (std::size_t(1) << MostSetsLog2) / std::bit_floor(static_cast<unsigned>(ResolveThreads(0))));
    return sets;
  }
  static constexpr int Ways = 4;
  static constexpr int MaterialBits = 11; // per material, offset by one (Outside is -1)
  static constexpr std::uint64_t Unused = (std::uint64_t(1) << MaterialBits) - 1;
  struct Slot
  {
    std::uint64_t Packed = 0; // 0: empty (no key packs to 0)
    Payload Value{};
  };
  /// The key: 1 + the centre's index in the grid padded by one voxel (31 bits), then the three
  /// materials in order (11 bits each, Unused past count); 0 when it does not fit (then
  /// nothing is cached).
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
    const std::size_t sets = this->Slots.size() / Ways; // a power of two
    return &this->Slots[Ways * (Hash(packed) & (sets - 1))];
  }
  /// Files `entry` first in its set (the least recent goes).
  void File(const Slot& entry)
  {
    Slot* set = this->SetOf(entry.Packed);
    this->Filled += set[Ways - 1].Packed == 0;
    std::copy_backward(set, set + Ways - 1, set + Ways);
    set[0] = entry;
  }
  /// Twice the sets; the entries refiled, each set's least recent first.
  void Grow()
  {
    std::vector<Slot> old(2 * this->Slots.size());
    old.swap(this->Slots);
    this->Filled = 0;
    for (std::size_t s = 0; s < old.size(); s += Ways)
    {
      for (int w = Ways - 1; w >= 0; --w)
      {
        if (old[s + w].Packed != 0)
        {
          this->File(old[s + w]);
        }
      }
    }
  }
  std::vector<Slot> Slots;
  std::size_t Filled = 0;    // slots holding an entry
  std::uint64_t Surface = 0; // the surface of the slots
  Slot Key;                  // the last Find's key (Packed 0: none)
};
} // namespace voxeltet
