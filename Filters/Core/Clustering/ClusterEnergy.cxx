// The energy model (Documentation/Algorithm.md section 3, paper eqs. 9-11):
//   ClusterSums::Add   the O(1) update of a cluster's sums by one voxel
//   Choose             the label set a constrained site lies on (eq. 11 refined)
//   Site, Energy       z_i and E_i = Q_i - 2 z_i.S_i + M_i |z_i|^2, with one voxel added or
//                      removed when asked
//   Delta, MoveDelta   the closed forms the swap passes use for a move's gain
#include "Clustering/ClusterEnergy.h"

#include "Common/Vec3.h"

#include <algorithm>
#include <limits>

namespace voxeltet
{
namespace cvd
{
namespace
{
// The label set a constrained site lies on (a refinement of paper eq. 11): among the cluster's
// boundary voxels of the highest class, those of the heaviest label set (ties: smallest key),
// so that a cluster touching two separate interfaces of one class keeps its site on one of
// them instead of between them. `e` is added (sign 1) or removed (sign -1) first.
struct Choice
{
  int Class = 1;
  double Mass = 0;
  Vec3 MassBeta{ 0, 0, 0 };
  std::uint64_t LabelSet = 0;

  void Offer(int cls, double mass, const Vec3& massBeta, std::uint64_t labelSet)
  {
    if (cls > Class || (cls == Class && (mass > Mass || (mass == Mass && labelSet < LabelSet))))
    {
      Class = cls;
      Mass = mass;
      MassBeta = massBeta;
      LabelSet = labelSet;
    }
  }
};

Choice Choose(const ClusterSums& c, const Element* e, int sign)
{
  Choice best;
  bool matched = false;
  for (const BoundarySums& b : c.Boundary)
  {
    if (e && e->Class >= 2 && b.LabelSet == e->LabelSet)
    {
      matched = true;
      if (b.Count + sign > 0)
      {
        const double m = sign * e->Mass;
        best.Offer(b.Class,
          b.Mass + m,
          { b.MassBeta[0] + m * e->Beta[0],
            b.MassBeta[1] + m * e->Beta[1],
            b.MassBeta[2] + m * e->Beta[2] },
          b.LabelSet);
      }
    }
    else
    {
      best.Offer(b.Class, b.Mass, b.MassBeta, b.LabelSet);
    }
  }
  if (e && e->Class >= 2 && !matched && sign > 0)
  {
    best.Offer(e->Class,
      e->Mass,
      { e->Mass * e->Beta[0], e->Mass * e->Beta[1], e->Mass * e->Beta[2] },
      e->LabelSet);
  }
  return best;
}
} // namespace

void ClusterSums::Add(const Element& e, int sign)
{
  const double m = sign * e.Mass;
  Mass += m;
  Inertia += sign * e.Inertia;
  for (int a = 0; a < 3; ++a)
  {
    Moment[a] += m * e.Gamma[a];
  }
  Size += sign;
  if (e.Class < 2)
  {
    return;
  }
  auto it = std::find_if(Boundary.begin(),
    Boundary.end(),
    [&e](const BoundarySums& b) { return b.LabelSet == e.LabelSet; });
  if (it == Boundary.end())
  {
    Boundary.push_back(BoundarySums{ e.LabelSet, e.Class, 0, 0, { 0, 0, 0 } });
    it = Boundary.end() - 1;
  }
  it->Count += sign;
  it->Mass += m;
  for (int a = 0; a < 3; ++a)
  {
    it->MassBeta[a] += m * e.Beta[a];
  }
  if (it->Count == 0)
  {
    *it = Boundary.back();
    Boundary.pop_back();
  }
}

int EnergyModel::TopClass(const ClusterSums& c) const
{
  return Choose(c, nullptr, 0).Class;
}

std::uint64_t EnergyModel::SiteLabelSet(const ClusterSums& c) const
{
  return Choose(c, nullptr, 0).LabelSet;
}

Vec3 EnergyModel::Site(const ClusterSums& c) const
{
  const Choice choice = Constrain ? Choose(c, nullptr, 0) : Choice{};
  if (choice.Class >= 2) // paper eq. 11: the mean of beta_p on the chosen label set
  {
    return { choice.MassBeta[0] / choice.Mass,
      choice.MassBeta[1] / choice.Mass,
      choice.MassBeta[2] / choice.Mass };
  }
  return { c.Moment[0] / c.Mass, c.Moment[1] / c.Mass, c.Moment[2] / c.Mass }; // eq. 10
}

void EnergyModel::Refresh(ClusterSums& c) const
{
  const Choice choice = Constrain ? Choose(c, nullptr, 0) : Choice{};
  c.Constrained = choice.Class >= 2 && c.Size > 0;
  if (c.Constrained)
  {
    c.ConstrainedSite = { choice.MassBeta[0] / choice.Mass,
      choice.MassBeta[1] / choice.Mass,
      choice.MassBeta[2] / choice.Mass };
  }
  c.Centroid = { c.Moment[0] / c.Mass, c.Moment[1] / c.Mass, c.Moment[2] / c.Mass };
  c.Energy = Energy(c, nullptr, 0);
}

double EnergyModel::Energy(const ClusterSums& c, const Element* e, int sign) const
{
  // E_i = Q_i - 2 z_i.S_i + M_i |z_i|^2 of C_i with e added (sign 1) or removed (sign -1).
  const int size = c.Size + (e ? sign : 0);
  if (size <= 0)
  {
    return 0;
  }
  if (!e)
  {
    const Vec3 z = Site(c);
    return c.Inertia - 2 * Dot(z, c.Moment) + c.Mass * Dot(z, z);
  }
  const double m = sign * e->Mass;
  const double mass = c.Mass + m;
  const double inertia = c.Inertia + sign * e->Inertia;
  const Vec3 moment{
    c.Moment[0] + m * e->Gamma[0], c.Moment[1] + m * e->Gamma[1], c.Moment[2] + m * e->Gamma[2]
  };
  Vec3 z;
  if (Constrain && e->Class < 2 && c.Constrained)
  {
    z = c.ConstrainedSite; // an interior voxel does not move a constrained site
  }
  else
  {
    const Choice choice =
      Constrain && (e->Class >= 2 || !c.Boundary.empty()) ? Choose(c, e, sign) : Choice{};
    const double inverse = 1.0 / (choice.Class >= 2 ? choice.Mass : mass);
    const Vec3& sum = choice.Class >= 2 ? choice.MassBeta : moment;
    z = { sum[0] * inverse, sum[1] * inverse, sum[2] * inverse };
  }
  return inertia - 2 * Dot(z, moment) + mass * Dot(z, z);
}

double EnergyModel::Delta(const ClusterSums& c, const Element& e, int sign) const
{
  // E(C_i with e added or removed) - E_i. An interior voxel leaves a constrained site where it
  // is (the change is then its own term) and moves a centroid G by a known amount:
  // E(C + p) - E(C) = m M / (M + m) |gamma_p - G|^2, and likewise for a removal. These closed
  // forms are also free of the cancellation of Q - 2 z.S + M |z|^2.
  if (e.Class >= 2 || c.Size + sign <= 0)
  {
    return Energy(c, &e, sign) - c.Energy;
  }
  if (c.Constrained && Constrain)
  {
    return sign * e.Mass * SquaredDistance(e.Gamma, c.ConstrainedSite);
  }
  return sign * e.Mass * c.Mass / (c.Mass + sign * e.Mass) * SquaredDistance(e.Gamma, c.Centroid);
}

double EnergyModel::MoveDelta(const ClusterSums& from,
  const ClusterSums& to,
  const Element& e) const
{
  return from.Size > 1 ? Delta(from, e, -1) + Delta(to, e, 1)
                       : std::numeric_limits<double>::infinity();
}
} // namespace cvd
} // namespace voxeltet
