/**
 * @class   vtkVoxelMedialAxisDensity
 * @brief   Density map of a labeled image from its medial axis, to steer the CVD clustering.
 *
 * The first stage of VoxelTet (Dardenne, Valette et al. 2009, section 4.1, Fig. 2b-c;
 * Documentation/Algorithm.md section 2). The boundary set is every face between two voxels of
 * different labels (background included; the image frame is not a boundary). The filter computes
 *  - `Distance`: the exact Euclidean distance (physical units, anisotropic spacing honoured)
 *    from each voxel centre to the nearest boundary-face midpoint; -1 when there is no boundary;
 *  - `MedialAxis` (unsigned char, 1 = medial): the discrete medial axis of every region, the
 *    objects and the background (the background's axis, e.g. in a thin gap between two
 *    objects, shapes the local feature size too), pruned by MedialAxisPruning;
 *  - `LocalFeatureSize`: on the domain voxels with a boundary face, the distance from their
 *    boundary point to the nearest medial voxel (lfs); 0 elsewhere;
 *  - `Size`: the sizing field h(x) = min over boundary voxels y of lfs(y) + K |x - y|, which
 *    is K-Lipschitz (K = Gradation, Alliez et al. 2005), clamped to [MinimumSize, MaximumSize];
 *    0 outside the domain;
 *  - `Density` (ArrayNames::Density): rho = c (h / v)^-5 times the optional user density, 0
 *    outside, with v the cube root of the voxel volume; c makes the sum of rho^(3/5) (the
 *    predicted number of CVD sites per voxel) over the domain voxels equal NumberOfVertices.
 *    Per voxel, not per unit volume: the values do not depend on the scale of the image (any
 *    positive finite spacing). The clustering does not depend on a constant factor of it.
 *
 * Input (port 0): vtkImageData with an integer label array, point data (one voxel per point, as
 * the .vti/.mha/.nii readers deliver) or cell data, chosen with SetInputArrayToProcess(0, ...);
 * without a selection, the point scalars (else the cell scalars) are used. A float image is
 * accepted with UseIsoValue (label 1 where value >= IsoValue). Origin and direction are kept.
 *
 * Output (port 0): a shallow copy of the input image (so that the labels stay for
 * vtkDiscreteCVDClustering, which uses the `Density` array when present) plus `Density`, and
 * the four other arrays above with OutputFeatureArrays, with the association (point or cell) of
 * the labels.
 *
 * Deterministic and independent of NumberOfThreads (OpenMP over grid lines and slabs, fixed
 * order reductions).
 *
 * @warning An image with a single label and no background has no boundary: the filter warns
 * and writes Distance = -1, no medial axis and a uniform Size and Density. An image that is
 * all background, Gradation <= 0, MinimumSize > MaximumSize (both set), a missing or invalid
 * user density or label array are errors with an empty output.
 *
 * @sa vtkDiscreteCVDClustering vtkCVDDualTetrahedralizer vtkTetFlipOptimizer
 */
#ifndef vtkVoxelMedialAxisDensity_h
#define vtkVoxelMedialAxisDensity_h

#include "voxeltetFiltersModule.h" // for export macro
#include "vtkImageAlgorithm.h"

#include <string>

