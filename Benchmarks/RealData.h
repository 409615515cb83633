// The real-data cases of voxeltet-benchmark (issues 12 and 14): the images (the mricron-data
// atlases, the CT-like volume of CTLikeVolume.h, CGAL's demo liver), their preparation as the
// one .vti every mesher reads, the measures only these cases take (image agreement through
// Filters/Core/Common/Misclassification.h, the dihedral-angle histogram) and their tables.
#pragma once

#include "MeshMeasures.h"

#include "Common/LabelGrid.h"
#include "Common/Misclassification.h"
#include "Common/TetMesh.h"

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace voxeltet
{
/// The real images by name: aal, harvardoxford, jhu-1mm, jhu-2mm (mricron-data), liver
/// (libcgal-demo), ct-like (generated, seed 1); and mricron-data's other label maps, never tuned
/// on: brodmann (42 labels, 1 mm), aicha (AICHAmc, 193 labels, 2 mm), jhu189 (190 labels),
/// natbrainlab (33 tracts), inia19 (inia19-NeuroMaps, a macaque atlas of 725 labels, 0.5 mm).
const std::vector<std::string>& RealImageNames();

/// Writes the image `name` as <outDir>/<name>.vti (once: an existing file is reused) with the
/// labels as its point scalars, in an axis-aligned frame (origin and spacing of the file, its
/// direction dropped), so that every mesher and the measures see the same voxels. Files are read
/// with the CLI's readers (Tools/VolumeIO.h). False with a message when the file is missing.
bool PrepareRealImage(const std::string& name,
  const std::string& outDir,
  std::string& vtiPath,
  std::string& error);

/// One stage-time line of the CLI's report, "name: seconds s", optionally followed by
/// " (cpu seconds s), peak memory M MiB": true with the stage and its wall seconds; peakMiB
/// (optional) gets M, the process's peak resident memory at the stage's end, or -1 without it.
bool ParseStageTime(const std::string& line,
  std::string& stage,
  double& seconds,
  double* peakMiB = nullptr);

/// Dihedral angles of every tet (six each) in 10-degree bins 0-10, ..., 170-180.
std::vector<std::size_t> DihedralHistogram(const TetMesh& mesh);

/// One mesher's run of one real-data case, for the tables.
struct RealDataRow
{
  std::string Case, Mesher;
  long Target = 0;
  bool Available = false;
  std::string Note;
  std::vector<double> Times; // meshing seconds of each alternating run
  std::vector<long> PeakKiB; // peak memory of each run
  double Time = 0;           // median of Times
  long Peak = 0;             // median of PeakKiB
  // The CLI's process peak (MiB) at the end of each stage, of the last run (the stage that
  // raised it holds it; a stage that did not stayed below it).
  std::vector<std::pair<std::string, double>> StagePeaks;
  std::size_t ImageVoxels = 0;
  std::string ImageText; // dims and spacing
  MeshMeasurements Measures;
  MeshLabelAgreement Agreement;
  std::vector<std::size_t> Histogram;
};

/// The markdown of the real-data rows: the main table, the ratios peer / VoxelTet and the
/// dihedral histograms (text, one block per case).
std::string RealDataTables(const std::vector<RealDataRow>& rows);
} // namespace voxeltet
