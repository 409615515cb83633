// File formats of the voxeltet tool: the volume readers (VTK's). The writers: MeshOutput.h.
#pragma once

#include "Common/TetMesh.h"

#include <vtkSmartPointer.h>

#include <string>
#include <vector>

class vtkImageData;
class vtkUnstructuredGrid;

namespace voxeltet
{
/// What ReadInput found: a volume (Image) or an existing tet mesh (Mesh, from .vtu / .vtk).
struct InputData
{
  vtkSmartPointer<vtkImageData> Image;
  vtkSmartPointer<vtkUnstructuredGrid> Mesh;
  std::string Format; // "VTK XML image", "MetaImage", "NRRD", "NIfTI", "DICOM series", ...
  /// The world frame of the image's coordinates, kept as they are in the mesh: "RAS"
  /// (NIfTI), "LPS" (DICOM, MetaImage, NRRD left-posterior-superior), "" (not stated).
  std::string Frame;
};

/// Reads .vti, .mha/.mhd, .nrrd/.nhdr, .inr/.inr.gz (RawVolume.h), .nii/.nii.gz
/// (vtkNIfTILabelReader: sform/qform applied), .vtk (legacy image or grid), .vtu, a DICOM
/// file or a folder holding one DICOM series (DICOMSeries.h: patient geometry applied).
/// False with a one-line message when the path does not exist or is empty, the format is
/// unknown, the reader fails, or the image is not a meshable 3D volume (ValidateImage: 2D,
/// non-finite or non-positive spacing, non-finite origin, a direction that is not
/// orthonormal, arrays of the wrong length).
bool ReadInput(const std::string& path, InputData& input, std::string& error);

} // namespace voxeltet
