/**
 * @class   vtkNIfTILabelReader
 * @brief   reads a NIfTI-1/-2 volume (.nii, .nii.gz) placed in its scanner coordinates
 *
 * The one place of VoxelTet that turns a NIfTI file into a vtkImageData with the origin,
 * spacing and direction matrix of its world transform, so that the voxeltet tool and the
 * ParaView plugin place a mesh where the image is. The voxels are read by VTK's
 * vtkNIFTIImageReader; the geometry comes from the header:
 *
 * - sform_code > 0: the sform (srow_x/y/z), as NIfTI recommends for a label map in a
 *   template space; its columns give the direction and the spacing (their lengths);
 * - else qform_code > 0: the qform (quaternion, qoffset, pixdim);
 * - else: pixdim as the spacing, origin 0, no rotation (NIfTI's "method 1").
 *
 * The world coordinates are NIfTI's: RAS+ (x to the right, y anterior, z superior of the
 * subject), in the file's units (usually mm). A point of voxel index (i, j, k) of the file
 * lies at sform * (i, j, k, 1); when the file's axes are left-handed (qfac = -1)
 * vtkNIFTIImageReader stores the slices in reverse order, and the direction matrix accounts
 * for it, so the world position of every voxel is the header's. A transform with shear (the
 * sform's columns not orthogonal) is refused with an error unless the qform can be used
 * instead (then with a warning): the meshing filters need an orthonormal direction.
 *
 * The voxel values are rescaled by scl_slope / scl_inter when scl_slope is not 0 and they are
 * not 1 / 0 (the output is then float, or double for a double image), as the NIfTI standard
 * defines the values; a label map normally has no scaling and keeps its integer type.
 *
 * RequestData fails (vtkErrorMacro, empty output) on a file that is missing, not NIfTI,
 * truncated, of non-positive or non-finite spacing, or with a non-finite transform.
 */
#ifndef vtkNIfTILabelReader_h
#define vtkNIfTILabelReader_h

#include "voxeltetFiltersModule.h" // for export macro
#include "vtkImageAlgorithm.h"

#include <string>

class VOXELTETFILTERS_EXPORT vtkNIfTILabelReader : public vtkImageAlgorithm
{
public:
  static vtkNIfTILabelReader* New();
  vtkTypeMacro(vtkNIfTILabelReader, vtkImageAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /**
   * The .nii or .nii.gz file (a .hdr/.img pair also works).
   */
  vtkSetStringMacro(FileName);
  vtkGetStringMacro(FileName);
  ///@}

  /**
   * 1 if the file looks like a NIfTI file vtkNIFTIImageReader can read, else 0.
   */
  int CanReadFile(const char* fileName);

  /**
   * Which header transform placed the last image read: "sform", "qform" or "pixdim" (none),
   * or "" before a successful update.
   */
  const char* GetLastTransform() const { return this->LastTransform.c_str(); }

protected:
  vtkNIfTILabelReader();
  ~vtkNIfTILabelReader() override;

  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

private:
  vtkNIfTILabelReader(const vtkNIfTILabelReader&) = delete;
  void operator=(const vtkNIfTILabelReader&) = delete;

  /// Reads the header and computes Spacing, Origin, Direction; false with Error set.
  bool ReadGeometry();

  char* FileName = nullptr;
  std::string LastTransform;
  std::string Error;
  double Spacing[3] = { 1, 1, 1 };
  double Origin[3] = { 0, 0, 0 };
  double Direction[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
  int Extent[6] = { 0, -1, 0, -1, 0, -1 };
  int ScalarType = 0;
  double Slope = 1, Intercept = 0;
  int NumberOfComponents = 1;
};

#endif
