// The domain voxels of a level's grid as a bit per voxel, and each domain voxel's rank in voxel
// order (its slot): the clustering keeps its per-domain-voxel arrays (the density, the swap
// queue's thresholds) at the slots, not per voxel of the grid's box.
// Internal to the Clustering stage.
#pragma once

#include "Common/LabelGrid.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace voxeltet
{
namespace cvd
{
/// The set bits of x. std::popcount is a libgcc call without the POPCNT instruction (not in
/// this build's baseline x86-64; 2 % of the sphere's clustering in perf): the SWAR count, inline.
inline int CountBits(std::uint64_t x)
{
  x = x - ((x >> 1) & 0x5555555555555555ull);
  x = (x & 0x3333333333333333ull) + ((x >> 2) & 0x3333333333333333ull);
  x = (x + (x >> 4)) & 0x0F0F0F0F0F0F0F0Full;
  return static_cast<int>((x * 0x0101010101010101ull) >> 56);
}

struct DomainIndex
{
  std::vector<std::uint64_t> Domain; // one bit per voxel: in the domain
  std::vector<std::uint32_t>
    DomainBefore; // per word of Domain: the domain voxels before it; then all

  /// From material (the domain: not Outside).
  void Build(const std::vector<std::int32_t>& material)
  {
    const std::size_t n = material.size();
    const std::size_t words = n / 64 + 1;
    Domain.assign(words, 0);
    DomainBefore.assign(words + 1, 0);
    std::uint32_t domain = 0;
    for (std::size_t w = 0; w < words; ++w)
    {
      DomainBefore[w] = domain;
      std::uint64_t bits = 0;
      for (std::size_t p = 64 * w; p < std::min(n, 64 * w + 64); ++p)
      {
        bits |= static_cast<std::uint64_t>(material[p] != Outside) << (p & 63);
      }
      Domain[w] = bits;
      domain += static_cast<std::uint32_t>(CountBits(bits));
    }
    DomainBefore[words] = domain;
  }
  std::size_t NumberOfDomainVoxels() const { return DomainBefore.back(); }
  bool InDomain(std::size_t p) const { return (Domain[p >> 6] >> (p & 63)) & 1; }
  /// The index of a domain voxel's value: the number of domain voxels before it.
  std::size_t Slot(std::size_t p) const
  {
    const std::uint64_t below = (std::uint64_t(1) << (p & 63)) - 1;
    return DomainBefore[p >> 6] + static_cast<std::size_t>(CountBits(Domain[p >> 6] & below));
  }
};
} // namespace cvd
} // namespace voxeltet