class VOXELTETFILTERS_EXPORT vtkVoxelMedialAxisDensity : public vtkImageAlgorithm
{
public:
  static vtkVoxelMedialAxisDensity* New();
  vtkTypeMacro(vtkVoxelMedialAxisDensity, vtkImageAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /**
   * Gradation K of the sizing field: h grows by at most K per unit length away from the
   * boundary. Small K: nearly uniform refinement driven by the thinnest part; large K: the
   * refinement stays local. Default 0.5; must be > 0 (0 is an error).
   */
  vtkSetClampMacro(Gradation, double, 0.0, 1.0e6);
  vtkGetMacro(Gradation, double);
  ///@}

  ///@{
  /**
   * Lower clamp of the size h (physical units). 0 (default): automatic, the largest voxel
   * spacing (a CVD cell is at least a voxel; this also bounds the effect of 1-voxel noise).
   */
  vtkSetClampMacro(MinimumSize, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(MinimumSize, double);
  ///@}

  ///@{
  /**
   * Upper clamp of the size h (physical units). 0 (default): automatic, no upper clamp.
   * A MinimumSize larger than a set MaximumSize is an error.
   */
  vtkSetClampMacro(MaximumSize, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(MaximumSize, double);
  ///@}

  ///@{
  /**
   * Uniform mode: h is the constant (domain volume / NumberOfVertices)^(1/3) and the density is
   * uniform (times the user density); the medial axis is still computed for display.
   * Default off.
   */
  vtkSetMacro(Uniform, bool);
  vtkGetMacro(Uniform, bool);
  vtkBooleanMacro(Uniform, bool);
  ///@}

  ///@{
  /**
   * Pruning of the medial axis: the minimum angle (degrees) between the directions in which
   * two neighbouring voxels see their nearest boundary faces. Two sides of a thin part are at
   * 180, a box edge at 90; the branches grown by 1-voxel noise are seen at small angles.
   * Default 80, range 0 (no pruning) to 180.
   */
  vtkSetClampMacro(MedialAxisPruning, double, 0.0, 180.0);
  vtkGetMacro(MedialAxisPruning, double);
  ///@}

  ///@{
  /**
   * The vertex budget the density predicts (sum of rho^(3/5) over the domain voxels). It only
   * scales Density, which the clustering divides out: the clustering's NumberOfClusters alone
   * sets the vertex count, and the result is the same whatever this value. Default 1000.
   */
  vtkSetClampMacro(NumberOfVertices, int, 1, VTK_INT_MAX);
  vtkGetMacro(NumberOfVertices, int);
  ///@}

  ///@{
  /**
   * Name of an optional painted density (one component per voxel, finite, >= 0, same
   * association as the labels) that multiplies rho. Empty (default): none. A name the input
   * does not have is an error.
   */
  vtkSetStdStringFromCharMacro(UserDensityArrayName);
  vtkGetCharFromStdStringMacro(UserDensityArrayName);
  ///@}

  ///@{
  /**
   * Label outside the domain. Default 0.
   */
  vtkSetMacro(BackgroundLabel, long long);
  vtkGetMacro(BackgroundLabel, long long);
  ///@}

  ///@{
  /**
   * For a floating-point image: the domain is where value >= IsoValue. Default off, 0.5.
   */
  vtkSetMacro(UseIsoValue, bool);
  vtkGetMacro(UseIsoValue, bool);
  vtkBooleanMacro(UseIsoValue, bool);
  vtkSetMacro(IsoValue, double);
  vtkGetMacro(IsoValue, double);
  ///@}

  ///@{
  /**
   * CropToDomain: the stage works on the domain's bounding box only (time and memory scale with
   * the box, not with the image).
   * Only the domain's bounding box grown by 8 voxels (aligned, see CropMargin in
   * Common/LabelGrid.h) is computed and held in memory; the output arrays still cover the whole
   * image: outside the box Distance is -1 and MedialAxis 0 (not computed there), the other
   * arrays 0 as everywhere outside the domain. The density of the domain can differ from the
   * uncropped one only where a boundary point's nearest medial voxel is a background one more
   * than 7 voxels outside the domain's box (Documentation/Algorithm.md section 0). Default on.
   */
  vtkSetMacro(CropToDomain, bool);
  vtkGetMacro(CropToDomain, bool);
  vtkBooleanMacro(CropToDomain, bool);
  ///@}

  ///@{
  /**
   * OutputFeatureArrays: also output Distance, MedialAxis, LocalFeatureSize and Size (13 bytes
   * per image voxel; the clustering reads Density only). Off (default): the output has the
   * labels and Density, and the stage's peak memory is lower (the arrays are freed before the
   * output is written).
   */
  vtkSetMacro(OutputFeatureArrays, bool);
  vtkGetMacro(OutputFeatureArrays, bool);
  vtkBooleanMacro(OutputFeatureArrays, bool);
  ///@}

  ///@{
  /**
   * Threads (0, the default: all cores). The result does not depend on it.
   */
  vtkSetClampMacro(NumberOfThreads, int, 0, 1024);
  vtkGetMacro(NumberOfThreads, int);
  ///@}

  /// Medial voxels and sizing propagation rounds of the last execution (tests, CLI).
  vtkGetMacro(LastNumberOfMedialVoxels, vtkIdType);
  vtkGetMacro(LastNumberOfSizingRounds, int);

protected:
  vtkVoxelMedialAxisDensity();
  ~vtkVoxelMedialAxisDensity() override = default;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestUpdateExtent(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  double Gradation = 0.5;
  double MinimumSize = 0.0;
  double MaximumSize = 0.0;
  bool Uniform = false;
  double MedialAxisPruning = 80.0;
  int NumberOfVertices = 1000;
  std::string UserDensityArrayName;
  long long BackgroundLabel = 0;
  bool UseIsoValue = false;
  double IsoValue = 0.5;
  int NumberOfThreads = 0;
  bool CropToDomain = true;
  bool OutputFeatureArrays = false;
  vtkIdType LastNumberOfMedialVoxels = 0;
  int LastNumberOfSizingRounds = 0;

private:
  vtkVoxelMedialAxisDensity(const vtkVoxelMedialAxisDensity&) = delete;
  void operator=(const vtkVoxelMedialAxisDensity&) = delete;
};

#endif
