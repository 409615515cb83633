// The state of one FlipOptimizer::Run (FlipOptimizer.h): the mesh with adjacency, the quality
// cache, the queue and its steps. FlipSession.cxx holds the set-up and the steps a queue pop
// tries (TryFlips, TrySmoothing, TryPeel, TryLensPeel, TryBoundaryFlip, TryRelabel,
// TryRelocate), SessionContraction.cxx the last one (TryContract); FlipOptimizer.cxx the
// schedule (QueuePass, SmoothingSweep, Enhance, Optimise, Finish).
// Internal to the stage.
#ifndef voxeltet_FlipSession_h
#define voxeltet_FlipSession_h

#include "Common/Parallel.h"
#include "Flips/EdgeContraction.h"
#include "Flips/FlipOptimizer.h"
#include "Flips/Flips.h"
#include "Flips/RankQueue.h"
#include "Flips/Smoothing.h"
#include "Flips/SurfaceFitting.h"
#include "Flips/VertexConstraint.h"
#include "Flips/VertexRelocation.h"

#include <array>
#include <functional>
#include <string>
#include <vector>

namespace voxeltet
{
namespace flipsession
{
inline constexpr double NotQueued = -3.0; // below every rank (FastQuality.h)

/// One run's state: the mesh with adjacency, the quality cache and the queue steps.
class Session
{
public:
  Session(const FlipOptimizerParameters& p,
    const TetMesh& mesh,
    Progress& progress,
    FlipOptimizerResult& result);

  /// The vertex classes and constraints (again after the enhancement: interfaces may move).
  /// False when stopped, here or while the constructor built the adjacency.
  bool SetClasses(const std::vector<std::uint8_t>* given);

  /// True once the user asked to stop (a parallel loop of the set-up then skipped its rest).
  bool Stopped() const { return this->Stop.Requested(); }

  double WorstQuality() const;

  /// The floor of a surface move (a fit's, the balance's), in the measure's units: a move
  /// lowers no tet below min(its star's worst, this). SurfaceFit::FloorFraction x TargetQuality
  /// where a flip queue follows to raise what the moves lowered; with `last` (no queue pass
  /// after the move) the mesh's worst if that is higher, at most the target, so the last moves
  /// never lower the worst the queue left (Algorithm.md section 5.1, the last fit).
  double SurfaceFloor(bool last) const;
  /// Section 5.1: the surface vertices onto the target (guarded moves, SurfaceFloor(last)); the
  /// quality cache, the smoother and the constraints follow (a sliding vertex slides on the
  /// fitted surface). Run calls it after each flip queue and after the last round.
  void FitSurface(SurfaceFit& surface, const std::vector<std::uint8_t>* given, bool last);
  /// Section 5.2: the material volume balance (VolumeBalance.h) toward the voxel volumes of
  /// labels, with the last fit's floor (SurfaceFloor(true)); the caches follow as after a fit.
  /// Finish calls it after the last fit onto the labels' own surface, with BalanceVolumes.
  void BalanceVolumes(const LabelGrid& labels);

