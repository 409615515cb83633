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
};

/// Reads .vti, .mha/.mhd, .nrrd/.nhdr, .nii/.nii.gz, .vtk (legacy image or grid), .vtu, a
/// DICOM file or a folder holding one DICOM series. False with a message when the path does
/// not exist, the format is unknown, or the reader fails or delivers no data.
bool ReadInput(const std::string& path, InputData& input, std::string& error);

} // namespace voxeltet
