// The energy model (Documentation/Algorithm.md section 3, paper eqs. 9-11):
//   ClusterSums::Add   the O(1) update of a cluster's sums by one voxel
//   Choose             the label set a constrained site lies on (eq. 11 refined)
//   Site, Energy       z_i and E_i = Q_i - 2 z_i.S_i + M_i |z_i|^2, with one voxel added or
//                      removed when asked
//   Delta, MoveDelta   the closed forms the swap passes use for a move's gain
#include "Clustering/ClusterEnergy.h"

#include "Common/Vec3.h"

#include <algorithm>
#include <array>
#include <limits>
#include <utility>

namespace voxeltet
{
namespace cvd
{
namespace
{
// Two sides of one label set: a cluster across a part about as thin as itself (a sheet of two
// voxels, both of whose layers are interface voxels of the same label set) holds voxels that face
// opposite ways, and the mean of their beta_p lies on the mid-surface of the part, off the
// boundary; every site of such a sheet lies on one plane and the dual has no tet there (fuzz seed
// 1, volume 441: the sheet's label grew to 1.8x its voxels through the repairs of the flat stars).
// Along the axis a where both ways are present, the faces are opposed when the net normals of the
// two sides (the voxels not facing -a, those not facing +a) are more than 120 deg apart (a cap
// around a pole also holds voxels facing +a and -a, but both sides face the pole); then the site
// keeps the heavier side. Of several such axes, the one whose lighter side is heaviest.
// Only parts up to MaximumSideGap voxels thick (the mean beta of the two sides that far apart):
// across a thicker part the sites of one cluster's two sides are not all on one plane, and on a
// thick part the choice of a side flips with the moves (the CT liver's vessels, up to 4 voxels
// across: 119 passes instead of 75 without this bound).
constexpr double OpposedCosine = -0.5;
constexpr double MaximumSideGap = 2.5;

// The arithmetic of BoundarySums::Add, shared with BoundaryView: e's mass moments (m = sign x
// its mass) into a label set's or a side's sums.
void AddMoments(double& mass, Vec3& massBeta, Vec3& massNormal, const Element& e, double m)
{
  mass += m;
  for (int a = 0; a < 3; ++a)
  {
    massBeta[a] += m * e.Beta[a];
    massNormal[a] += m * e.Normal[a];
  }
}

// e into (sign 1) or out of (-1) one side it faces; an emptied side is zeroed (no rounding
// residue).
void AddToSide(SideSums& side, const Element& e, int sign)
{
  side.Count += sign;
  if (side.Count == 0)
  {
    side = SideSums{};
    return;
  }
  AddMoments(side.Mass, side.MassBeta, side.MassNormal, e, sign * e.Mass);
}

// One label set's sums as Choose and SideOf read them, with a voxel added or removed on the fly
// (the arithmetic of BoundarySums::Add): only the sides the voxel faces are copied, not the
// whole BoundarySums (a copy and a zeroing of 430 bytes per evaluation were a sixth of aal's
// clustering time).
struct BoundaryView
{
  double Mass = 0;
  Vec3 MassBeta{ 0, 0, 0 };
  Vec3 MassNormal{ 0, 0, 0 };
  std::array<const SideSums*, 6> Sides{};
  std::array<SideSums, 3> Changed{}; // the sides e faces, changed

