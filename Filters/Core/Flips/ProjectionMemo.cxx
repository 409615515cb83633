// ProjectionMemo (SurfaceFitting.h): a sweep's patch and curve projections kept by their exact
// query (materials, point, radius), so that a projection asked again in the sweep is not solved
// again; and ProjectOntoTarget, the projection itself.
#include "Flips/SurfaceFitting.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <limits>

namespace voxeltet
{
bool ProjectOntoTarget(const SurfaceTarget& target,
  const std::vector<std::int32_t>& materials,
  const Vec3& p,
  double radius,
  Vec3& out)
{
  return materials.size() == 2 ? target.ProjectOntoPatch(materials[0], materials[1], p, radius, out)
                               : target.ProjectOntoCurve(materials, p, radius, out);
}

std::uint64_t ProjectionMemo::Hash(const Query& q)
{
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (std::int32_t m : q.Materials)
    h = (h ^ static_cast<std::uint32_t>(m)) * 0x100000001B3ull;
  for (std::uint64_t b : q.Bits)
    h = (h ^ b ^ (b >> 29)) * 0x100000001B3ull;
  return h ^ (h >> 32);
}

void ProjectionMemo::Prepare(int threads)
{
  std::vector<Entry>().swap(this->Known);
  std::vector<std::uint32_t>().swap(this->Index);
  this->Fresh.assign(std::max(threads, 1), {});
  this->Counts.assign(std::max(threads, 1), { 0, 0 });
}

bool ProjectionMemo::MakeQuery(const std::vector<std::int32_t>& materials,
  const Vec3& p,
  double radius,
  Query& q)
{
  q.Materials.fill(std::numeric_limits<std::int32_t>::min());
  std::copy_n(
    materials.begin(), std::min(materials.size(), q.Materials.size()), q.Materials.begin());
  std::memcpy(q.Bits.data(), p.data(), 3 * sizeof(double));
  std::memcpy(&q.Bits[3], &radius, sizeof(double));
  return materials.size() <= q.Materials.size();
}

const ProjectionMemo::Entry* ProjectionMemo::Find(const Query& q) const
{
  if (this->Index.empty())
  {
    return nullptr;
  }
  const std::size_t mask = this->Index.size() - 1;
  for (std::size_t at = Hash(q) & mask;; at = (at + 1) & mask)
  {
    const std::uint32_t slot = this->Index[at];
    if (slot == 0)
    {
      return nullptr;
    }
    if (this->Known[slot - 1].Key == q)
    {
      return &this->Known[slot - 1];
    }
  }
}

void ProjectionMemo::File(const Entry& e)
{
  const std::size_t mask = this->Index.size() - 1;
  std::size_t at = Hash(e.Key) & mask;
  for (; this->Index[at] != 0; at = (at + 1) & mask)
  {
    if (this->Known[this->Index[at] - 1].Key == e.Key)
    {
      return; // two threads solved it: the same answer
    }
  }
  this->Known.push_back(e);
  this->Index[at] = static_cast<std::uint32_t>(this->Known.size());
}

bool ProjectionMemo::Project(const SurfaceTarget& target,
  int thread,
  const std::vector<std::int32_t>& materials,
  const Vec3& p,
  double radius,
  Vec3& out,
  bool keep)
{
  Entry e;
  const bool memorable = MakeQuery(materials, p, radius, e.Key);
  // Only the answers merged before this loop are read here: no other thread writes them now.
  if (const Entry* known = memorable ? this->Find(e.Key) : nullptr)
  {
    ++this->Counts[thread][0];
    out = known->Point;
    return known->Found;
  }
  e.Found = ProjectOntoTarget(target, materials, p, radius, e.Point);
  ++this->Counts[thread][1];
  if (memorable && keep)
  {
    this->Fresh[thread].push_back(e);
  }
  out = e.Point;
  return e.Found;
}

void ProjectionMemo::Merge()
{
  std::size_t total = this->Known.size();
  for (const auto& fresh : this->Fresh)
  {
    total += fresh.size();
  }
  if (2 * total > this->Index.size())
  {
    // At most half full: the index refiled at the next power of two of twice the answers.
    this->Index.assign(std::bit_ceil(std::max<std::size_t>(2 * total, 1024)), 0);
    const std::size_t mask = this->Index.size() - 1;
    for (std::size_t i = 0; i < this->Known.size(); ++i)
    {
      std::size_t at = Hash(this->Known[i].Key) & mask;
      while (this->Index[at] != 0)
      {
        at = (at + 1) & mask;
      }
      this->Index[at] = static_cast<std::uint32_t>(i + 1);
    }
  }
  this->Known.reserve(total);
  for (std::size_t t = 0; t < this->Fresh.size(); ++t)
  {
    this->HitCount += this->Counts[t][0];
    this->SolvedCount += this->Counts[t][1];
    for (const Entry& e : this->Fresh[t])
    {
      this->File(e);
    }
    // Freed, not cleared: a loop's answers are megabytes, held otherwise through the fit's
    // later arrays (the next loop's lists grow again from empty).
    std::vector<Entry>().swap(this->Fresh[t]);
    this->Counts[t] = { 0, 0 };
  }
}
} // namespace voxeltet
