/**
 * @class   vtkDiscreteCVDClustering
 * @brief   Clusters the voxels of a labeled image into a discrete centroidal Voronoi diagram.
 *
 * The second stage of VoxelTet (Dardenne, Valette et al. 2009, section 4.1): the voxels of the
 * domain (every label but BackgroundLabel) are grouped into NumberOfClusters connected clusters
 * that minimise the CVD energy sum_i sum_p m_p |gamma_p - z_i|^2, with m_p = density x voxel
 * volume. With ConstrainBoundarySites, a cluster that touches a boundary between labels has its
 * site z_i on that boundary, on a junction curve or a junction point when it touches one (paper
 * eqs. 9-11). Each site becomes a vertex of the tetrahedral mesh (vtkCVDDualTetrahedralizer).
 *
 * Input (port 0): vtkImageData with an integer label array, point data (one voxel per point, as
 * the .vti/.mha/.nii readers deliver) or cell data, chosen with SetInputArrayToProcess(0, ...);
 * without a selection, the point scalars (else the cell scalars) are used. A float image is
 * accepted with UseIsoValue: label 1 where value >= IsoValue. Spacing (anisotropic), origin and
 * direction matrix are honoured. An optional per-voxel density (DensityArrayName; by default the
 * "Density" array of vtkVoxelMedialAxisDensity when the input has one, else uniform).
 *
 * Output port 0: the input image plus `ClusterId` (int, -1 outside the domain) and `VoxelClass`
 * (1 interior, 2 interface, 3 junction curve, 4 junction point, 0 outside) with the labels'
 * association, and in its field data the sites (`SitePosition`, `SiteClass`, `SiteLabels`,
 * `SiteEnergy`, `LabelArrayName`, `BackgroundLabel`): all that the tetrahedralizer needs.
 * Output port 1: the sites as vtkPolyData vertices (world coordinates) with point data
 * `SiteClass` (0 interior, 1 interface, 2 curve, 3 point), `SiteLabels` (4 components: the label
 * set around the site, unused slots repeat the last label) and `SiteEnergy`.
 *
 * Deterministic: the same input and Seed give the same ClusterId, whatever NumberOfThreads.
 *
 * @warning NumberOfClusters larger than the number of domain voxels is clamped with a warning.
 * Bad input (no or non-integer label array, empty domain, invalid density) is an error and gives
 * empty outputs.
 *
 * @sa vtkVoxelMedialAxisDensity vtkCVDDualTetrahedralizer vtkTetFlipOptimizer
 */
#ifndef vtkDiscreteCVDClustering_h
#define vtkDiscreteCVDClustering_h

#include "voxeltetFiltersModule.h" // for export macro
#include "vtkImageAlgorithm.h"

#include <string>

class vtkPolyData;

