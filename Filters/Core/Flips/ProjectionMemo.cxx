// ProjectionMemo (SurfaceFitting.h): the fit's and the smoother's patch and curve projections
// kept by their exact query (materials, point, radius), so that a projection asked again in a
// later sweep is not solved again. Two generations (Recent, Older) bound its memory.
#include "Flips/SurfaceFitting.h"

#include <algorithm>
#include <cstring>
#include <limits>

namespace voxeltet
{
std::size_t ProjectionMemo::Hash::operator()(const Query& q) const
{
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (std::int32_t m : q.Materials)
    h = (h ^ static_cast<std::uint32_t>(m)) * 0x100000001B3ull;
  for (std::uint64_t b : q.Bits)
    h = (h ^ b ^ (b >> 29)) * 0x100000001B3ull;
  return static_cast<std::size_t>(h ^ (h >> 32));
}

void ProjectionMemo::Prepare(int threads, std::size_t limit)
{
  this->Limit = std::max<std::size_t>(limit, 1);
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

const ProjectionMemo::Answer* ProjectionMemo::Find(const Query& q, bool& older) const
{
  const auto recent = this->Recent.find(q);
  older = recent == this->Recent.end();
  if (!older)
  {
    return &recent->second;
  }
  const auto before = this->Older.find(q);
  return before != this->Older.end() ? &before->second : nullptr;
}

void ProjectionMemo::File(const Query& q, const Answer& a)
{
  if (this->Recent.size() >= this->Limit)
  {
    this->Older = std::move(this->Recent); // the answers before the latest Limit go
    this->Recent = Map();
  }
  this->Recent.insert({ q, a });
}

ProjectionMemo::Answer ProjectionMemo::Solve(const SurfaceTarget& target,
  const std::vector<std::int32_t>& materials,
  const Vec3& p,
  double radius)
{
  Answer a;
  a.Found = materials.size() == 2
              ? target.ProjectOntoPatch(materials[0], materials[1], p, radius, a.Point)
              : target.ProjectOntoCurve(materials, p, radius, a.Point);
  return a;
}

bool ProjectionMemo::Project(const SurfaceTarget& target,
  int thread,
  const std::vector<std::int32_t>& materials,
  const Vec3& p,
  double radius,
  Vec3& out)
{
  Query q;
  const bool memorable = MakeQuery(materials, p, radius, q);
  // Only the maps merged before this loop are read here: no other thread writes them now.
  bool older = false;
  if (const Answer* known = memorable ? this->Find(q, older) : nullptr)
  {
    ++this->Counts[thread][0];
    out = known->Point;
    if (older)
    {
      this->Fresh[thread].emplace_back(q, *known); // still asked: kept on
    }
    return known->Found;
  }
  const Answer a = Solve(target, materials, p, radius);
  ++this->Counts[thread][1];
  if (memorable)
  {
    this->Fresh[thread].emplace_back(q, a);
  }
  out = a.Point;
  return a.Found;
}

bool ProjectionMemo::ProjectSerial(const SurfaceTarget& target,
  const std::vector<std::int32_t>& materials,
  const Vec3& p,
  double radius,
  Vec3& out)
{
  Query q;
  const bool memorable = MakeQuery(materials, p, radius, q);
  bool older = false;
  if (const Answer* known = memorable ? this->Find(q, older) : nullptr)
  {
    ++this->HitCount; // (an older answer is not filed again: the smoother's points move on)
    out = known->Point;
    return known->Found;
  }
  const Answer a = Solve(target, materials, p, radius);
  ++this->SolvedCount;
  if (memorable)
  {
    this->File(q, a);
  }
  out = a.Point;
  return a.Found;
}

void ProjectionMemo::Merge()
{
  for (std::size_t t = 0; t < this->Fresh.size(); ++t)
  {
    this->HitCount += this->Counts[t][0];
    this->SolvedCount += this->Counts[t][1];
    for (const auto& [query, answer] : this->Fresh[t])
    {
      this->File(query, answer);
    }
    // Freed, not cleared: a loop's answers are megabytes, held otherwise through the fit's
    // later arrays (the next loop's lists grow again from empty).
    std::vector<std::pair<Query, Answer>>().swap(this->Fresh[t]);
    this->Counts[t] = { 0, 0 };
  }
}
} // namespace voxeltet
