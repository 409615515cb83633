// Surface fitting (Documentation/Algorithm.md section 5.1): the boundary and interface vertices
// of a tet mesh move onto a SurfaceTarget, patch vertices onto their patch, curve vertices onto
// their curve, four-material corners onto the target's point, other corners stay. Every move is
// guarded as the smoother's are: all tets of the star exactly positive, the domain boundary still
// embedded (TetTopology::SurfaceStaysEmbedded), no tet below min(the star's current worst quality,
// a floor); a move the floor refuses is tried again with the interior vertices of the tets it
// spoils relaxed, and a refused move is retried at half the step, then a quarter, ...
#pragma once

#include "Common/TetQuality.h"
#include "Flips/SurfaceTarget.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

namespace voxeltet
{
class TetTopology;

struct SurfaceFittingParameters
{
  QualityMeasure Measure = QualityMeasure::MinDihedral;
  /// A move may lower the worst quality of a star down to min(its current worst, Floor), in
  /// the measure's units (degrees for MinDihedral), never further: a star below the floor may
  /// not get worse. The optimizer's fit passes SurfaceFit::FloorFraction of its target (the
  /// trade of quality for reach is measured in Documentation/Algorithm.md section 5.1).
  /// Default 40.
  double Floor = 40.0;
  /// How far from a vertex its projection is looked for (world units); must be positive.
  double Radius = 1.0;
  /// Sweeps over the surface vertices (each from the positions the last one left): the first
  /// projects them, the later ones move those whose star changed toward the same goals, and
  /// ask the target nothing. Default 4.
  int Sweeps = 4;
  /// Step halvings after a refused full step. Default 4 (down to 1/16 of the step).
  int Halvings = 4;
  /// Patch and curve vertices go beyond the target by 3/4 of the mean gap between
  /// their surface triangles' centroids and the target, each triangle on its own patch (the
  /// gap of a chord triangle averages 3/4 of its centroid's): the faces then straddle the
  /// target and the enclosed volume is kept, instead of the polyhedron being inscribed in the
  /// surface. At most MaximumOffset. Default on.
  bool CompensateChords = true;
  /// The largest chord compensation (world units); <= 0: Radius / 16.
  double MaximumOffset = 0;
  /// A move the quality bound refuses is tried again with the free (interior) vertices of the
  /// tets it spoils relaxed around it (a local pattern search on their stars' worst quality):
  /// kept when every star involved keeps its own bound. Default on.
  bool Relax = true;
  /// Threads for the projections (the result does not depend on it); 0 = all cores.
  int NumberOfThreads = 1;
};

struct SurfaceFittingResult
{
  /// Over all sweeps: moves all the way onto the target, part of the way, refused (every step);
  /// in the first sweep: surface vertices whose target was not found within the radius.
  std::size_t Reached = 0, Partial = 0, Refused = 0, NotFound = 0;
  /// Moves accepted with their free neighbours relaxed (SurfaceFittingParameters::Relax).
  std::size_t Relaxed = 0;
  /// The vertices that moved, and those whose star changed: the moved ones and their
  /// neighbours (sorted, unique).
  std::vector<int> Moved, Touched;
};

/// The target's projection of p within radius for these materials: onto their patch (two
/// materials, SurfaceTarget::ProjectOntoPatch) or else their curve (ProjectOntoCurve).
bool ProjectOntoTarget(const SurfaceTarget& target,
  const std::vector<std::int32_t>& materials,
  const Vec3& p,
  double radius,
  Vec3& out);

/// One sweep's goals: a projection is a pure function of its query (materials, point,
/// radius), so a query asked again within the sweep (the corner of a surface triangle that is
/// a candidate's point, asked by the chord compensations after the goals) is looked up
/// instead of solved. Only the goals are filed: the corners (each asked once) and the
/// centroids are looked up, never asked again in the sweep. Every thread of a parallel loop reads
/// the answers merged so far and adds what it solves to its own list; Merge, after the loop, files
/// those (no thread writes what another reads). The answers are the target's, bit for bit: a fit
/// gives the same result with or without the memo. Prepare, at the start of each sweep, drops the
/// last sweep's answers: kept across sweeps and calls (two generations of 4 x the vertices) the
/// memo held about 45 MB at aal N 50000 and answered 18 % of the queries, of which 91 % (N 20000:
/// 74 %) came from the same sweep (Documentation/Algorithm.md section 5.1).
class ProjectionMemo
{
public:
  /// Before a sweep's parallel loops of `threads` threads: the memo empty.
  void Prepare(int threads);
  /// ProjectOntoTarget, on thread `thread`; keep: a solved answer is filed at the next Merge.
  bool Project(const SurfaceTarget& target,
    int thread,
    const std::vector<std::int32_t>& materials,
    const Vec3& p,
    double radius,
    Vec3& out,
    bool keep = true);
  /// After the loop (one thread): the answers of every thread filed.
  void Merge();
  /// Queries answered from the memo, and solved.
  std::size_t Hits() const { return this->HitCount; }
  std::size_t Solved() const { return this->SolvedCount; }

private:
  struct Query
  {
    std::array<std::int32_t, 4> Materials; // the materials, unused entries INT32_MIN
    std::array<std::uint64_t, 4> Bits;     // of the point and the radius
    bool operator==(const Query& o) const { return Materials == o.Materials && Bits == o.Bits; }
  };
  struct Entry
  {
    Query Key;
    Vec3 Point{ 0, 0, 0 };
    bool Found = false;
  };
  static std::uint64_t Hash(const Query& q);
  /// The query of (materials, p, radius); false when it has too many materials to be kept.
  static bool MakeQuery(const std::vector<std::int32_t>& materials,
    const Vec3& p,
    double radius,
    Query& q);
  /// The entry filed for q, or null.
  const Entry* Find(const Query& q) const;
  /// Files e unless its query is filed (Index has room: at most half full).
  void File(const Entry& e);
  /// The answers in the order filed, and an open-addressing index of them (linear probing;
  /// 0 empty, else 1 + the entry's place in Known): 80 + 8 to 16 bytes per answer, where a
  /// node of an unordered_map took 112 and its bucket 8 to 16.
  std::vector<Entry> Known;
  std::vector<std::uint32_t> Index;
  std::vector<std::vector<Entry>> Fresh;          // per thread, since Prepare or Merge
  std::vector<std::array<std::size_t, 2>> Counts; // per thread: hits, solved
  std::size_t HitCount = 0, SolvedCount = 0;
};

/// Moves the surface vertices of topo toward their projection on target. classes (optional,
/// per vertex, as the mesher's VertexClass: 3 = corner) marks corners (without it, a vertex is
/// a corner when four or more materials meet there): a corner of exactly four materials moves
/// onto their common point of the target, the others stay. onTarget (optional, per vertex,
/// kept by the caller between calls) remembers where a vertex was last found on the target, so
/// that a later call skips the vertices nothing has moved since. memo (optional) spares the
/// projections asked again within a sweep (ProjectionMemo).
SurfaceFittingResult FitSurfaceVertices(TetTopology& topo,
  const SurfaceTarget& target,
  const std::vector<std::uint8_t>* classes,
  const SurfaceFittingParameters& parameters,
  std::vector<Vec3>* onTarget = nullptr,
  ProjectionMemo* memo = nullptr);

/// One guarded move of surface vertex v toward goal, as the fit moves its vertices (the rules at
/// the top of this file, with parameters' Measure, Floor, Halvings and Relax): the halving of the
/// step accepted, or -1 (v stays). relaxed: the free vertices moved with it.
int MoveSurfaceVertex(TetTopology& topo,
  const SurfaceFittingParameters& parameters,
  int v,
  const Vec3& goal,
  std::vector<int>& relaxed);

class SmoothLabelSurface;

/// The optimizer's surface fit (FlipOptimizer.h, FitSurface): its target, the given one or else
/// the smooth surface of the labels (SmoothLabelSurface, sigma = scale voxels), projections
/// looked for within two of the largest voxel spacings, chord compensations of at most half the
/// finest spacing, a quality floor of FloorFraction of the optimizer's target, and the vertices
/// found on the target so far (FitSurfaceVertices' onTarget) and the projections so far (its
/// memo). Without a target or a grid it fits nothing.
class SurfaceFit
{
public:
  SurfaceFit(const SurfaceTarget* given, const LabelGrid* labels, double scale, int threads = 1);
  ~SurfaceFit();
  bool Active() const { return this->Target != nullptr && this->Radius > 0; }
  /// The label image whose smooth surface is the target; null for a given target (a grey
  /// image's iso-surface) or none.
  const LabelGrid* LabelImage() const { return this->Own ? this->Labels : nullptr; }
  /// A fit move may lower a star to min(its worst, FloorFraction x the target quality), in the
  /// measure's units (22.5 deg of the default 40): with the whole target as the floor most moves
  /// onto the target were refused and the layer of voxels next to the background stayed
  /// uncovered (Documentation/Algorithm.md section 5.1 has the measures).
  static constexpr double FloorFraction = 0.5625;
  /// One FitSurfaceVertices call with these settings and this quality floor (the measure's
  /// units; the optimizer's is FloorFraction x its target, or higher for its last fit: an empty
  /// result when not Active).
  SurfaceFittingResult Fit(TetTopology& topo,
    const std::vector<std::uint8_t>* classes,
    QualityMeasure measure,
    double floor,
    int threads);

