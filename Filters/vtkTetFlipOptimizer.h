/**
 * @class   vtkTetFlipOptimizer
 * @brief   Improves a tetrahedral mesh by flips, boundary enhancement and vertex smoothing.
 *
 * The last stage of VoxelTet (Dardenne, Valette et al. 2009, sections 4.2.2 and 4.2.3): a
 * priority queue on the worst tet quality (QualityMeasure: minimal dihedral angle, radius
 * ratio or mean ratio) applies, to the worst tet first, the flip that most raises the worst
 * quality of the tets it replaces: 2-3, 3-2, 4-4, edge removal (m tets around an edge),
 * multi-face removal, the paper's 5-4 sliver removal and, where two surface faces are coplanar,
 * 2-2 on the domain boundary and 4-4 across an interface. A change is accepted only if it
 * raises that local worst quality, so the worst quality of the mesh never decreases. Beyond the
 * paper, when no flip helps, optimisation-based smoothing moves the tet's vertices (interior
 * vertices freely, interface vertices inside an exactly planar interface or, on a curved one,
 * sliding on the input's surface triangles (SmoothBoundaryVertices), junction-curve vertices
 * along the input's curve (SmoothCurveVertices), corner vertices never; a curve move keeps the
 * surface faces' normals within MaximumNormalDeviation); as a last resort a flat tet on the
 * curved boundary, or a thin lens of them, may be removed (RemoveBoundarySlivers). Validity is
 * decided with exact predicates (CGAL Epick): no tet is ever inverted or flat, interior flips keep
 * the boundary and interface faces, and every material's volume is kept exactly unless the boundary
 * pass (on purpose), the sliver removal or the sliding of curved-surface and curve vertices (both
 * by small amounts) change it.
 *
 * Input port 0: a vtkUnstructuredGrid of VTK_TETRA cells with an integer cell array
 * `MaterialId` (absent: one material), and optionally the point array `VertexClass`
 * (0 interior, 1 interface, 2 curve, 3 point) of vtkCVDDualTetrahedralizer; the classes are
 * also derived from the mesh (labels around each vertex, domain outside included) and the
 * larger of the two is used.
 * Input port 1 (optional): the labeled vtkImageData the mesh came from, label array chosen by
 * LabelArrayName or SetInputArrayToProcess(0, 1, 0, association, name) (default: the point,
 * else cell, scalars);
 * with it and BoundaryEnhancement, tets covering voxels of other labels are flipped or
 * relabelled to reduce those voxels (paper Fig. 8). A grey-value image (UseIsoValue) is
 * thresholded like the clustering's; its fit target is the grey values' iso-surface.
 *
 * Output: the optimised tets on the same points in the same order (smoothing moves some),
 * `MaterialId` (the input's values), `VertexClass` (unsigned char) and every other input point
 * array passed unchanged; input cell arrays other than MaterialId are dropped (the tets
 * change). Field data: `FlipKinds` + `FlipCounts` (flips per kind), `QualityStatisticNames` +
 * `QualityBefore` / `QualityAfter` (number of tets, min / mean / first percentile of Q1 in
 * degrees, max Q2, min / mean Q3 and Q4, tets below 6 / 12 / 18 degrees), `VertexMoves`,
 * `EnhancementFlips`, `MisassignedVoxels` (before, after) and `OptimizerStopReason`.
 *
 * Deterministic: the same input gives the same output, whatever NumberOfThreads (the flip
 * queue is sequential; only independent per-tet and per-vertex work is threaded).
 *
 * @warning Parameters are clamped to their documented ranges. A non-tetrahedral or
 * non-conforming input (a face on three tets, a bad index, a non-integer MaterialId) is an
 * error with an empty output. CoplanarityTolerance > 0 (default 5) lets interface flips bend
 * an interface by that angle, so the volumes are then kept within 0.5 % per material.
 *
 * @sa vtkCVDDualTetrahedralizer vtkDiscreteCVDClustering vtkVoxelMedialAxisDensity
 */
#ifndef vtkTetFlipOptimizer_h
#define vtkTetFlipOptimizer_h

#include "voxeltetFiltersModule.h" // for export macro
#include "vtkUnstructuredGridAlgorithm.h"

#include <string>