  /// With the image: no vertex move takes a vertex farther than the surface fit's radius (two
  /// of the largest spacings) from the domain's voxel centres, unless it is already farther
  /// (VertexSmoother::SetDomain; Documentation/Algorithm.md section 5, slides off the object).
  void KeepNearDomain(const LabelGrid& labels);
  /// Paper 4.2.3 with the image: the boundary enhancement, then the classes again; from then
  /// on the peels know the image (Supported). False when stopped.
  bool Enhance(const LabelGrid& labels, const std::vector<std::uint8_t>* given);
  /// The rounds of (flip queue, surface fit, smoothing sweep) until the target, the round
  /// count, the work budget or no change. False when stopped.
  bool Optimise(SurfaceFit& fit, const std::vector<std::uint8_t>* given);
  /// The last fit, the stop reason of a spent budget, the output mesh and its measures.
  void Finish(SurfaceFit& fit, const std::vector<std::uint8_t>* given);

private:
  /// After surface moves (a fit's or the balance's): the quality cache of the moved vertices'
  /// tets, the smoother, the constraint model and the constraints of the touched vertices.
  void AfterSurfaceMoves(const std::vector<int>& moved, const std::vector<int>& touched);
  /// Paper 4.2.2: pop the worst tet, apply the flip with the best local worst quality, else
  /// smooth its vertices. Returns the number of operations (check Stopped() after it).
  std::size_t QueuePass(double base, double span);
  /// Smooths, worst first, every vertex of a tet below the target once; polls the stop flag
  /// every 256 vertices (check Stopped() after it).
  std::size_t SmoothingSweep();
  /// The mean-quality sweep's kinds (Documentation/Algorithm.md section 5, mean quality):
  /// before the last fit, every flip and vertex move; after it (the fit's slides on,
  /// SurfaceFit::BeginSlides), interior flips and the vertex moves, the surface vertices' along
  /// the target only (no free moves, corners fixed); after the balance, interior flips and free
  /// vertices only (the surfaces stay as they are).
  enum class MeanSweep
  {
    BeforeFit,
    AlongTarget,
    Interior
  };
  /// The mean-quality sweep (QualitySweep.h, defined in QualitySweep.cxx): passes of flips and
  /// vertex moves that raise the mean ratio and keep the bad tets, of the given kind.
  void RaiseMeanQuality(int passes, MeanSweep kind);
  bool Abort(const char* when)
  {
    this->R.Reason = StopReason::Aborted;
    this->R.Message = std::string("aborted ") + when;
    return false;
  }
  /// body(i) for i in [0, n), in parallel chunks of `grain`; the workers poll the stop flag.
  template<class Body>
  void ForEach(int n, int grain, Body&& body)
  {
    ParallelFor(0,
      n,
      grain,
      this->NumberOfThreads,
      &this->Stop,
      [&](std::int64_t lo, std::int64_t hi, int)
      {
        for (int i = int(lo); i < int(hi); ++i)
        {
          body(i);
        }
      });
  }
  /// v's constraint for its class, or with the image for the class the mesh shows if that one
  /// holds v fixed and is lower (FlipSession.cxx).
  VertexConstraint ConstraintOf(int v) const;
  double TetQuality(int t) const
  {
    const auto& v = this->Topo.Tet(t);
    return this->Ctx.Quality(v[0], v[1], v[2], v[3]);
  }
  void Push(int t)
  {
    if (this->Topo.Alive(t) && this->Q[t] < this->Target && this->Key[t] != this->Q[t])
    {
      this->Key[t] = this->Q[t];
      this->Heap.push({ this->Q[t], t });
    }
  }
  int BestCandidate(std::vector<double>& bestQ) const;
  void Apply(const FlipCandidate& cand, const std::vector<double>& q);
  /// Applies the best of Candidates (BestCandidate); false when none qualifies.
  bool ApplyBestCandidate();
  bool TryFlips(int t);
  bool TrySmoothing(int t);
  bool TryPeel(int t);
  /// Whether tet t covers a voxel of its own material (cached per slot).
  bool Supported(int t);
  bool TryLensPeel(int t);
  /// A boundary 2-2 around a bad tet whose faces are coplanar only within the peel's turn,
  /// taken if it misclassifies no voxel more (ReplacementKeepsVoxels).
  bool TryBoundaryFlip(int t);
  bool TryRelabel(int t);
  /// The mesh-derived classes of a tet's vertices, before a change that may take a material
  /// from them (the relabel, an island's removal).
  std::array<int, 4> DerivedClasses(const std::array<int, 4>& tet) const;
  /// After that change: each vertex's class falls by what the mesh's fell, its constraint is
  /// recomputed and its star queued (the vertex may move now).
  void Reclassify(const std::array<int, 4>& tet, const std::array<int, 4>& before);
  /// Whether t may have its vertices relocated or an edge contracted (the last resorts).
  bool LastResort(int t) const;
  /// Whether the relocation acts at all (LastResort's conditions but the tet's quality).
  bool Relocates() const;
  bool TryRelocate(int t);
  /// The rescue's allowances (section 5), from the labels' domain voxels and the mesh's tets.
  void SetRescueVoxels(const LabelGrid& labels);
  /// The voxels a peel, relocation or contraction of tet t may misclassify: if t is Rescued,
  /// the step's allowance (a smaller one after the first queue pass) within what is left, else 0.
  int RescueSlack(int t) const;
  /// Whether tet t is below the rescue's bound: RescueFraction of the target in the first
  /// queue pass, RescueLateFraction after it.
  bool Rescued(int t) const;
  /// After v moved freely: the surfaces, curves and constraints of its star's vertices, each
  /// once (FlipSession.cxx).
  void RefreshStar(int v);
  /// The best contraction of an edge of t (q: its new tets' qualities); false if none.
  bool BestContraction(int t, EdgeContraction& best, std::vector<double>& q);
  /// Whether edge (a, b) may be contracted onto a point between its ends (SessionContraction.cxx).
  bool MayContractBetween(int a, int b) const;
  /// The best such contraction of an edge of t, if its worst beats bestWorst (then best, q and
  /// bestWorst are its).
  void BestContractionBetween(int t,
    EdgeContraction& best,
    std::vector<double>& q,
    double& bestWorst);
  /// Removes t if it has no face neighbour (an island of its material; SessionContraction.cxx).
  bool TryDropIsland(int t);
  bool TryContract(int t);
  /// Applies a contraction and the re-insertion of its removed vertex (EdgeContraction.h).
  void ApplyContraction(const EdgeContraction& c,
    const std::vector<double>& q,
    const VertexInsertion& insertion);

