// FlipSession.h: the queue's last step, the edge contraction and the re-insertion of its removed
// vertex (Documentation/Algorithm.md section 5, "contraction"; EdgeContraction.h): onto one end
// of the edge, or onto a point between the ends when both may slide along it.
#include "Flips/FlipSession.h"

#include "Flips/FastQuality.h"
#include "Flips/SurfaceTarget.h"
#include "Flips/VertexConstraint.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace voxeltet
{
namespace flipsession
{
namespace
{
/// The removed vertex goes back at the midpoint of the best of this many longest interface
/// edges (section 5, contraction: measured against the interior edges).
constexpr int InsertionCandidates = 16;
/// Only tets below this fraction of TargetQuality try the contractions onto a point between
/// the ends or along the kept vertex's curve (section 5, contraction: below 0.5, the
/// contraction's own fraction, they left more voxels misclassified on HarvardOxford N 5000).
constexpr double BetweenFraction = 0.3;

/// The worst of the qualities of the tets around any of the vertices.
double WorstAround(const TetTopology& topo,
  const std::vector<double>& q,
  std::initializer_list<int> vs)
{
  double worst = std::numeric_limits<double>::infinity();
  for (int v : vs)
  {
    for (int t : topo.VertexTets(v))
    {
      worst = std::min(worst, q[t]);
    }
  }
  return worst;
}
} // namespace

bool Session::BestContraction(int t, EdgeContraction& best, std::vector<double>& q)
{
  // The contraction of an edge of t whose new tets' worst is best and above its old tets',
  // that keeps every material's topology, fits the contraction's budget, keeps the mesh valid
  // and misclassifies no voxel more (the checks in the order of their cost).
  EdgeContraction c;
  std::vector<double> trial;
  double bestWorst = InvalidRank;
  best.Removed = -1;
  for (int a : this->Topo.Tet(t))
  {
    for (int b : this->Topo.Tet(t))
    {
      if (a == b || !ProposeContraction(this->Topo, a, b, c))
      {
        continue;
      }
      double old = std::numeric_limits<double>::infinity();
      for (int o : c.Old)
      {
        old = std::min(old, this->Q[o]);
      }
      const double bar = std::max(old, bestWorst); // the old tets' worst, or the best so far
      trial.clear();
      double worst = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < c.New.size() && worst > bar; ++i)
      {
        const auto& v = c.New[i].V;
        trial.push_back(this->Ctx.Quality(v[0], v[1], v[2], v[3]));
        worst = std::min(worst, trial.back());
      }
      if (worst > bar && this->Contraction.Allows(this->Topo, a, this->Topo.Point(b)) &&
          ContractionKeepsMaterials(this->Topo, c) && this->Topo.IsValidContraction(c.Old, c.New) &&
          ContractionKeepsVoxels(*this->Labels, this->Topo, c, this->RescueSlack(t)))
      {
        std::swap(best, c);
        std::swap(q, trial);
        bestWorst = worst;
      }
    }
  }
  if (this->Q[t] < RankOf(this->P.Measure, BetweenFraction * this->P.TargetQuality))
  {
    this->BestContractionBetween(t, best, q, bestWorst);
  }
  return best.Removed >= 0;
}

bool Session::MayContractBetween(int a, int b) const
{
  // Both ends on the same patch or curve (or both interior) and free to slide: a point of the
  // edge is then on it. Corners and fixed vertices stay where they are.
  return this->Classes[a] == this->Classes[b] && this->Classes[a] < 3 &&
         this->Constraints[a].Mobility != VertexConstraint::Fixed &&
         this->Constraints[b].Mobility != VertexConstraint::Fixed &&
         MaterialsAround(this->Topo, a) == MaterialsAround(this->Topo, b);
}

void Session::BestContractionBetween(int t,
  EdgeContraction& best,
  std::vector<double>& q,
  double& bestWorst)
{
  // Section 5, contraction: a onto b with b moved to where the worst new tet is best, along
  // the edge (both ends on one patch or curve) or along b's curve, when that beats the
  // contractions onto an end and the old tets.
  EdgeContraction c;
  const std::array<int, 4> tet = this->Topo.Tet(t);
  for (int a : tet)
  {
    for (int b : tet)
    {
      std::vector<Vec3> ends; // where b may go
      if (a < b && this->MayContractBetween(a, b))
      {
        ends.push_back(this->Topo.Point(a));
      }
      if (a != b && this->Classes[b] == 2 &&
          this->Constraints[b].Mobility == VertexConstraint::Curve)
      {
        // b's curve neighbours (JunctionCurve: (w1, b), (b, w2)) other than a (toward a: only
        // along the edge, above).
        for (const CurveSegment& s : JunctionCurve(this->Topo, b))
        {
          const Vec3& end = s[0] == this->Topo.Point(b) ? s[1] : s[0];
          if (end != this->Topo.Point(a))
          {
            ends.push_back(end);
          }
        }
      }
      for (const Vec3& to : ends)
      {
        Vec3 at{ 0, 0, 0 };
        const double worst = BestContractionPoint(this->Topo, this->P.Measure, a, b, to, at);
        if (!(worst > std::max(bestWorst, WorstAround(this->Topo, this->Q, { a, b }))))
        {
          continue;
        }
        if (this->Contraction.Allows(this->Topo, { { a, at }, { b, at } }) &&
            ProposeContractionBetween(this->Topo, this->Labels, a, b, at, c))
        {
          std::swap(best, c);
          q = ContractionRanks(this->Topo, this->P.Measure, best);
          bestWorst = worst;
        }
      }
    }
  }
}

bool Session::TryDropIsland(int t)
{
  // A tet with no face neighbour is an island of its material hanging on the mesh by edges or
  // vertices (HarvardOxford N 50000's two worst tets): no flip, peel, relocation or
  // contraction removes it. Flat (TryContract's floor), it goes whole within the peels' volume
  // budget, which also bounds the voxels it held; its vertices stay in other tets (N exact).
  const std::array<int, 4> tet = this->Topo.Tet(t);
  const std::int32_t m = this->Topo.Material(t);
  const double dv = this->Topo.Volume(t);
  if (!IsIsland(this->Topo, t) || !this->Budget.Allows(m, dv, this->Budget.Volume(m)))
  {
    return false;
  }
  const std::array<int, 4> before = this->DerivedClasses(tet);
  FlipCandidate cand;
  cand.Kind = FlipKind::BoundaryPeel;
  cand.Old = { t };
  this->Apply(cand, {}); // counts it; Reclassify pushes the vertices' stars
  this->Budget.Charge(m, dv);
  this->Reclassify(tet, before); // a vertex may have lost m
  return true;
}

bool Session::TryContract(int t)
{
  // Section 5, contraction: where the relocation failed on a tet below ContractionFraction of
  // the target, the best contraction of one of its edges, and its removed vertex put back at
  // the midpoint of a long interface edge; taken when both raise the worst tet of what they
  // replace.
  if (!this->LastResort(t) || !(this->Q[t] < this->ContractBelow))
  {
    return false;
  }
  // A very bad tet's contraction may misclassify voxels, within the rescue's allowance.
  struct Slack
  {
    RelocationBudget& Budget;
    ~Slack() { this->Budget.AllowVoxelLoss(0); }
  } slack{ this->Contraction };
  this->Contraction.AllowVoxelLoss(this->RescueSlack(t));
  EdgeContraction best;
  std::vector<double> q;
  VertexInsertion insertion;
  if (this->TryDropIsland(t))
  {
    return true;
  }
  if (!this->BestContraction(t, best, q))
  {
    return false;
  }
  std::vector<int> changed = best.Old; // the tets the contraction changes
  changed.insert(changed.end(), best.Moved.begin(), best.Moved.end());
  std::sort(changed.begin(), changed.end());
  if (!ProposeInsertion(this->Topo,
        best.Removed,
        changed,
        this->Q,
        this->RelocateBelow,
        this->P.Measure,
        InsertionCandidates,
        true,
        insertion))
  {
    return false;
  }
  double old = std::numeric_limits<double>::infinity();
  for (const auto& cavity : { changed, insertion.Old })
  {
    for (int o : cavity)
    {
      old = std::min(old, this->Q[o]);
    }
  }
  const double worst = std::min(*std::min_element(q.begin(), q.end()),
    *std::min_element(insertion.Quality.begin(), insertion.Quality.end()));
  if (!(worst > old))
  {
    return false;
  }
  const Vec3 at = best.Moves ? best.At : this->Topo.Point(best.Kept);
  std::vector<RelocationBudget::Move> moves{ { best.Removed, at } };
  if (best.Moves)
  {
    moves.push_back({ best.Kept, at });
  }
  this->Contraction.Allows(this->Topo, moves); // the best's
  this->Contraction.Charge();
  this->RescueVoxels -= this->Contraction.LastVoxelLoss();
  this->ApplyContraction(best, q, insertion);
  return true;
}

void Session::ApplyContraction(const EdgeContraction& c,
  const std::vector<double>& q,
  const VertexInsertion& insertion)
{
  std::vector<int> touched, star; // the tets around the changed ones, and their vertices
  std::vector<int> changed = c.Old;
  changed.insert(changed.end(), insertion.Old.begin(), insertion.Old.end());
  changed.insert(changed.end(), c.Moved.begin(), c.Moved.end());
  for (int o : changed)
  {
    for (int f = 0; f < 4; ++f)
    {
      touched.push_back(this->Topo.Neighbor(o, f));
      star.push_back(this->Topo.Tet(o)[f]);
      this->Smoother.Touch(this->Topo.Tet(o)[f]);
    }
  }
  if (c.Moves)
  {
    this->Topo.SetPoint(c.Kept, c.At); // onto the point between the ends
    ++this->Moves[c.Kept];
    for (std::size_t i = 0; i < c.Moved.size(); ++i)
    {
      this->Q[c.Moved[i]] = q[c.New.size() + i];
      touched.push_back(c.Moved[i]);
    }
  }
  const std::vector<int> contracted = this->Topo.Replace(c.Old, c.New);
  this->Topo.SetPoint(c.Removed, insertion.Point); // a has no tet now: its old position goes
  const std::vector<int> split = this->Topo.Replace(insertion.Old, insertion.New);
  this->Q.resize(this->Topo.NumberOfSlots());
  this->Key.resize(this->Topo.NumberOfSlots(), NotQueued);
  for (std::size_t i = 0; i < contracted.size(); ++i)
  {
    this->Q[contracted[i]] = q[i];
  }
  for (std::size_t i = 0; i < split.size(); ++i)
  {
    this->Q[split[i]] = insertion.Quality[i];
  }
  touched.insert(touched.end(), contracted.begin(), contracted.end());
  touched.insert(touched.end(), split.begin(), split.end());
  for (int s : touched)
  {
    if (s >= 0)
    {
      this->Push(s);
    }
  }
  // Every vertex keeps its materials (ContractionKeepsMaterials), hence its class; the removed
  // one has the split edge's now. Their surfaces changed: they slide on the new ones. The
  // removed one is a new vertex for the relocations too: its next one anchors where it is.
  this->Classes[c.Removed] = DeriveVertexClass(this->Topo, c.Removed);
  if (!this->Given.empty())
  {
    this->Given[c.Removed] = this->Classes[c.Removed];
  }
  this->Model.Recapture(this->Topo, c.Removed);
  this->Relocation.Forget(c.Removed);
  ++this->Moves[c.Removed];
  for (int w : star)
  {
    this->Model.Refresh(this->Topo, w);
    this->Constraints[w] = this->ConstraintOf(w);
  }
  ++this->R.Flips[static_cast<int>(FlipKind::EdgeContraction)];
}
} // namespace flipsession
} // namespace voxeltet
