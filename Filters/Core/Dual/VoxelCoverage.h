// Step 2 of the dual tetrahedralisation: which voxel centres each Delaunay cell covers, and of
// which labels (the label vote of Documentation/Algorithm.md section 4 and paper 4.2.3).
#pragma once

#include "Common/LabelGrid.h"
#include "Common/Parallel.h"
#include "Dual/CellComplex.h"

namespace voxeltet
{
namespace dual
{
/// Rasterises every finite cell over the voxel centres (Common/Misclassification TetRasterizer,
/// scan lines along i). A centre on a face
/// shared by two cells is counted in exactly one of them: both cells evaluate the face's plane
/// bit-identically and break ties by a fixed symbolic perturbation. In parallel over chunks of
/// cells (threads: as ResolveThreads), deterministic. stop (optional): polled before each
/// chunk; once set the coverage is incomplete.
CellCoverage CoverVoxels(const CellComplex& complex,
  const LabelGrid& grid,
  int numberOfThreads,
  StopFlag* stop = nullptr);

/// The dominant label of a cell: most covered centres, ties to the centroid's voxel label, then
/// to the smaller index; the centroid's voxel label when the cell covers no centre.
std::int32_t DominantLabel(const CellCoverage& coverage, int cell);
} // namespace dual
} // namespace voxeltet
