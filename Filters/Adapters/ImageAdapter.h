// The only place where vtkImageData becomes a voxeltet::LabelGrid (and a density array a
// std::vector<float>): one conversion per filter run.
#pragma once

#include "Common/LabelGrid.h"

#include <string>
#include <vector>

class vtkDataArray;
class vtkImageData;

namespace voxeltet
{
/// Geometry of the voxels that carry an array of the given association
/// (vtkDataObject::FIELD_ASSOCIATION_POINTS: one voxel per point; _CELLS: one per cell).
GridGeometry VoxelGeometry(vtkImageData* image, int association);

struct LabelConversion
{
  long long BackgroundLabel = 0;
  bool UseIsoValue = false; // a float image becomes binary: label 1 where value >= IsoValue
  double IsoValue = 0.0;
  /// Crop: the grid holds only the domain's bounding box grown by CropMargin voxels
  /// (LabelGrid.h; grid.Crop says where it sits in the image). Off: the whole image.
  bool Crop = false;
};

/// Converts the label array (already selected, of the given association) into a LabelGrid.
/// Returns false with a readable message on an unusable array.
bool ToLabelGrid(vtkImageData* image,
  vtkDataArray* labels,
  int association,
  const LabelConversion& conversion,
  LabelGrid& grid,
  std::string& error);

/// Copies a per-voxel density (any numeric type, 1 component, one value per voxel of the image)
/// for the voxels of `grid` (those of its crop when it is one), checking for NaN, infinity and
/// negative values. Returns false with a message otherwise.
bool ToDensity(vtkDataArray* density,
  const LabelGrid& grid,
  std::vector<float>& out,
  std::string& error);
/// ToDensity, or with `consume` (the pipeline releases the input after this run) and a float
/// array of vtkVoxelMedialAxisDensity referenced once (HeldVectors.h): the array's own storage,
/// cropped in place and checked; `taken` then says so and the array is left empty (no copy of a
/// full-image float array next to the stage's own).
bool TakeOrCopyDensity(vtkDataArray* density,
  const LabelGrid& grid,
  bool consume,
  std::vector<float>& out,
  bool& taken,
  std::string& error);

/// The values of an integer array (all components, tuple by tuple), exactly: read through the
/// array's own type, never through double (a label above 2^53 keeps every bit). Returns false
/// with a message for a floating-point array or an unsigned 64-bit value above 2^63 - 1 (labels
/// are signed 64-bit inside).
bool ReadIntegers(vtkDataArray* array, std::vector<long long>& values, std::string& error);

/// Finds an array by name among point data, then cell data; sets association. Null if absent.
vtkDataArray* FindVoxelArray(vtkImageData* image, const char* name, int& association);
} // namespace voxeltet

namespace voxeltet
{
/// The label array when the user selected none: the point scalars, else the cell scalars, else
/// the first integer point array. Null if there is none.
vtkDataArray* DefaultLabelArray(vtkImageData* image, int& association);
} // namespace voxeltet
