/**
 * @class   vtkCVDDualTetrahedralizer
 * @brief   Turns a discrete CVD clustering into a valid multi-material tetrahedral mesh.
 *
 * The third stage of VoxelTet (Dardenne, Valette et al. 2009, section 4.2 and 4.2.1): the sites
 * of the clusters become the vertices of tetrahedra, the dual of the clustering. The tets are
 * those of the Delaunay triangulation of the sites (CGAL, exact predicates); each gets the
 * dominant label of the voxel centres it covers (the voxel at its centroid when it covers
 * none), background tets are dropped, and cells are relabelled where a material boundary would
 * be pinched, so that the boundary of every material is a closed 2-manifold and every site is
 * a vertex of a kept tet. The quadruples of clusters meeting at grid vertices (the discrete
 * dual) measure how far the result agrees with the clustering.
 *
 * Input port 0: the clustered image of vtkDiscreteCVDClustering (vtkImageData with the label
 * array, the per-voxel `ClusterId` array and the sites in its field data). Input port 1
 * (optional): the clustering's sites (vtkPolyData); when connected, the sites are read from it.
 *
 * Output: vtkUnstructuredGrid of VTK_TETRA cells, positively oriented, in world coordinates.
 * Cell data `MaterialId` (the original label of the tet's object). Point data `VertexClass`
 * (unsigned char: 0 interior, 1 interface, 2 junction curve, 3 junction point) and `ClusterId`
 * (int: the cluster the vertex is the site of; vertex i is cluster i unless `DroppedSites` >
 * 0). Field data (one tuple each): `DualAgreement` (fraction of tets whose 4 clusters meet at
 * a grid vertex), `DualCoverage` (fraction of such quadruples that are tets),
 * `MisplacedVoxelFraction` (domain voxels in no tet or a tet of another label, plus background
 * voxels in a tet, over the domain voxels), `FallbackRepairs` (pinched stars the local repair
 * could not fix at its cost; 0 expected), `DroppedSites` (sites the repair's last resort left
 * out; 0 expected) and the image-to-mesh agreement of MeasureLabelAgreement
 * (Core/Common/Misclassification.h): `Misclassification` (foreground voxel centres in a tet of
 * another label or in none, over the foreground), `BackgroundFraction` (background centres in
 * a tet, over the foreground), `MedianVolumeError` (median over the labels of |mesh volume /
 * voxel volume - 1|); per label of the image, in ascending order (one tuple each):
 * `LabelValue`, `LabelVoxelVolume`, `LabelMeshVolume`, `LabelVolumeError` (signed) and
 * `LabelVoxelsRight` (fraction of its voxel centres in its own tets). A label whose mesh
 * volume is more than 1.5 times its voxel volume or less than 1/1.5 of it, a label with sites
 * but no tet, and sites left out are named in a warning.
 *
 * Deterministic: the same input gives the same mesh whatever NumberOfThreads.
 *
 * @warning Sites are rounded to multiples of about 1e-6 voxel, and coincident sites are moved
 * apart by a tiny step (a warning says how many), so that each stays a distinct vertex. Fewer
 * than 4 sites, or coplanar sites, cannot make a tet: an error and an empty output. The
 * boundary enhancement of paper 4.2.3 (flips that reduce misplaced voxels) is left to
 * vtkTetFlipOptimizer.
 *
 * @sa vtkDiscreteCVDClustering vtkTetFlipOptimizer vtkVoxelMedialAxisDensity
 */
#ifndef vtkCVDDualTetrahedralizer_h
#define vtkCVDDualTetrahedralizer_h

#include "voxeltetFiltersModule.h" // for export macro
#include "vtkUnstructuredGridAlgorithm.h"

class VOXELTETFILTERS_EXPORT vtkCVDDualTetrahedralizer : public vtkUnstructuredGridAlgorithm
{
public:
  static vtkCVDDualTetrahedralizer* New();
  vtkTypeMacro(vtkCVDDualTetrahedralizer, vtkUnstructuredGridAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /**
   * Local repairs allowed at one vertex before the manifold repair settles its star once with
   * the relabelling that costs the fewest voxels (a fill with one of the star's materials, or
   * cells dropped to the background), counted in FallbackRepairs; when no such settlement is
   * left, a last resort that only drops cells to the background always terminates (sites left
   * without a tet are then left out). Default 16, range 1 to 1000.
   */
  vtkSetClampMacro(MaximumRepairVisits, int, 1, 1000);
  vtkGetMacro(MaximumRepairVisits, int);
  ///@}

  ///@{
  /**
   * Flat tets on the domain boundary whose minimal dihedral angle is below this (degrees), and
   * that cover no more voxels of their material than of the background, are dropped where the
   * material boundary stays a closed manifold. 0 keeps them. Default 10, range 0 to 60.
   */
  vtkSetClampMacro(BoundarySliverAngle, double, 0.0, 60.0);
  vtkGetMacro(BoundarySliverAngle, double);
  ///@}

  ///@{
  /**
   * Measure the agreement with the discrete dual (one pass over the grid vertices).
   * Default on.
   */
  vtkSetMacro(ComputeDualAgreement, bool);
  vtkGetMacro(ComputeDualAgreement, bool);
  vtkBooleanMacro(ComputeDualAgreement, bool);
  ///@}

  ///@{
  /**
   * CropToDomain: the stage works on the domain's bounding box only (time and memory scale with
   * the box, not with the image).
   * Only the domain's bounding box grown by 8 voxels (see CropMargin in Common/LabelGrid.h)
   * of the clustered image is converted and held in memory (the domain and every cluster are in
   * it). Default on.
   */
  vtkSetMacro(CropToDomain, bool);
  vtkGetMacro(CropToDomain, bool);
  vtkBooleanMacro(CropToDomain, bool);
  ///@}

  ///@{
  /**
   * Threads for the parallel parts; 0 (default) uses all cores. The result does not depend on
   * it. Range 0 to 1024.
   */
  vtkSetClampMacro(NumberOfThreads, int, 0, 1024);
  vtkGetMacro(NumberOfThreads, int);
  ///@}

  /// Figures of the last execution (also in the output's field data).
  vtkGetMacro(LastDualAgreement, double);
  vtkGetMacro(LastMisplacedVoxelFraction, double);
  vtkGetMacro(LastFallbackRepairs, int);

protected:
  vtkCVDDualTetrahedralizer();
  ~vtkCVDDualTetrahedralizer() override = default;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestUpdateExtent(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  int MaximumRepairVisits = 16;
  double BoundarySliverAngle = 10.0;
  bool ComputeDualAgreement = true;
  int NumberOfThreads = 0;
  bool CropToDomain = true;
  double LastDualAgreement = 0.0;
  double LastMisplacedVoxelFraction = 0.0;
  int LastFallbackRepairs = 0;

private:
  vtkCVDDualTetrahedralizer(const vtkCVDDualTetrahedralizer&) = delete;
  void operator=(const vtkCVDDualTetrahedralizer&) = delete;
};

#endif
