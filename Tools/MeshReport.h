// The quality summary the voxeltet tool prints after meshing (paper Table 1 and 3 figures).
#pragma once

#include "Common/LabelGrid.h"
#include "Common/MeshValidity.h"
#include "Common/Misclassification.h"
#include "Common/TetMesh.h"
#include "Common/TetQuality.h"

#include <ostream>
#include <vector>

namespace voxeltet
{
struct MaterialStats
{
  long long Label = 0;
  std::size_t NumberOfTets = 0;
  double Volume = 0; // sum of the tets' volumes, in the input's units cubed
};

/// Per material index: tet count and volume.
std::vector<MaterialStats> SummarizeMaterials(const TetMesh& mesh,
  const std::vector<long long>& labelValues);

/// Prints vertex and tet counts, Q1..Q4 (min / mean / first percentile / max), the tets below
/// 6, 12 and 18 degrees, the per-material table and the validity verdict.
void PrintMeshReport(std::ostream& out,
  const TetMesh& mesh,
  const std::vector<long long>& labelValues,
  const QualitySummary& quality,
  const ValidityReport& validity);

/// Prints the image-to-mesh agreement (MeasureLabelAgreement): the misclassified and uncovered
/// voxel fractions, the background voxels in tets, the
/// median per-label volume error, the labels off by more than 10 % (the five largest by
/// voxels) and every label of the image that has no tet.
void PrintLabelAgreement(std::ostream& out,
  const MeshLabelAgreement& agreement,
  const std::vector<long long>& gridLabels);
} // namespace voxeltet
