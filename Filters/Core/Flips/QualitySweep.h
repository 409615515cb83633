// The mean-quality sweep (Documentation/Algorithm.md section 5, "mean quality"): after the
// worst-first queue, which only works on tets below the target, flips and vertex moves that
// raise the mean ratio (Q4) of the mesh where they keep its bad tets: no tet below the floor
// gets worse, and no new one falls below it (KeepsTheBadTets).
// Vertex moves go through VertexSmoother::Step, so they keep to the vertex's constraint (patch,
// curve, the fit's target curve, corners fixed) and to the smoother's guards.
#pragma once

#include "Flips/Flips.h"
#include "Flips/Smoothing.h"
#include "Flips/TetTopology.h"
#include "Flips/VertexConstraint.h"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

namespace voxeltet
{
class StopFlag;

/// Whether the tets after a change (ranks after) keep those of before below the floor rank:
/// sorted, the after's below the floor are no more than the before's and each is at least the
/// before's of the same place. So no count of tets below a quality up to the floor grows, and
/// the worst of the change stays at least min(its worst before, the floor): with a floor at
/// least the mesh's worst, the mesh's worst tet never gets worse.
bool KeepsTheBadTets(const std::vector<double>& before,
  const std::vector<double>& after,
  double floor);

/// The mean ratio (Q4) of tet t of topo with vertex v at p (v = -1: as it is).
double MeanRatioWith(const TetTopology& topo, int t, int v, const Vec3& p);

/// The sum of the mean ratios (Q4) of topo's alive tets, and their count.
double SumOfMeanRatios(const TetTopology& topo, double& count);

/// The gradient in v of the sum over v's tets of their mean ratio.
Vec3 MeanRatioGradient(const TetTopology& topo, int v);

class QualitySweep
{
public:
  /// ranks: per tet slot, the measure's rank (FastQuality.h), kept up to date by the smoother
  /// and by the caller's Apply; floor: the rank of KeepsTheBadTets.
  QualitySweep(TetTopology& topo,
    VertexSmoother& smoother,
    std::vector<double>& ranks,
    double floor)
    : Topo(topo)
    , Smoother(smoother)
    , Ranks(ranks)
    , Floor(floor)
  {
  }
  /// One pass over the movable vertices (interiorOnly: the free ones) in index order: each
  /// moves along the gradient of its star's summed mean ratio (shorter steps after a refusal)
  /// to the first position that raises that sum and keeps the star's bad tets. Returns the
  /// moves; polls stop every 256.
  std::size_t SmoothVertices(const std::vector<VertexConstraint>& constraints,
    bool interiorOnly,
    StopFlag* stop);

  /// The moves of fixed vertices (Documentation/Algorithm.md section 5, mean quality): a
  /// fixed vertex v with Movable(v), or a sliding one whose slide found no step, moves freely,
  /// to a position p that Allows(v, p) as well; Moved(v) follows each such move. Without them
  /// fixed vertices stay.
  struct FixedMoves
  {
    std::function<bool(int)> Movable;
    std::function<bool(int, const Vec3&)> Allows;
    std::function<void(int)> Moved;
  };
  void SetFixedMoves(FixedMoves moves) { this->Fixed = std::move(moves); }
  /// With FixedMoves: every move of a sliding vertex, its slide along the constraint too, is
  /// on that budget (Allows, then Moved). Default off (slides unbudgeted).
  void SetBudgetedSlides(bool on) { this->BudgetedSlides = on; }

  /// Applies a checked flip (the caller keeps its caches), given the new tets' ranks.
  using ApplyFlip = std::function<void(const FlipCandidate&, const std::vector<double>&)>;
  /// One pass over the tet slots: the flip of the given kinds (ProposeFlips) around each alive
  /// tet that raises the mesh's mean ratio most while keeping the bad tets. Returns the flips;
  /// polls stop every 256 slots.
  std::size_t Flip(const FlipContext& context,
    const FlipSelection& kinds,
    const ApplyFlip& apply,
    StopFlag* stop);

private:
  bool MoveVertex(int v, const VertexConstraint& constraint);
  /// The step of MoveVertex along the given mobility (budgeted: also FixedMoves::Allows).
  bool MoveAlong(int v, const VertexConstraint& mobility, bool budgeted);
  /// How much cand raises the mesh's summed mean ratio beyond mean per added tet (-inf when it
  /// does not keep the bad tets); after: the new tets' ranks.
  double FlipGain(const FlipContext& context,
    const FlipCandidate& cand,
    double mean,
    std::vector<double>& after);

  TetTopology& Topo;
  VertexSmoother& Smoother;
  std::vector<double>& Ranks;
  double Floor;
  FixedMoves Fixed;
  bool BudgetedSlides = false; // SetBudgetedSlides
  std::vector<double> Before;  // scratch: the ranks of the tets before a move or a flip
  /// The tets around which a pass found no flip are tried again only once one of their
  /// vertices moved or was in a flip (in this sweep): per vertex those changes, per tet slot
  /// the stamp of its vertices' changes when it found none (0: not tried).
  std::vector<unsigned> Changes;
  std::vector<std::uint64_t> NoFlipStamp;
  void Changed(int v);
  std::uint64_t ChangeStamp(int t) const;
};
} // namespace voxeltet
