// How a clustering travels down the pipeline: the clustered image carries the per-voxel
// ClusterId and, in its field data, the sites; the sites are also a vtkPolyData for display.
#pragma once

#include "Clustering/DiscreteCVD.h"
#include "Common/LabelGrid.h"

#include <string>
#include <vector>

class vtkDataArray;
class vtkImageData;
class vtkPolyData;

namespace voxeltet
{
/// Adds ClusterId and VoxelClass (association of the labels) and the site field data to `image`
/// (a shallow copy of the input), and fills `sites` with one vertex per site. The result's
/// ClusterId and VoxelClass are handed to the arrays (left empty).
void WriteClustering(ClusteringResult& result,
  const LabelGrid& grid,
  int association,
  const std::string& labelArrayName,
  long long backgroundLabel,
  vtkImageData* image,
  vtkPolyData* sites);

/// Reads what WriteClustering wrote (the sites from `sites` if given, else from the image's field
/// data). Returns false with a readable message when the image is not a clustering output.
/// crop: grid and clusterId hold only the domain's bounding box (grid.Crop, LabelGrid.h).
/// consume: the image is released after this read: its ClusterId array may give its storage
/// away (emptied) instead of being copied.
bool ReadClustering(vtkImageData* clustered,
  vtkPolyData* sites,
  LabelGrid& grid,
  std::vector<std::int32_t>& clusterId,
  std::vector<ClusterSite>& siteList,
  std::string& error,
  bool crop = false,
  bool consume = false);
} // namespace voxeltet