  const FlipOptimizerParameters& P;
  int NumberOfThreads = 1;
  StopFlag Stop;                     // polled by the workers of the parallel loops
  const LabelGrid* Labels = nullptr; // the image, for the boundary peel's voxel test
  double Target = 0;                 // rank of the target quality (FastQuality.h)
  TetTopology Topo;
  std::vector<double> Q;   // per slot quality
  std::vector<double> Key; // per slot key in the heap, NotQueued otherwise
  FlipContext Ctx;
  MaterialVolumeBudget Budget; // what the inexact surface flips may still move
  InterfaceAreaBudget Areas;   // the interface area the peels may still expose
  FlipSelection Select;
  VertexSmoother Smoother;
  RelocationBudget Relocation;  // what the relocations may still move
  RelocationBudget Contraction; // and the contractions, on their own
  double RelocateBelow = 0;     // rank below which a tet's vertices may be relocated
  double BoundaryFlipBelow = 0; // rank below which a tet may take a boundary 2-2 in the turn
  double ContractBelow = 0;     // and its edges contracted
  double RescueBelow = 0;       // and may misclassify voxels (RescueSlack), as its peels
  double RescueLateBelow = 0;   // the same after the first queue pass
  long long RescueVoxels = 0;   // the rescue's allowance left, voxels
  long long RescueReserve = 0;  // what the first queue pass leaves of it for the later rounds
  int RescueStepVoxels = 0;     // the most one rescue step may misclassify
  int RescueLateStepVoxels = 0; // the same after the first queue pass
  std::vector<std::uint8_t> Classes;
  std::vector<std::uint8_t> Given; // the given classes (if any), as the contractions left them
  std::vector<VertexConstraint> Constraints;
  ConstraintModel Model; // the input's surfaces and curves around the sliding vertices
  RankQueue Heap;        // (rank, slot), the least first; stale entries stay (QueuePass)
  std::vector<FlipCandidate> Candidates;
  long long WorkLeft = 0;               // queue pops left for the whole run (WorkPerTet)
  std::vector<unsigned> Moves;          // per vertex: accepted moves (Supported's cache key)
  std::vector<unsigned> SupportStamp;   // per slot: the key of Support, 0 = none
  std::vector<std::uint8_t> Support;    // per slot: Supported(t)
  std::vector<std::uint8_t> Relabelled; // per slot: made by TryRelabel (never relabelled again)
  Progress& Prog;
  FlipOptimizerResult& R;
  bool BudgetHit = false; // a flip queue ran out of MaximumNumberOfIterations or WorkLeft
};
} // namespace flipsession
} // namespace voxeltet
#endif
