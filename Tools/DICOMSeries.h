// A DICOM series (a folder of single-frame slices, or one file) read by the voxeltet tool
// itself, because vtkDICOMImageReader drops the patient geometry (origin 0, no orientation,
// the rows and the slice order reversed, PixelSpacing's row/column values swapped) and reads
// truncated slices and missing slices without a word. Here: uncompressed transfer syntaxes
// (implicit and explicit VR little endian), one series, one sample per pixel; the slices are
// sorted along the normal of ImageOrientationPatient, their spacing must be uniform (a gap is
// an error), every slice's pixel data must be complete, and the image gets the patient
// geometry: origin = ImagePositionPatient of the first slice, direction = (row direction,
// column direction, normal), spacing = (column spacing, row spacing, slice step), in LPS.
// The stored values are rescaled by RescaleSlope/RescaleIntercept when those are not 1/0.
#pragma once

#include <vtkSmartPointer.h>

#include <string>

class vtkImageData;

namespace voxeltet
{
/// path: a folder (every file with the DICM signature in it) or one DICOM file. False with
/// a one-line message when no slice can be read, or the slices do not make one volume.
bool ReadDICOMSeries(const std::string& path,
  vtkSmartPointer<vtkImageData>& image,
  std::string& error);
} // namespace voxeltet