class VOXELTETFILTERS_EXPORT vtkDiscreteCVDClustering : public vtkImageAlgorithm
{
public:
  static vtkDiscreteCVDClustering* New();
  vtkTypeMacro(vtkDiscreteCVDClustering, vtkImageAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /**
   * The vertex budget N: the number of clusters (sites) to make. Default 1000, at least 1;
   * clamped (with a warning) to the number of domain voxels.
   */
  vtkSetClampMacro(NumberOfClusters, int, 1, VTK_INT_MAX);
  vtkGetMacro(NumberOfClusters, int);
  ///@}

  ///@{
  /**
   * Budget of ACVD swap passes over the cluster-boundary voxels; the clustering usually
   * converges (a pass without a move) well before. Default 200, range 0 to 100000.
   */
  vtkSetClampMacro(MaximumNumberOfPasses, int, 0, 100000);
  vtkGetMacro(MaximumNumberOfPasses, int);
  ///@}

  ///@{
  /**
   * The passes of a level end when its energy decreased by at most this fraction over the last
   * 5 passes (converged by the energy tolerance). 0: only a pass without moves, or the budget,
   * ends them. Default 1e-4, range 0 to 1.
   */
  vtkSetClampMacro(EnergyTolerance, double, 0.0, 1.0);
  vtkGetMacro(EnergyTolerance, double);
  ///@}

  ///@{
  /**
   * The passes of a level end when its sites moved by at most this fraction of their clusters'
   * size per pass (root mean square over the clusters and the last 5 passes; a cluster's size:
   * the edge of a cube of its volume). 0: only the energy tolerance, a pass without moves or the
   * budget end them. Default 0.02, range 0 to 1.
   */
  vtkSetClampMacro(SiteTolerance, double, 0.0, 1.0);
  vtkGetMacro(SiteTolerance, double);
  ///@}

  ///@{
  /**
   * Where labels meet, no cluster is expected smaller than this fraction of the mean cluster
   * (domain voxels / NumberOfClusters): a budget too coarse for the medial axis's sizes then
   * spreads its sites nearly evenly (better element quality and agreement with the labels on
   * atlases). 0: the density's own sizes, down to 24 voxels, which keeps thin parts inside a
   * thick label (a CT's vessels) at a coarse budget. Default 0.8, range 0 to 1.
   */
  vtkSetClampMacro(JunctionClusterFraction, double, 0.0, 1.0);
  vtkGetMacro(JunctionClusterFraction, double);
  ///@}

  ///@{
  /**
   * Seed of the random initialisation. Default 0.
   */
  vtkSetClampMacro(Seed, int, 0, VTK_INT_MAX);
  vtkGetMacro(Seed, int);
  ///@}

  ///@{
  /**
   * Put the sites of clusters that touch a boundary between labels on that boundary (paper
   * eq. 11). Default on; off gives the plain centroids.
   */
  vtkSetMacro(ConstrainBoundarySites, bool);
  vtkGetMacro(ConstrainBoundarySites, bool);
  vtkBooleanMacro(ConstrainBoundarySites, bool);
  ///@}

  ///@{
  /**
   * Give every 6-connected component of the domain at least one site, however small (the
   * budget is raised, with a warning, when there are more components than clusters). Default
   * off: a component of fewer voxels than a mean cluster (domain voxels / NumberOfClusters) is
   * left out of the clustering (ClusterId -1) and named in a warning with the budget that
   * would keep it.
   */
  vtkSetMacro(KeepAllComponents, bool);
  vtkGetMacro(KeepAllComponents, bool);
  vtkBooleanMacro(KeepAllComponents, bool);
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
   * Name of a per-voxel density array (finite, >= 0; larger = smaller clusters). Empty (the
   * default): the "Density" array if the input has one, else a uniform density. A name that
   * the input does not have is an error. When the input's producer releases its output after
   * this run (vtkDemandDrivenPipeline::SetReleaseDataFlag, as the CLI does) and the array is
   * vtkVoxelMedialAxisDensity's, referenced once, the filter takes its storage instead of a
   * copy: the input's array is left empty and the output has none.
   */
  vtkSetStdStringFromCharMacro(DensityArrayName);
  vtkGetCharFromStdStringMacro(DensityArrayName);
  ///@}

  ///@{
  /**
   * CropToDomain: the stage works on the domain's bounding box only (time and memory scale with
   * the box, not with the image).
   * Only the domain's bounding box grown by 8 voxels (aligned, see CropMargin in
   * Common/LabelGrid.h) is clustered and held in memory; ClusterId and VoxelClass still cover the
   * whole image (-1 and 0 outside the domain, as without the crop). The clustering of the box is
   * not bitwise that of the whole image (the passes' slabs and the centring of the coordinates
   * follow the grid's extent: Documentation/Algorithm.md section 0). Default on.
   */
  vtkSetMacro(CropToDomain, bool);
  vtkGetMacro(CropToDomain, bool);
  vtkBooleanMacro(CropToDomain, bool);
  ///@}

  ///@{
  /**
   * Threads for the parallel parts; 0 (default) uses all cores. The result does not depend on it.
   */
  vtkSetClampMacro(NumberOfThreads, int, 0, 1024);
  vtkGetMacro(NumberOfThreads, int);
  ///@}

  /// The sites (output port 1); GetOutput() is the clustered image (port 0).
  vtkPolyData* GetSitesOutput();

  /// Passes run (on the input grid) and the final energy of the last execution (for tests and
  /// the CLI).
  vtkGetMacro(LastNumberOfPasses, int);
  vtkGetMacro(LastEnergy, double);
  /// The passes of each level of the last execution, coarsest first, one line each: grid,
  /// domain voxels, passes, moves of the first and the last pass, why they ended.
  vtkGetCharFromStdStringMacro(LastLevelReport);

protected:
  vtkDiscreteCVDClustering();
  ~vtkDiscreteCVDClustering() override = default;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int FillOutputPortInformation(int port, vtkInformation* info) override;
  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestUpdateExtent(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  int NumberOfClusters = 1000;
  int MaximumNumberOfPasses = 200;
  double EnergyTolerance = 3e-4;
  double SiteTolerance = 0.02;
  double JunctionClusterFraction = 0.8;
  int Seed = 0;
  bool ConstrainBoundarySites = true;
  bool KeepAllComponents = false;
  long long BackgroundLabel = 0;
  bool UseIsoValue = false;
  double IsoValue = 0.5;
  std::string DensityArrayName;
  int NumberOfThreads = 0;
  bool CropToDomain = true;
  int LastNumberOfPasses = 0;
  double LastEnergy = 0.0;
  std::string LastLevelReport;

private:
  vtkDiscreteCVDClustering(const vtkDiscreteCVDClustering&) = delete;
  void operator=(const vtkDiscreteCVDClustering&) = delete;
};

#endif
