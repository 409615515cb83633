// The energy model of the clustering (Documentation/Algorithm.md section 3, paper eqs. 9-11),
// free of the grid: a voxel is an Element, a cluster is its ClusterSums, and EnergyModel says
// where a cluster's site lies and what moving one voxel between two clusters costs, in O(1).
//   Element         one voxel p: m_p, gamma_p, m_p |gamma_p|^2, its class, beta_p, its label set
//   ClusterSums     M_i, S_i, Q_i of a cluster C_i, its boundary sums per label set (eq. 11)
//   EnergyModel     Site (eq. 10 or 11), Energy E_i = Q_i - 2 z_i.S_i + M_i |z_i|^2 (eq. 9),
//                   Delta (E_i with one voxel added or removed), MoveDelta (a move's gain)
// Internal to the Clustering stage.
#pragma once

#include "Common/LabelGrid.h"

#include <array>
#include <cstdint>
#include <vector>

namespace voxeltet
{
namespace cvd
{
/// One voxel p as an element of the energy, and for a boundary voxel (Class >= 2) its label set
/// (its and its 6 neighbours' labels).
struct Element
{
  double Mass = 0;          // m_p
  Vec3 Gamma{ 0, 0, 0 };    // gamma_p, the voxel centre
  double Inertia = 0;       // m_p |gamma_p|^2
  int Class = 1;            // 1 interior .. 4 junction point
  Vec3 Beta{ 0, 0, 0 };     // beta_p: the mean of the voxel's faces on dO (Class >= 2 only)
  std::uint64_t LabelSet{}; // the key of its label set (Class >= 2 only; never 0)
  /// Class 2 only (else 0): per axis, +1 or -1 when the voxel's faces on dO face one way along
  /// it, 0 when both ways or neither; oriented from the smaller label of the interface's pair to
  /// the larger (the voxels on both sides of one interface face one way).
  std::array<std::int8_t, 3> Normal{ 0, 0, 0 };
};

/// The voxels of one label set in one cluster that face one way along one axis (Normal[a] of
/// +1, or -1): the two sides of a thin part (Documentation/Algorithm.md section 3).
struct SideSums
{
  std::int32_t Count = 0;
  double Mass = 0;
  Vec3 MassBeta{ 0, 0, 0 };
  Vec3 MassNormal{ 0, 0, 0 }; // sum of m_p Normal_p
};

/// The boundary voxels of one cluster that share one label set (one interface, junction curve
/// or junction point): their count, mass and sum of m_p beta_p (paper eq. 11).
struct BoundarySums
{
  std::uint64_t LabelSet = 0;
  int Class = 2;
  std::int32_t Count = 0;
  double Mass = 0;
  Vec3 MassBeta{ 0, 0, 0 };
  Vec3 MassNormal{ 0, 0, 0 };
  /// Per side, 2a: Normal[a] = +1, 2a + 1: Normal[a] = -1; made (6 zero sides) by the first
  /// voxel that faces one, so empty for a junction's set (Class 3, 4 have no Normal): 96 bytes
  /// instead of 456 per such set (aal N 5000: the clusters' sums 24.4 MB at the stage's peak).
  std::vector<SideSums> Sides;

  /// Side s (zero when Sides is empty).
  const SideSums& Side(int s) const;
  /// Adds (sign 1) or removes (sign -1) one voxel of this label set.
  void Add(const Element& e, int sign);
};

inline const SideSums NoSide{};

inline const SideSums& BoundarySums::Side(int s) const
{
  return this->Sides.empty() ? NoSide : this->Sides[s];
}

/// The sums of one cluster C_i: M_i, S_i = sum m_p gamma_p, Q_i = sum m_p |gamma_p|^2, the
/// boundary sums per label set, and what EnergyModel::Refresh caches from them.
struct ClusterSums
{
  double Mass = 0;          // M_i
  Vec3 Moment{ 0, 0, 0 };   // S_i
  double Inertia = 0;       // Q_i
  std::int32_t Size = 0;    // voxel count
  double Energy = 0;        // E_i (cached)
  bool Constrained = false; // the site is on a label set (eq. 11), at ConstrainedSite
  Vec3 ConstrainedSite{ 0, 0, 0 };
  Vec3 Centroid{ 0, 0, 0 }; // S_i / M_i (cached, for Delta)
  std::vector<BoundarySums> Boundary;
  /// What Refresh found for the site's choice (ClusterEnergy.cxx, Choose), valid until the next
  /// Add: the two label sets of highest key (indices into Boundary, -1: none) and the mass and
  /// sum of m_p beta_p each gives as it is. A voxel added or removed changes one set's key only,
  /// so the choice with it is decided by these two and that set, not by a scan of all.
  struct TopSet
  {
    int Index = -1;
    double Mass = 0;
    Vec3 MassBeta{ 0, 0, 0 };
  };
  std::array<TopSet, 2> Top{};
  bool TopValid = false;

  /// Adds (sign 1) or removes (sign -1) one voxel.
  void Add(const Element& e, int sign);
};

class EnergyModel
{
public:
  /// constrain: sites of boundary clusters on their label set (eq. 11), else centroids (eq. 10).
  /// spacing: the voxel size in the model's length unit (the sides of a thin part are told
  /// apart up to a thickness in voxels, see the .cxx).
  explicit EnergyModel(bool constrain, const Vec3& spacing = { 1, 1, 1 });
  bool Constrained() const { return Constrain; }

  /// The site z_i: eq. 11 on the chosen label set (see the .cxx), else eq. 10, the centroid.
  Vec3 Site(const ClusterSums& c) const;
  /// The highest voxel class present in the cluster (1 interior .. 4 junction point).
  int TopClass(const ClusterSums& c) const;
  /// The key of the label set the site is constrained to (0 for an interior cluster).
  std::uint64_t SiteLabelSet(const ClusterSums& c) const;
  /// E_i of c, or of c with e added (sign 1) or removed (sign -1) when e is given.
  double Energy(const ClusterSums& c, const Element* e, int sign) const;
  /// E(c with e added (sign 1) or removed (sign -1)) - E(c), from the cached values.
  double Delta(const ClusterSums& c, const Element& e, int sign) const;
  /// The change of E_from + E_to when e moves from `from` to `to` (+inf when it would empty
  /// `from`).
  double MoveDelta(const ClusterSums& from, const ClusterSums& to, const Element& e) const;
  /// Recomputes the cached site choice and energy of a cluster after its sums changed.
  void Refresh(ClusterSums& c) const;
  /// The site the gain of an interior voxel (Class 1) is measured from: the constrained site,
  /// else the centroid.
  const Vec3& InteriorSite(const ClusterSums& c) const
  {
    return c.Constrained && Constrain ? c.ConstrainedSite : c.Centroid;
  }
  /// Delta for an interior voxel of mass m at squared distance d2 from InteriorSite(c), when
  /// c.Size + sign > 0 (inline: the swap passes' closed form). An interior voxel leaves a
  /// constrained site where it is, and moves a centroid G by a known amount:
  /// E(C + p) - E(C) = m M / (M + m) |gamma_p - G|^2, and likewise for a removal.
  double InteriorDelta(const ClusterSums& c, double m, double d2, int sign) const
  {
    return c.Constrained && Constrain ? sign * m * d2
                                      : sign * m * c.Mass / (c.Mass + sign * m) * d2;
  }

private:
  bool Constrain;
  Vec3 SideGap; // per axis: the largest distance between the two sides of a thin part
};
} // namespace cvd
} // namespace voxeltet
