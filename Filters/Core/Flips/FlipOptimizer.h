// Topological optimisation, boundary enhancement and smoothing of a tet mesh (paper 4.2.2 and
// 4.2.3, Documentation/Algorithm.md section 5): one priority queue on the worst quality whose
// operations are the flip kinds of Flips.h, with vertex smoothing as the fallback when no flip
// helps.
#pragma once

#include "Common/LabelGrid.h"
#include "Common/Progress.h"
#include "Common/TetMesh.h"
#include "Common/TetQuality.h"
#include "Flips/Flips.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace voxeltet
{
class SurfaceTarget;

struct FlipOptimizerParameters
{
  /// Quality driving the queue (default: minimal dihedral angle, the paper's Q1).
  QualityMeasure Measure = QualityMeasure::MinDihedral;
  /// Tets below this quality are queued; in degrees for MinDihedral, in (0,1] for the ratios
  /// (a value above 1 then means "as far as possible"). Default 40, range [0, 180].
  double TargetQuality = 40.0;
  /// Budget of queue pops per flip pass (each pop tries every flip on one tet). Default 6e5, a
  /// bound only: a pass stops before it where its pops stall (StalledPasses; aal N 20000).
  int MaximumNumberOfIterations = 600000;
  /// Budget of queue pops over the whole run, per input tet (plus 1000): the run ends in a
  /// time proportional to the mesh size whatever the mesh (a dual mesh needs 0.5-10 pops per
  /// tet). Reaching it stops the optimisation with StopReason::PassLimit and a message; the mesh
  /// stays valid. Default 100, range [1, 1e6].
  double WorkPerTet = 100.0;
  /// 2-3, 3-2, 4-4, edge removal, multi-face removal and 5-4 inside each material.
  bool InteriorFlips = true;
  /// Boundary 2-2 and interface 4-4 (and their ring generalisations, Flips.h SurfaceFlip) where
  /// the two faces are coplanar. Default on.
  bool BoundaryFlips = true;
  /// Angle in degrees up to which two interface faces count as coplanar for an interface flip;
  /// these flips move at most MaterialVolumeBudget's share of each material's volume (Flips.h).
  /// Domain-boundary 2-2 flips stay exact. 0 means exactly coplanar (exact predicate), which
  /// keeps volumes and surfaces exactly. Default 5, range [0, 10].
  double CoplanarityTolerance = 5.0;
  /// Remove a flat tet lying on the curved domain boundary (its four vertices on the surface)
  /// when nothing else raises it, if the surface turns by less than BoundarySliverAngle
  /// there; and a thin lens of such tets (flatter than BoundarySliverAngle, connected, of one
  /// material, at most 64) as a whole where a single one would pinch the surface. A single
  /// flat tet may expose interface faces (they become domain boundary) if its volume fits its
  /// material's MaterialVolumeBudget and their area their pairs' InterfaceAreaBudget (Flips.h).
  /// Changes the domain by the removed volume. Default on.
  bool RemoveBoundarySlivers = true;
  /// Largest turn of the surface, in degrees, that removing a boundary sliver may cause.
  /// Default 20, range [0, 45].
  double BoundarySliverAngle = 20.0;
  /// A flat tet between materials (flatter than BoundarySliverAngle, no domain-boundary face)
  /// that nothing else raises goes to the neighbouring material sharing the most face area
  /// with it, within the MaterialVolumeBudget of both, never removing a component of its own
  /// material and keeping every material a 2-manifold; its vertices' classes then drop
  /// (InterfaceRelabel.h). With BoundaryFlips only, and none with CoplanarityTolerance 0
  /// (volumes kept exactly). With a label image, FitSurface and Smoothing, the same switch
  /// lets a tet below half the TargetQuality that nothing else raised move one of its
  /// junction-curve or corner vertices freely, within RelocationBudget (VertexRelocation.h),
  /// or else contract one of its edges and put the removed vertex back elsewhere
  /// (EdgeContraction.h: the vertex count stays). Default on.
  bool RelabelInterfaceSlivers = true;
  /// Largest edge degree for edge removal (3..10, default 7).
  int MaximumRingSize = 7;
  /// Vertex smoothing interleaved with the flips. Default on.
  bool Smoothing = true;
  /// With Smoothing: interface vertices on a curved surface (one surface, not a curve or a
  /// corner) slide on the input's piecewise-linear surface (tangent step, projected back on
  /// the input's surface triangles around the vertex, then moved along the star's volume
  /// gradient so that the star's volumes stay: a slide along a convex surface would otherwise
  /// shrink it; the vertex ends by the chords' cut off the input's surface). Default on.
  bool SmoothBoundaryVertices = true;
  /// With Smoothing: vertices of a junction curve (three labels, or the boundary and an
  /// interface) slide along the input's piecewise-linear curve (tangent step, projected back on
  /// its two segments around the vertex); corners stay. Default on.
  bool SmoothCurveVertices = true;
  /// Sliding curve vertices: a move may leave a surface face around the vertex at more than
  /// this angle (degrees) from its interface's normal around the vertex (the input's, or the
  /// fitted surface's after a fit) and the input's own spread there only if that angle does not
  /// grow. Patch vertices are not bounded (on a smooth one-material surface any bound cost
  /// quality, Algorithm.md section 5). Default 30, range [0, 180] (180: no bound).
  double MaximumNormalDeviation = 30.0;
  /// Rounds of (flip queue, smoothing sweep); 0 = flips only, once. Default 4, range [0, 50].
  int NumberOfSmoothingPasses = 4;
  /// With a label image: the paper's boundary enhancement pass (4.2.3). Default on.
  bool BoundaryEnhancement = true;
  /// With a label image (or a given target): boundary and interface vertices move onto the
  /// smooth sub-voxel surface of the labels (Documentation/Algorithm.md section 5.1), guarded,
  /// before and between the rounds and after the last; off keeps the voxel-face surface.
  /// Without an image or target, nothing is fitted. Default on.
  bool FitSurface = true;
  /// With FitSurface on a label image: after the last fit, the boundary and interface vertices
  /// move by the least displacement that gives every material the volume of its voxels
  /// (VolumeBalance.h; Documentation/Algorithm.md section 5.2), each vertex at most one voxel,
  /// guarded as the fit's moves. Off: the fitted surface as it is. Default on.
  bool BalanceVolumes = true;
  /// Standard deviation, in voxels, of the Gaussian that smooths the labels into that target
  /// surface. Default 1, range [0.25, 3].
  double SurfaceSmoothingScale = 1.0;
  /// Threads for the smoothing sweeps and the quality evaluations; 0 = all cores. The result
  /// does not depend on it. Default 0, range [0, 1024].
  int NumberOfThreads = 0;
};

struct FlipOptimizerResult
{
  TetMesh Mesh;
  /// Per vertex: 0 interior, 1 interface, 2 curve, 3 point, the classes the optimizer ended
  /// with (given classes completed from the mesh, lowered by the interface relabels).
  std::vector<std::uint8_t> VertexClasses;
  QualitySummary Before, After;
  std::array<std::size_t, NumberOfFlipKinds> Flips{};
  std::size_t VertexMoves = 0;
  /// Queue pops over all passes, and their budget (WorkPerTet x input tets + 1000).
  std::size_t QueuePops = 0, WorkBudget = 0;
  /// Flip queue passes stopped because two windows of pops (half a pop per tet) no longer
  /// narrowed the worst tet's gap to TargetQuality nor lowered the counts below 15 / 30 / 45 %
  /// of it (Algorithm.md section 5, a stalled queue; at any worst, in every round).
  std::size_t StalledPasses = 0;
  /// Moves and surface flips refused because the domain boundary would pass through itself
  /// (SurfaceGuard.h): each one would have made tets overlap.
  std::size_t SurfaceRefusals = 0;
  std::size_t EnhancementFlips = 0;
  /// Surface fitting: vertex moves toward the target surface (all fits of the run).
  std::size_t SurfaceFitMoves = 0;
  /// The volume balance: vertices moved, and the median |volume - voxel volume| / voxel volume
  /// over the materials before and after it.
  std::size_t BalanceMoves = 0;
  double VolumeErrorBefore = 0, VolumeErrorAfter = 0;
  /// The mean-quality sweep (QualitySweep.h): its flips and vertex moves (also
  /// counted in Flips and VertexMoves).
  std::size_t MeanFlips = 0, MeanMoves = 0;
  /// Boundary enhancement: voxels covered by a tet of another material, before and after.
  std::size_t MisassignedVoxelsBefore = 0, MisassignedVoxelsAfter = 0;
  int Rounds = 0;
  StopReason Reason = StopReason::Converged;
  std::string Message;
};

class FlipOptimizer
{
public:
  explicit FlipOptimizer(const FlipOptimizerParameters& parameters);
  /// vertexClasses (optional, per vertex) and labels (optional, for the boundary pass and the
  /// surface fit) may be null. surface (optional): the target of the surface fit instead of
  /// the smooth surface of the labels (e.g. the iso-surface of a grey image). The mesh must be
  /// valid (positively oriented, conforming); the result has the same vertices in the same
  /// order.
  FlipOptimizerResult Run(const TetMesh& mesh,
    const std::vector<std::uint8_t>* vertexClasses,
    const LabelGrid* labels,
    Progress& progress,
    const SurfaceTarget* surface = nullptr) const;
  /// The same, the mesh's arrays freed once the optimizer holds its own copy of them (its
  /// adjacency), before the enhancement and the fit: aal N 50000's dual mesh is 8.8 MB.
  FlipOptimizerResult Run(TetMesh&& mesh,
    const std::vector<std::uint8_t>* vertexClasses,
    const LabelGrid* labels,
    Progress& progress,
    const SurfaceTarget* surface = nullptr) const;

private:
  FlipOptimizerResult Optimise(const TetMesh& mesh,
    TetMesh* release,
    const std::vector<std::uint8_t>* vertexClasses,
    const LabelGrid* labels,
    Progress& progress,
    const SurfaceTarget* surface) const;
  FlipOptimizerParameters Parameters;
};
} // namespace voxeltet
