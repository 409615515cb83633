// What the benchmark programs share: the input volume (a synthetic volume by name, or a .vti),
// the mesh files (.vtu through Adapters/MeshAdapter), peak memory, and the "RESULT key value"
// lines a program prints for the driver (RunBenchmark.cxx) to parse.
#pragma once

#include "Common/LabelGrid.h"
#include "Common/ProcessMemory.h"
#include "Common/TetMesh.h"

#include <string>
#include <vector>

class vtkImageData;

namespace voxeltet
{
/// A synthetic volume (SyntheticVolumes.h) when `name` is one, else a .vti file read by VTK
/// (its default label array, background 0). False with a message otherwise.
bool LoadVolume(const std::string& name, int size, LabelGrid& grid, std::string& error);
/// The start of a peer or runner program: 2 with "usage: program usage" when its command line
/// did not parse, 3 with "program: reason" when the volume cannot be loaded, else 0 with the grid.
int StartProgram(const char* program,
  bool parsed,
  const char* usage,
  const std::string& volume,
  int size,
  LabelGrid& grid);
/// The labels of a grid as a vtkImageData point array "Labels" (background 0), for VTK filters
/// and the .vti writer; the direction is ignored (the synthetic volumes are axis-aligned).
void ToLabelImage(const LabelGrid& grid, vtkImageData* image);

bool WriteTetMesh(const std::string& path,
  const TetMesh& mesh,
  const std::vector<long long>& labelValues,
  std::string& error);
bool ReadTetMesh(const std::string& path,
  TetMesh& mesh,
  std::vector<long long>& labelValues,
  std::string& error);
/// Maps the mesh's materials (compact indices into meshLabels) onto the grid's compact indices,
/// so that measures compare a material with its voxels; labels the grid lacks become -1.
void MatchMaterials(TetMesh& mesh, const std::vector<long long>& meshLabels, const LabelGrid& grid);

/// Prints "RESULT key value" on stdout (flushed), the driver's protocol.
void PrintResult(const std::string& key, const std::string& value);
void PrintResult(const std::string& key, double value);

/// Prints the mesh's quality summary (SummarizeQuality) and validity (CheckTetMesh) as
/// RESULT lines, after the timed part: q1_min, q1_mean, q1_p1, q4_min, q4_mean, below6/12/18,
/// valid (and the checker's summary when invalid).
void PrintMeshSummary(const TetMesh& mesh);

/// Wall-clock seconds since an arbitrary origin (steady clock).
double Now();
} // namespace voxeltet
