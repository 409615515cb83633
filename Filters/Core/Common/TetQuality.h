// The paper's quality measures Q1..Q4 (Documentation/Algorithm.md section 1), computed from face
// normals. vtkMeshQuality's tet MinAngle is not the minimal dihedral angle: do not substitute it.
#pragma once

#include "Common/TetMesh.h"

#include <vector>

namespace voxeltet
{
struct TetQualities
{
  double MinDihedral = 0; // Q1, degrees; 70.53 for a regular tet
  double MaxDihedral = 0; // Q2, degrees; 70.53 for a regular tet
  double RadiusRatio = 0; // Q3 = 3 r_in / R_circ, 1 for a regular tet
  double MeanRatio = 0;   // Q4 = 12 (3V)^(2/3) / sum of squared edges, 1 for a regular tet
};

enum class QualityMeasure
{
  MinDihedral = 0,
  RadiusRatio = 1,
  MeanRatio = 2
};

/// Signed volume: positive when (a,b,c,d) is positively oriented.
double SignedVolume(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);
/// All four measures. A tet of volume <= 0 gets Q1 = 0, Q2 = 180, Q3 = Q4 = 0 (worst).
TetQualities ComputeQualities(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);
/// One measure, larger is better (degrees for MinDihedral).
double ComputeQuality(QualityMeasure m, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

struct MeasureStats
{
  // P1 bounds the worst 1 % of the tets: the 1st percentile (the 99th for Q2: larger is worse)
  double Min = 0, Mean = 0, P1 = 0, Max = 0;
};

/// The summary the paper's tables report (Table 1 and 3).
struct QualitySummary
{
  std::size_t NumberOfTets = 0;
  MeasureStats Q1, Q2, Q3, Q4;
  std::size_t Below6 = 0, Below12 = 0, Below18 = 0; // tets with Q1 below 6/12/18 degrees
};

QualitySummary SummarizeQuality(const TetMesh& mesh);
} // namespace voxeltet
