// The local connectivity tests (see ClusterConnectivity.h): a path through p enters and leaves
// by two of p's 6-neighbours in the cluster; when those neighbours are connected without p, the
// cluster stays connected without p.
#include "Clustering/ClusterConnectivity.h"

#include <algorithm>

namespace voxeltet
{
namespace cvd
{
namespace
{
// A move whose connectivity the block tests cannot decide gets a flood fill inside the cluster;
// past this many voxels it is refused (conservative: connectivity is never broken).
constexpr std::size_t BfsLimit = 1u << 10;
// The pieces a move would cut off are mostly small: a flood from another target that closes
// within this many voxels without reaching the first proves the cut before the flood from the
// first target goes through the rest of the cluster (up to BfsLimit).
constexpr std::size_t PieceLimit = 64;
} // namespace

void FloodScratch::Begin()
{
  if (Slots.empty() || (++Test >> 32) != 0) // first use, or the stamps ran out: clear
  {
    Slots.assign(std::size_t(1) << SlotBits, 0);
    Test = 1;
  }
}

void ConnectivityTest::PrefetchNeighbours(std::size_t q) const
{
  // q waits in the flood's queue behind the voxels reached before it; when it is taken, the ids
  // of its y and z neighbours (rows and layers away) are loaded: their lines are fetched now.
  const std::size_t n = ClusterId.size();
  for (int a = 1; a < 3; ++a)
  {
    const std::size_t s = static_cast<std::size_t>(Graph.Stride(a));
    if (q + s < n)
    {
      __builtin_prefetch(ClusterId.data() + q + s);
    }
    if (q >= s)
    {
      __builtin_prefetch(ClusterId.data() + q - s);
    }
  }
}

bool ConnectivityTest::CanRemove(std::size_t p, std::int32_t c) const
{
  std::size_t nb[6];
  const int k = Graph.Neighbours(p, nb);
  std::size_t targets[6];
  int n = 0;
  for (int t = 0; t < k; ++t)
  {
    if (LoadId(ClusterId, nb[t]) == c)
    {
      targets[n++] = nb[t];
    }
  }
  if (n <= 1)
  {
    return n == 1;
  }
  return BlockConnected(p, c) || LocallyConnected(p, c, 2) || GloballyConnected(p, c, targets, n);
}

bool ConnectivityTest::BlockConnected(std::size_t p, std::int32_t c) const
{
  // The radius-1 test with bit masks: bit x + 3y + 9z of the 3x3x3 block around p, flooded
  // along the 6 directions (masks stop the x and y shifts from wrapping).
  if (Graph.OnBorder(p))
  {
    return LocallyConnected(p, c, 1);
  }
  std::uint32_t in = 0;
  for (int z = 0, bit = 0; z < 3; ++z)
  {
    for (int y = 0; y < 3; ++y)
    {
      const std::size_t row = p + (y - 1) * Graph.Stride(1) + (z - 1) * Graph.Stride(2) - 1;
      for (int x = 0; x < 3; ++x, ++bit)
      {
        in |= static_cast<std::uint32_t>(LoadId(ClusterId, row + x) == c) << bit;
      }
    }
  }
  in &= ~(1u << 13);
  constexpr std::uint32_t notX0 = 0x6DB6DB6u; // x != 0
  constexpr std::uint32_t notX2 = 0x36DB6DBu; // x != 2
  constexpr std::uint32_t notY0 = 0x7E3F1F8u; // y != 0
  constexpr std::uint32_t notY2 = 0x0FC7E3Fu; // y != 2
  constexpr std::uint32_t faces =
    (1u << 4) | (1u << 10) | (1u << 12) | (1u << 14) | (1u << 16) | (1u << 22);
  const std::uint32_t targets = in & faces;
  std::uint32_t reached = targets & (~targets + 1); // the lowest face neighbour
  for (;;)
  {
    const std::uint32_t grown = reached | ((reached & notX2) << 1) | ((reached & notX0) >> 1) |
                                ((reached & notY2) << 3) | ((reached & notY0) >> 3) |
                                (reached << 9) | (reached >> 9);
    const std::uint32_t next = grown & in;
    if (next == reached)
    {
      return (reached & targets) == targets;
    }
    reached = next;
  }
}

bool ConnectivityTest::LocallyConnected(std::size_t p, std::int32_t c, int radius) const
{
  // Sufficient test in the block of the given radius around p: a path through p enters and
  // leaves by two 6-neighbours, which a path inside the block can then replace.
  const auto& dims = Graph.Dims();
  const int w = 2 * radius + 1;
  int ijk[3];
  Graph.IJK(p, ijk);
  bool in[125];
  for (int z = 0; z < w; ++z)
    for (int y = 0; y < w; ++y)
      for (int x = 0; x < w; ++x)
      {
        const int i = ijk[0] + x - radius, j = ijk[1] + y - radius, k = ijk[2] + z - radius;
        const bool inside = i >= 0 && j >= 0 && k >= 0 && i < dims[0] && j < dims[1] && k < dims[2];
        in[(z * w + y) * w + x] =
          inside && LoadId(ClusterId,
                      p + (x - radius) * Graph.Stride(0) + (y - radius) * Graph.Stride(1) +
                        (z - radius) * Graph.Stride(2)) == c;
      }
  const int centre = (radius * w + radius) * w + radius;
  in[centre] = false;
  const int step[3] = { 1, w, w * w };
  int faceCells[6];
  for (int a = 0; a < 3; ++a)
  {
    faceCells[2 * a] = centre - step[a];
    faceCells[2 * a + 1] = centre + step[a];
  }
  int stack[125];
  int top = 0;
  int wanted = 0;
  for (int f : faceCells)
  {
    wanted += in[f];
    if (in[f] && top == 0)
    {
      stack[top++] = f;
      in[f] = false;
    }
  }
  bool reached[125] = {};
  while (top > 0)
  {
    const int cell = stack[--top];
    reached[cell] = true;
    const int xyz[3] = { cell % w, (cell / w) % w, cell / (w * w) };
    for (int a = 0; a < 3; ++a)
    {
      for (int d = -1; d <= 1; d += 2)
      {
        const int v = xyz[a] + d;
        const int other = cell + d * step[a];
        if (v >= 0 && v < w && in[other])
        {
          in[other] = false;
          stack[top++] = other;
        }
      }
    }
  }
  int found = 0;
  for (int f : faceCells)
  {
    found += reached[f];
  }
  return found == wanted;
}

bool ConnectivityTest::GloballyConnected(std::size_t p,
  std::int32_t c,
  const std::size_t* targets,
  int n) const
{
  // From the first target, inside c without p, until every target is reached (or BfsLimit).
  // First the short floods from the other targets: one that closes without the first target
  // proves two pieces, which the flood from the first would refuse as well (the same answer).
  for (int t = 1; t < n; ++t)
  {
    if (ClosedPiece(p, c, targets[t], targets[0]))
    {
      return false;
    }
  }
  std::vector<std::size_t>& visited = Scratch.Queue;
  visited.assign({ p, targets[0] });
  Scratch.Begin();
  Scratch.Insert(p);
  Scratch.Insert(targets[0]);
  int found = 1;
  Graph.FloodFill(
    visited,
    1,
    [&](std::size_t, std::size_t q)
    {
      if (LoadId(ClusterId, q) != c || !Scratch.Insert(q))
      {
        return false;
      }
      found += static_cast<int>(std::count(targets, targets + n, q));
      PrefetchNeighbours(q);
      return true;
    },
    [&] { return found < n && visited.size() < BfsLimit; });
  return found == n;
}

bool ConnectivityTest::ClosedPiece(std::size_t p,
  std::int32_t c,
  std::size_t start,
  std::size_t goal) const
{
  // The piece of c without p that holds start, when it has at most PieceLimit voxels and not
  // goal; false when the flood reaches goal or grows past the limit (nothing proven).
  std::vector<std::size_t>& visited = Scratch.Queue;
  visited.assign({ p, start });
  Scratch.Begin();
  Scratch.Insert(p);
  Scratch.Insert(start);
  bool reached = false;
  Graph.FloodFill(
    visited,
    1,
    [&](std::size_t, std::size_t q)
    {
      if (LoadId(ClusterId, q) != c || !Scratch.Insert(q))
      {
        return false;
      }
      reached = reached || q == goal;
      PrefetchNeighbours(q);
      return true;
    },
    [&] { return !reached && visited.size() <= PieceLimit; });
  return !reached && visited.size() <= PieceLimit;
}
} // namespace cvd
} // namespace voxeltet
