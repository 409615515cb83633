// voxeltet::TetMesh <-> vtkUnstructuredGrid of VTK_TETRA cells with a MaterialId cell array.
#pragma once

#include "Common/Misclassification.h"
#include "Common/TetMesh.h"

#include <string>
#include <vector>

class vtkFieldData;
class vtkUnstructuredGrid;

namespace voxeltet
{
/// Writes the points, tets, MaterialId (original labels from labelValues, or the material
/// index if labelValues is empty) and TetQuality (Q1..Q4 of every tet, so that a user sees in
/// ParaView where the bad tets are). Replaces the grid's content.
void ToUnstructuredGrid(const TetMesh& mesh,
  const std::vector<long long>& labelValues,
  vtkUnstructuredGrid* grid);

/// Reads a tetrahedral grid: every cell must be a VTK_TETRA; MaterialId (any integer array)
/// becomes compact material indices, their original values in labelValues. Tets with a
/// negative volume are reoriented. Returns false with a message otherwise.
bool FromUnstructuredGrid(vtkUnstructuredGrid* grid,
  TetMesh& mesh,
  std::vector<long long>& labelValues,
  std::string& error);

/// The image agreement as field data (replacing arrays of the same names): Misclassification,
/// BackgroundFraction, MedianVolumeError (one value each), ForegroundVoxels, UncoveredVoxels
/// (64-bit integers) and one tuple per label of the grid: LabelValue, LabelVoxels (64-bit
/// integers), LabelVoxelVolume, LabelMeshVolume, LabelVolumeError, LabelVoxelsRight (the share
/// of the label's voxel centres in a tet of the label).
void WriteLabelAgreement(const MeshLabelAgreement& agreement,
  const std::vector<long long>& gridLabels,
  vtkFieldData* field);

/// Reads back what WriteLabelAgreement wrote (the stage that made the mesh measured it): false
/// when the field data lacks some of it. VoxelsRight is rounded from the share; the counts of
/// MeasureLabelAgreement that are not written (CoveredVoxels, MisclassifiedVoxels,
/// BackgroundVoxelsInTets, MultiplyCoveredVoxels) are left 0.
bool ReadLabelAgreement(vtkFieldData* field,
  MeshLabelAgreement& agreement,
  std::vector<long long>& gridLabels);

/// Removes what WriteLabelAgreement writes (a stage that changes the mesh without the image).
void RemoveLabelAgreement(vtkFieldData* field);
} // namespace voxeltet
