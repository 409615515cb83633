// Optimisation-based vertex smoothing (beyond the paper, Documentation/Algorithm.md section 5): a
// vertex moves only if the worst quality of its tets strictly rises and every tet stays exactly
// positive, as its constraint allows (VertexConstraint.h): interior vertices freely, patch
// vertices inside their plane (exactly coplanar) or sliding on the input's piecewise-linear
// surface, curve vertices along the input's junction curve (tangent step, then projection back
// onto the input's triangles or segments), corners never. A curve move also keeps the
// normals of the surface faces around the vertex within a bound (KeepsSurfaceNormals).
#pragma once

#include "Common/LabelGrid.h"
#include "Common/TetQuality.h"
#include "Flips/TetTopology.h"
#include "Flips/VertexConstraint.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

namespace voxeltet
{
/// Keeps a vertex the surface fit put on its target there (Documentation/Algorithm.md section
/// 5.1): given a trial position p of v (already on v's constraint), returns 0 when v is not on
/// the target (p stays), 1 after moving p onto the target, -1 when p must be refused (the
/// target is not found there: v would leave it).
using TargetProjection = std::function<int(int v, Vec3& p)>;
/// Told of an accepted move of v to p that TargetProjection placed on the target.
using TargetMove = std::function<void(int v, const Vec3& p)>;
/// Whether a relocation of the vertex to p is allowed (VertexRelocation.h: its budget).
using MoveCheck = std::function<bool(const Vec3& p)>;
/// Whether a trial position p of v is better (QualitySweep.h), given the ranks of v's tets
/// there (in VertexTets order).
using StarAcceptance = std::function<bool(const Vec3& p, const std::vector<double>& ranks)>;
/// Whether a trial position p of v may be better at all, asked before the ranks of v's tets
/// there are computed (a test that refuses most trials for less).
using StarWorth = std::function<bool(const Vec3& p)>;

/// Whether moving a vertex from x to p (world coordinates) keeps it near the domain of labels:
/// p within reach of the centre of a domain voxel, or no farther from them than x is
/// (Documentation/Algorithm.md section 5, slides off the object).
bool KeepsNearDomain(const LabelGrid& labels, const Vec3& x, const Vec3& p, double reach);

class VertexSmoother
{
public:
  /// quality: per tet slot, kept up to date on every accepted move.
  VertexSmoother(TetTopology& topo, QualityMeasure measure, std::vector<double>& quality)
    : Topo(topo)
    , Measure(measure)
    , Quality(quality)
  {
  }
  /// The rank (FastQuality.h) the optimiser aims at: moves must close part of the gap to it.
  void SetTarget(double rank) { this->Target = rank; }
  /// Slides of a star at or above this rank keep their anchor (KeepsAnchor, the tips of thin
  /// parts); below it a slide may rescue the star wherever it takes the surface.
  void SetAnchorBar(double rank) { this->AnchorBar = rank; }
  /// Curve moves: the largest angle, in degrees, between a surface face's normal and its
  /// interface's (KeepsSurfaceNormals); 180 bounds nothing. Default 180.
  void SetNormalDeviation(double degrees)
  {
    this->NormalCosine = degrees >= 180.0 ? -2.0 : std::cos(std::max(degrees, 0.0) * M_PI / 180.0);
  }
  /// With the image: every move keeps the vertex within reach (world units) of the domain's
  /// voxel centres, or no farther from them than it is (KeepsNearDomain; null: no bound).
  void SetDomain(const LabelGrid* labels, double reach)
  {
    this->Domain = labels;
    this->DomainReach = reach;
  }
  /// Curve vertices the surface fit put on its target stay on it (null: none).
  void SetTargetProjection(TargetProjection onto, TargetMove moved)
  {
    this->OntoTarget = std::move(onto);
    this->MovedOnTarget = std::move(moved);
  }
  /// On: a trial position of a constrained vertex goes through the target projection first,
  /// before the quality test, and one it placed needs no NearPatch (the fit's slides along the
  /// target, SurfaceFit::BeginSlides). Default off: the projection of a curve vertex after the
  /// chord's point passed the tests.
  void SetTargetFirst(bool on) { this->TargetFirst = on; }
  /// Tries to raise the worst quality of v's tets; true if v moved. A vertex whose star did
  /// not change since its last failure is not tried again (the same trials would fail).
  bool Improve(int v, const VertexConstraint& constraint);
  /// The relocation (VertexRelocation.h): v moves freely in space, whatever its constraint,
  /// to a position check allows, if the worst quality of its tets rises by RelocationGain of
  /// its gap to the target; true if v moved. Not tried again until its star changes.
  bool Relocate(int v, const MoveCheck& check);
  /// One move of v by step, onto its constraint and guarded as Improve's moves are (the
  /// target projection, the surface normals, exact positivity, the surface guard), kept when
  /// worth and then accept say so instead of when the worst quality rises; true if v moved.
  bool Step(int v,
    const VertexConstraint& constraint,
    const Vec3& step,
    const StarWorth& worth,
    const StarAcceptance& accept);
  /// The star of v changed (its tets were replaced or its constraint changed): try it again.
  void Touch(int v)
  {
    if (v < static_cast<int>(this->Version.size()))
    {
      ++this->Version[v];
    }
  }

private:
  /// The position of v after the step, on its constraint; false when there is no such
  /// position or it does not move.
  bool TrialPoint(int v, const VertexConstraint& constraint, const Vec3& step, Vec3& p) const;
  /// p with its step from v stripped of its components along the gradients of the star's
  /// material volumes (SlideVolumes, for this v): a slid patch vertex keeps every volume of
  /// its star (Algorithm.md section 5).
  Vec3 KeepStarVolume(int v, const Vec3& p) const;
  /// Kept for KeepStarVolume: an orthonormal basis of those gradients in v (SlideOffset is
  /// found later, by NearPatch).
  void SlideVolumes(int v);
  /// Whether a trial position p of a patch vertex v lies within SlideOffset of its captured
  /// patch (true for the other constraints).
  bool NearPatch(int v, const VertexConstraint& constraint, const Vec3& p);
  /// Whether every tet of v is above bar with v at p (their qualities left in Trial).
  bool RaisesAll(int v, const Vec3& p, double bar);
  /// RaisesAll, or during Step its acceptance (the qualities left in Trial either way).
  bool Admits(int v, const Vec3& p, double bar);
  /// With SetTargetFirst: trial p of v moved onto the target (1), not a vertex the target
  /// places (0), or a trial to refuse (-1: no target there, or no move).
  int PlaceOnTarget(int v, const VertexConstraint& constraint, Vec3& p) const;
  bool TryMove(int v, const VertexConstraint& constraint, const Vec3& step, double current);
  /// The steps of Improve and Relocate: along the ideal apex, then the worst tet's gradient.
  bool Search(int v, const VertexConstraint& constraint);
  /// Sizes the per-vertex versions to the mesh.
  void Prepare();
  /// Kept: an orthonormal basis of the gradients of the star's material volumes in v.
  void KeepVolumes(int v);
  Vec3 IdealApexDirection(int v) const;
  Vec3 WorstTetGradient(int v, int worst) const;
  double TetQuality(int t, int v, const Vec3& p) const;