  BoundaryView(const BoundarySums& b, const Element* e, int sign)
    : Mass(b.Mass)
    , MassBeta(b.MassBeta)
    , MassNormal(b.MassNormal)
  {
    for (int s = 0; s < 6; ++s)
    {
      Sides[s] = &b.Side(s);
    }
    if (e)
    {
      Apply(*e, sign);
    }
  }
  /// A label set new to the cluster, holding e only.
  explicit BoundaryView(const Element& e)
  {
    Sides.fill(&NoSide);
    Apply(e, 1);
  }

private:
  void Apply(const Element& e, int sign)
  {
    AddMoments(Mass, MassBeta, MassNormal, e, sign * e.Mass);
    for (int a = 0; a < 3; ++a)
    {
      if (e.Normal[a] == 0)
      {
        continue;
      }
      const int s = 2 * a + (e.Normal[a] < 0);
      SideSums& side = Changed[a];
      side = *Sides[s];
      Sides[s] = &side;
      AddToSide(side, e, sign);
    }
  }
};

void SideOf(const BoundaryView& b, const Vec3& gap, double& mass, Vec3& massBeta)
{
  mass = b.Mass;
  massBeta = b.MassBeta;
  const SideSums* drop = nullptr;
  double opposed = 0;
  for (int a = 0; a < 3; ++a)
  {
    const SideSums& plus = *b.Sides[2 * a];
    const SideSums& minus = *b.Sides[2 * a + 1];
    if (plus.Count == 0 || minus.Count == 0)
    {
      continue;
    }
    const Vec3 np{ b.MassNormal[0] - minus.MassNormal[0],
      b.MassNormal[1] - minus.MassNormal[1],
      b.MassNormal[2] - minus.MassNormal[2] };
    const Vec3 nm{ b.MassNormal[0] - plus.MassNormal[0],
      b.MassNormal[1] - plus.MassNormal[1],
      b.MassNormal[2] - plus.MassNormal[2] };
    const double dot = Dot(np, nm);
    const double apart = plus.MassBeta[a] / plus.Mass - minus.MassBeta[a] / minus.Mass;
    if (std::abs(apart) > gap[a])
    {
      continue;
    }
    const double lighter = std::min(plus.Mass, minus.Mass);
    if (dot < 0 && dot * dot > OpposedCosine * OpposedCosine * Dot(np, np) * Dot(nm, nm) &&
        lighter > opposed)
    {
      opposed = lighter;
      drop = plus.Mass >= minus.Mass ? &minus : &plus;
    }
  }
  if (drop)
  {
    mass -= drop->Mass;
    for (int a = 0; a < 3; ++a)
    {
      massBeta[a] -= drop->MassBeta[a];
    }
  }
}

// The label set a constrained site lies on (a refinement of paper eq. 11): among the cluster's
// boundary voxels of the highest class, those of the heaviest label set (ties: smallest key),
// so that a cluster touching two separate interfaces of one class keeps its site on one of
// them instead of between them; on that label set, one side when its voxels face opposite ways
// (SideOf). `e` is added (sign 1) or removed (sign -1) first.
struct Choice
{
  int Class = 1;
  double Mass = 0;
  Vec3 MassBeta{ 0, 0, 0 };
  std::uint64_t LabelSet = 0;
};

// A candidate label set's key (class, mass, label set) and their order: the higher class, then
// the heavier, then the smaller key (label sets are distinct in a cluster: a strict total order).
struct Key
{
  int Class = 0;
  double Mass = 0;
  std::uint64_t LabelSet = 0;
};

bool Above(const Key& k, const Key& top)
{
  return k.Class > top.Class ||
         (k.Class == top.Class &&
           (k.Mass > top.Mass || (k.Mass == top.Mass && k.LabelSet < top.LabelSet)));
}

Key KeyOf(const BoundarySums& b)
{
  return { b.Class, b.Mass, b.LabelSet };
}

Choice ChoiceOf(const Key& k, const BoundaryView& view, const Vec3& gap)
{
  Choice choice;
  choice.Class = k.Class;
  choice.LabelSet = k.LabelSet;
  SideOf(view, gap, choice.Mass, choice.MassBeta);
  return choice;
}

// Choose by a scan of every label set of c (e's with e's mass applied as BoundarySums::Add
// would: the same rounding).
Choice ChooseByScan(const ClusterSums& c, const Element* e, int sign, const Vec3& gap)
{
  const BoundarySums* best = nullptr;
  Key top;
  bool bestChanged = false;
  const auto offer = [&](const BoundarySums* b, const Key& k, bool changed)
  {
    if (!best || Above(k, top))
    {
      best = b;
      top = k;
      bestChanged = changed;
    }
  };
  const bool boundary = e && e->Class >= 2;
  bool matched = false;
  for (const BoundarySums& b : c.Boundary)
  {
    if (boundary && b.LabelSet == e->LabelSet)
    {
      matched = true;
      if (b.Count + sign > 0)
      {
        offer(&b, { b.Class, b.Mass + sign * e->Mass, b.LabelSet }, true);
      }
    }
    else
    {
      offer(&b, KeyOf(b), false);
    }
  }
  static const BoundarySums none{};
  if (boundary && !matched && sign > 0)
  {
    offer(&none, { e->Class, 0.0 + sign * e->Mass, e->LabelSet }, true);
  }
  if (!best)
  {
    return Choice{};
  }
  return ChoiceOf(top,
    !bestChanged    ? BoundaryView(*best, nullptr, 0)
    : best == &none ? BoundaryView(*e)
                    : BoundaryView(*best, e, sign),
    gap);
}

// The same choice from the two top sets Refresh found (ClusterSums::Top): e changes the key of
// its own label set only, so the maximum is that set's new key or the highest of the others,
// which is Top[0], or Top[1] when Top[0] is e's set. The sides of an unchanged set are Refresh's.
Choice ChooseFromTop(const ClusterSums& c, const Element* e, int sign, const Vec3& gap)
{
  const bool boundary = e && e->Class >= 2;
  int own = -1;
  for (std::size_t i = 0; boundary && i < c.Boundary.size(); ++i)
  {
    if (c.Boundary[i].LabelSet == e->LabelSet)
    {
      own = static_cast<int>(i);
      break;
    }
  }
  const ClusterSums::TopSet& other = own >= 0 && c.Top[0].Index == own ? c.Top[1] : c.Top[0];
  const Key otherKey = other.Index >= 0 ? KeyOf(c.Boundary[other.Index]) : Key{};
  if (boundary && own >= 0 && c.Boundary[own].Count + sign > 0)
  {
    const BoundarySums& b = c.Boundary[own];
    const Key k{ b.Class, b.Mass + sign * e->Mass, b.LabelSet };
    if (other.Index < 0 || Above(k, otherKey))
    {
      return ChoiceOf(k, BoundaryView(b, e, sign), gap);
    }
  }
  else if (boundary && own < 0 && sign > 0)
  {
    const Key k{ e->Class, 0.0 + sign * e->Mass, e->LabelSet };
    if (other.Index < 0 || Above(k, otherKey))
    {
      return ChoiceOf(k, BoundaryView(*e), gap);
    }
  }
  if (other.Index < 0)
  {
    return Choice{};
  }
  Choice choice;
  choice.Class = otherKey.Class;
  choice.LabelSet = otherKey.LabelSet;
  choice.Mass = other.Mass;
  choice.MassBeta = other.MassBeta;
  return choice;
}

Choice Choose(const ClusterSums& c, const Element* e, int sign, const Vec3& gap)
{
  return c.TopValid ? ChooseFromTop(c, e, sign, gap) : ChooseByScan(c, e, sign, gap);
}

// ClusterSums::Top: the two label sets of highest key and the sides each gives as it is.
void FindTopSets(ClusterSums& c, const Vec3& gap)
{
  c.Top = {};
  Key first, second;
  for (std::size_t i = 0; i < c.Boundary.size(); ++i)
  {
    const Key k = KeyOf(c.Boundary[i]);
    if (c.Top[0].Index < 0 || Above(k, first))
    {
      c.Top[1] = c.Top[0];
      second = first;
      c.Top[0].Index = static_cast<int>(i);
      first = k;
    }
    else if (c.Top[1].Index < 0 || Above(k, second))
    {
      c.Top[1].Index = static_cast<int>(i);
      second = k;
    }
  }
  for (ClusterSums::TopSet& top : c.Top)
  {
    if (top.Index >= 0)
    {
      SideOf(BoundaryView(c.Boundary[top.Index], nullptr, 0), gap, top.Mass, top.MassBeta);
    }
  }
  c.TopValid = true;
}
} // namespace

void ClusterSums::Add(const Element& e, int sign)
{
  TopValid = false;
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
    Boundary.push_back(BoundarySums{});
    it = Boundary.end() - 1;
    it->LabelSet = e.LabelSet;
    it->Class = e.Class;
  }
  it->Add(e, sign);
  if (it->Count == 0)
  {
    if (it != Boundary.end() - 1)
    {
      *it = std::move(Boundary.back());
    }
    Boundary.pop_back();
  }
}

void BoundarySums::Add(const Element& e, int sign)
{
  Count += sign;
  AddMoments(Mass, MassBeta, MassNormal, e, sign * e.Mass);
  for (int a = 0; a < 3; ++a)
  {
    if (e.Normal[a] != 0)
    {
      if (Sides.empty())
      {
        Sides.resize(6);
      }
      AddToSide(Sides[2 * a + (e.Normal[a] < 0)], e, sign);
    }
  }
}

EnergyModel::EnergyModel(bool constrain, const Vec3& spacing)
  : Constrain(constrain)
  , SideGap{ MaximumSideGap * spacing[0], MaximumSideGap * spacing[1], MaximumSideGap * spacing[2] }
{
}

int EnergyModel::TopClass(const ClusterSums& c) const
{
  return Choose(c, nullptr, 0, SideGap).Class;
}

std::uint64_t EnergyModel::SiteLabelSet(const ClusterSums& c) const
{
  return Choose(c, nullptr, 0, SideGap).LabelSet;
}

Vec3 EnergyModel::Site(const ClusterSums& c) const
{
  const Choice choice = Constrain ? Choose(c, nullptr, 0, SideGap) : Choice{};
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
  if (Constrain)
  {
    FindTopSets(c, SideGap);
  }
  const Choice choice = Constrain ? Choose(c, nullptr, 0, SideGap) : Choice{};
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
      Constrain && (e->Class >= 2 || !c.Boundary.empty()) ? Choose(c, e, sign, SideGap) : Choice{};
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
  return InteriorDelta(c, e.Mass, SquaredDistance(e.Gamma, InteriorSite(c)), sign);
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