  /// For the smoother (Smoothing.h, TargetProjection): when curve vertex v is where the last
  /// fit left it on the target, p moved onto v's curve of the target (1; -1 when not found
  /// there); 0 for any other vertex (a patch vertex's goal is off the target by the chord
  /// compensation: the next fit places it again). Between BeginSlides and EndSlides instead,
  /// every sliding vertex so (1 or -1), and -1 for any other (it stays). The projections are
  /// solved each time (a memo of them answered 1.6 % at aal N 50000, 4.7 % at N 20000, and
  /// held up to 2 x 32768 answers).
  int KeepOnTarget(const TetTopology& topo, int v, Vec3& p);
  /// v moved to p on the target: the next fit skips it.
  void MarkOnTarget(int v, const Vec3& p);
  /// Slides along the target (Documentation/Algorithm.md section 5, mean quality, after the
  /// last fit and the balance): from BeginSlides to EndSlides, KeepOnTarget moves the trial
  /// point p of every patch or curve vertex that was found on the target at BeginSlides onto
  /// the target (its patch or curve) plus the offset from it the vertex had then (the fit's
  /// chord compensation, the balance's shift): the vertex slides along the target and keeps
  /// its place across it. The other vertices the smoother asks about stay. Corners, fixed,
  /// are not asked about. Without a target nothing slides.
  void BeginSlides(const TetTopology& topo);
  void EndSlides();

private:
  std::unique_ptr<SmoothLabelSurface> Own;
  const LabelGrid* Labels = nullptr;
  const SurfaceTarget* Target = nullptr;
  double Radius = 0, Offset = 0; // projection radius, largest chord compensation
  std::vector<Vec3> OnTarget;
  std::vector<Vec3> SlideOffset; // per vertex, from BeginSlides: x less its target point
  std::vector<char> Slides;      // per vertex: it slides along the target
  bool Sliding = false;
  ProjectionMemo Memo; // the fit's projections within a sweep
};
} // namespace voxeltet