  TetTopology& Topo;
  QualityMeasure Measure;
  std::vector<double>& Quality;
  double Target = 1.0;
  double AnchorBar = 0.0;            // SetAnchorBar
  double NormalCosine = -2.0;        // below -1: no bound
  const LabelGrid* Domain = nullptr; // SetDomain
  double DomainReach = 0;
  TargetProjection OntoTarget;
  TargetMove MovedOnTarget;
  bool TargetFirst = false;               // SetTargetFirst
  std::size_t FirstCheck = 0;             // index in v's tets where the next trial starts
  std::vector<unsigned> Version;          // per vertex: changes of its star
  std::vector<unsigned> FailedVersion;    // per vertex: Version + 1 at its last failure, 0: none
  std::vector<unsigned> RelocationFailed; // the same for Relocate
  const MoveCheck* Check = nullptr;       // during Relocate: its check
  const StarAcceptance* Accept = nullptr; // during Step: its acceptance
  const StarWorth* Worth = nullptr;       // and its test before the ranks
  std::array<Vec3, 3> Kept{};             // directions a step loses (KeepVolumes)
  std::size_t KeptCount = 0;              // how many of them
  std::array<Vec3, 8> Slide{};            // the slides' kept directions (SlideVolumes)
  std::size_t SlideCount = 0;             // how many of them
  bool SlideKept = false;                 // false: the star has too many materials, no correction
  double SlideOffset = -1;   // how far off its patch a slide may leave v (NearPatch), -1: not yet
  std::vector<double> Trial; // scratch: qualities of v's tets at a trial position
};
} // namespace voxeltet