class VOXELTETFILTERS_EXPORT vtkTetFlipOptimizer : public vtkUnstructuredGridAlgorithm
{
public:
  static vtkTetFlipOptimizer* New();
  vtkTypeMacro(vtkTetFlipOptimizer, vtkUnstructuredGridAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum QualityMeasures
  {
    MIN_DIHEDRAL = 0,
    RADIUS_RATIO = 1,
    MEAN_RATIO = 2
  };

  ///@{
  /**
   * The quality driving the queue: MIN_DIHEDRAL (default, the paper's Q1), RADIUS_RATIO (Q3)
   * or MEAN_RATIO (Q4).
   */
  vtkSetClampMacro(QualityMeasure, int, MIN_DIHEDRAL, MEAN_RATIO);
  vtkGetMacro(QualityMeasure, int);
  ///@}

  ///@{
  /**
   * Tets below this quality are worked on: degrees for MIN_DIHEDRAL, a ratio in (0, 1] for the
   * others (above 1: as far as possible). Default 40, range 0 to 180.
   */
  vtkSetClampMacro(TargetQuality, double, 0.0, 180.0);
  vtkGetMacro(TargetQuality, double);
  ///@}

  ///@{
  /**
   * Budget of queue pops per flip pass (each pop tries every flip on one tet). Default
   * 600000, range 0 to 1e9.
   */
  vtkSetClampMacro(MaximumNumberOfIterations, int, 0, 1000000000);
  vtkGetMacro(MaximumNumberOfIterations, int);
  ///@}

  ///@{
  /**
   * Budget of queue pops over the whole run, per input tet (plus 1000): the optimizer always
   * ends in a time proportional to the mesh size (a dual mesh needs 0.5 to 10 pops per tet).
   * Reaching it ends the optimisation with a warning; the mesh stays valid. Default 100,
   * range 1 to 1e6.
   */
  vtkSetClampMacro(WorkPerTet, double, 1.0, 1e6);
  vtkGetMacro(WorkPerTet, double);
  ///@}

  ///@{
  /**
   * 2-3, 3-2, 4-4, edge removal, multi-face removal and 5-4 flips inside each material.
   * Default on.
   */
  vtkSetMacro(InteriorFlips, bool);
  vtkGetMacro(InteriorFlips, bool);
  vtkBooleanMacro(InteriorFlips, bool);
  ///@}

  ///@{
  /**
   * 2-2 flips on the domain boundary and 4-4 flips across interfaces where the two faces are
   * coplanar (see CoplanarityTolerance). Default on.
   */
  vtkSetMacro(BoundaryFlips, bool);
  vtkGetMacro(BoundaryFlips, bool);
  vtkBooleanMacro(BoundaryFlips, bool);
  ///@}

  ///@{
  /**
   * Angle in degrees up to which two interface faces count as coplanar for an interface flip;
   * such flips move at most 0.5 % of each material's volume over the run
   * (Documentation/Algorithm.md section 5). Domain-boundary 2-2 flips stay exact. 0 means
   * exactly coplanar (exact predicate): surfaces and volumes are kept exactly. Default 5,
   * range 0 to 10.
   */
  vtkSetClampMacro(CoplanarityTolerance, double, 0.0, 10.0);
  vtkGetMacro(CoplanarityTolerance, double);
  ///@}

  ///@{
  /**
   * When nothing else raises a flat tet lying on the curved domain boundary (its four vertices
   * on the surface), remove it if the surface turns by less than BoundarySliverAngle degrees
   * there, if it is flatter than that angle and the surface around it becomes strictly
   * smoother (a folded fin), or, with an image, if it covers no voxel of its material; and a
   * thin lens of such tets (connected, flatter than the angle, one material, at most 64) as a
   * whole where one alone would pinch the surface. A lens never exposes interface faces; a
   * single flat tet may, within its material's 0.5 % volume budget (the interface flips') and
   * 0.5 % of each interface's area. The domain then changes by the removed volume. With an
   * image, a tet below a quarter of the TargetQuality that nothing else raised may also take a
   * boundary 2-2 flip whose two faces are within the angle (not only exactly coplanar), where no
   * voxel more is misclassified.
   * Default on; angle default 20, range 0 to 45.
   */
  vtkSetMacro(RemoveBoundarySlivers, bool);
  vtkGetMacro(RemoveBoundarySlivers, bool);
  vtkBooleanMacro(RemoveBoundarySlivers, bool);
  vtkSetClampMacro(BoundarySliverAngle, double, 0.0, 45.0);
  vtkGetMacro(BoundarySliverAngle, double);
  ///@}

  ///@{
  /**
   * When nothing else raises a flat tet between materials (flatter than BoundarySliverAngle,
   * no domain-boundary face), give it to the neighbouring material sharing the most face area
   * with it, within the 0.5 % volume budget of both materials, never removing a component of
   * its material and keeping every material a 2-manifold; its vertices may then move and the
   * interior flips remove it. With BoundaryFlips only; none with CoplanarityTolerance 0
   * (volumes kept exactly). With the label image, FitSurface and Smoothing it also moves a
   * junction-curve or corner vertex of a tet below half the TargetQuality freely (the
   * relocation), or else contracts one of the tet's edges and puts the removed vertex back
   * on a long interface edge (the contraction: the vertex count stays).
   * Default on.
   */
  vtkSetMacro(RelabelInterfaceSlivers, bool);
  vtkGetMacro(RelabelInterfaceSlivers, bool);
  vtkBooleanMacro(RelabelInterfaceSlivers, bool);
  ///@}

  ///@{
  /**
   * Largest number of tets around an edge for edge removal. Default 7, range 3 to 10.
   */
  vtkSetClampMacro(MaximumRingSize, int, 3, 10);
  vtkGetMacro(MaximumRingSize, int);
  ///@}

  ///@{
  /**
   * Optimisation-based vertex smoothing interleaved with the flips. Default on.
   */
  vtkSetMacro(Smoothing, bool);
  vtkGetMacro(Smoothing, bool);
  vtkBooleanMacro(Smoothing, bool);
  ///@}

  ///@{
  /**
   * With Smoothing: let interface vertices on a curved surface (one surface, not a curve or a
   * corner) slide on the input's piecewise-linear surface: a tangential step, projected back
   * onto the input's boundary or interface triangles around the vertex, accepted only if every
   * tet stays positive and the local worst quality rises. The step then drops its component
   * along the star's volume gradient, so the volumes around the vertex are kept (to rounding)
   * and the vertex ends by the chords' cut off the input's surface. Off: such vertices stay
   * fixed. Default on.
   */
  vtkSetMacro(SmoothBoundaryVertices, bool);
  vtkGetMacro(SmoothBoundaryVertices, bool);
  vtkBooleanMacro(SmoothBoundaryVertices, bool);
  ///@}

  ///@{
  /**
   * With Smoothing: let vertices of a junction curve (where three labels meet, or the domain
   * boundary and an interface) slide along the input's piecewise-linear curve: a step along
   * the curve, projected back onto the curve's two segments around the vertex, accepted under
   * the same guards. Corners (where curves meet or end) stay. Off: curve vertices stay fixed.
   * Default on.
   */
  vtkSetMacro(SmoothCurveVertices, bool);
  vtkGetMacro(SmoothCurveVertices, bool);
  vtkBooleanMacro(SmoothCurveVertices, bool);
  ///@}

  ///@{
  /**
   * Sliding curve vertices: the largest angle (degrees) between a surface face around the
   * moved vertex and its interface's normal around the vertex; a move may leave a face beyond
   * it (and beyond the input's own spread there) only if that face's angle does not grow.
   * Patch vertices are not bounded. 180: no bound. Default 30, range 0 to 180.
   */
  vtkSetClampMacro(MaximumNormalDeviation, double, 0.0, 180.0);
  vtkGetMacro(MaximumNormalDeviation, double);
  ///@}

  ///@{
  /**
   * Rounds of (flip queue, smoothing sweep) after the first flip queue. Default 4, range 0
   * to 50.
   */
  vtkSetClampMacro(NumberOfSmoothingPasses, int, 0, 50);
  vtkGetMacro(NumberOfSmoothingPasses, int);
  ///@}

  ///@{
  /**
   * With an image on port 1: the paper's boundary enhancement before the quality flips.
   * Default on.
   */
  vtkSetMacro(BoundaryEnhancement, bool);
  vtkGetMacro(BoundaryEnhancement, bool);
  vtkBooleanMacro(BoundaryEnhancement, bool);
  ///@}

  ///@{
  /**
   * With an image on port 1: boundary and interface vertices move onto the smooth sub-voxel
   * surface of the labels (Gaussian-smoothed label indicators, Documentation/Algorithm.md
   * section 5.1; for a grey image with UseIsoValue, the iso-surface of its values), every move
   * guarded, before and between the rounds and after the last. Off keeps the voxel-face
   * surface. Without an image nothing is fitted. Default on.
   */
  vtkSetMacro(FitSurface, bool);
  vtkGetMacro(FitSurface, bool);
  vtkBooleanMacro(FitSurface, bool);
  ///@}

  ///@{
  /**
   * With FitSurface on a label image: after the last fit, the boundary and interface vertices
   * move by the least displacement that gives every material the volume of its voxels (each
   * vertex at most one voxel, every move guarded as the fit's; Documentation/Algorithm.md
   * section 5.2). Off leaves the fitted surface as it is. Not for a grey image (UseIsoValue).
   * Default on.
   */
  vtkSetMacro(BalanceVolumes, bool);
  vtkGetMacro(BalanceVolumes, bool);
  vtkBooleanMacro(BalanceVolumes, bool);
  ///@}

  ///@{
  /**
   * Standard deviation, in voxels, of the Gaussian that smooths the labels into the target
   * surface of FitSurface. Default 1, range 0.25 to 3.
   */
  vtkSetClampMacro(SurfaceSmoothingScale, double, 0.25, 3.0);
  vtkGetMacro(SurfaceSmoothingScale, double);
  ///@}

  ///@{
  /**
   * For a grey-value image on port 1 (the clustering's output of a grey image carries it): the
   * domain is where value >= IsoValue, as for vtkDiscreteCVDClustering, and the target of
   * FitSurface is the trilinear iso-surface {value = IsoValue} of the grey values themselves
   * (Documentation/Algorithm.md section 5.1), not a smoothing of the thresholded labels. Give
   * the clustering's values. Default off, 0.5.
   */
  vtkSetMacro(UseIsoValue, bool);
  vtkGetMacro(UseIsoValue, bool);
  vtkBooleanMacro(UseIsoValue, bool);
  vtkSetMacro(IsoValue, double);
  vtkGetMacro(IsoValue, double);
  ///@}

  ///@{
  /**
   * Label of the image's voxels outside the domain (port 1 only). Default 0.
   */
  vtkSetMacro(BackgroundLabel, long long);
  vtkGetMacro(BackgroundLabel, long long);
  ///@}

  ///@{
  /**
   * Name of the image's label array (port 1; point or cell data). Empty (default): the array
   * set with SetInputArrayToProcess(0, 1, ...), else the shared fallback (the point scalars,
   * else the cell scalars, else the first integer point array).
   */
  vtkSetStdStringFromCharMacro(LabelArrayName);
  vtkGetCharFromStdStringMacro(LabelArrayName);
  ///@}

  ///@{
  /**
   * Threads for the parallel parts (voxel counts of the boundary enhancement, adjacency,
   * qualities, vertex classes); 0 (default) uses all cores. The result does not depend on it.
   */
  vtkSetClampMacro(NumberOfThreads, int, 0, 1024);
  vtkGetMacro(NumberOfThreads, int);
  ///@}

  /// Sets the optional labeled image (port 1).
  void SetImageConnection(vtkAlgorithmOutput* output);

protected:
  vtkTetFlipOptimizer();
  ~vtkTetFlipOptimizer() override = default;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  int QualityMeasure = MIN_DIHEDRAL;
  double TargetQuality = 40.0;
  int MaximumNumberOfIterations = 600000;
  double WorkPerTet = 100.0;
  bool InteriorFlips = true;
  bool BoundaryFlips = true;
  double CoplanarityTolerance = 5.0;
  int MaximumRingSize = 7;
  bool RemoveBoundarySlivers = true;
  double BoundarySliverAngle = 20.0;
  bool RelabelInterfaceSlivers = true;
  bool Smoothing = true;
  bool SmoothBoundaryVertices = true;
  bool SmoothCurveVertices = true;
  double MaximumNormalDeviation = 30.0;
  int NumberOfSmoothingPasses = 4;
  bool BoundaryEnhancement = true;
  bool FitSurface = true;
  bool BalanceVolumes = true;
  double SurfaceSmoothingScale = 1.0;
  bool UseIsoValue = false;
  double IsoValue = 0.5;
  long long BackgroundLabel = 0;
  std::string LabelArrayName;
  int NumberOfThreads = 0;

private:
  vtkTetFlipOptimizer(const vtkTetFlipOptimizer&) = delete;
  void operator=(const vtkTetFlipOptimizer&) = delete;
};

#endif
