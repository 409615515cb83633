// The benchmark's distance measures on shapes with an exact surface (issue 13): two-sided
// Hausdorff distance, area-weighted RMS and mean signed distance of the mesh boundary to the
// surface, and the volume error against the exact volume (not the voxels').
#pragma once

#include "Common/TetMesh.h"

#include <array>
#include <functional>
#include <string>
#include <vector>

namespace voxeltet
{
struct ExactShape
{
  std::string Name;
  /// Signed Euclidean distance to the surface, positive outside (world, mm).
  std::function<double(const Vec3&)> SignedDistance;
  /// Points on the surface, dense enough for the surface -> mesh distance.
  std::vector<Vec3> Samples;
  double Volume = 0; // mm^3
};

/// The synthetic volumes' shapes (SyntheticVolumes.h): the sphere of radius r, the torus of
/// radii (R, r) about z, the ellipsoid of semi-axes (a, b, c); samples about `spacing` apart.
ExactShape ExactSphere(double r, double spacing);
ExactShape ExactTorus(double R, double r, double spacing);
ExactShape ExactEllipsoid(const Vec3& axes, double spacing);
/// The synthetic "tail": the ball of radius 50 about (-40, 0, 0) and the rod of radius 5 on the
/// x axis from x = 0 to 95 with its half-ball end. The distance is the union's min of the two:
/// exact outside and on the surface, a bound inside within a rod radius of the rod's root.
ExactShape ExactTail(double spacing);
/// A closed triangulated surface (outward triangles): the distance to the triangles (an AABB
/// tree), signed by `inside` (true inside); the samples are the vertices and the edges cut
/// `spacing` apart; the volume by the divergence theorem.
ExactShape ExactTriangulated(const std::string& name,
  const std::vector<Vec3>& points,
  const std::vector<std::array<int, 3>>& triangles,
  const std::function<bool(const Vec3&)>& inside,
  double spacing);

struct SurfaceAccuracy
{
  double MeshToSurface = 0, SurfaceToMesh = 0, Hausdorff = 0; // mm
  double Rms = 0, MeanSigned = 0; // over the boundary area, mm (positive: outside)
  double VolumeErrorPercent = 0;  // 100 (V_mesh - V_exact) / V_exact
  /// Where the Hausdorff distance is attained: a point of the mesh boundary (WorstOnMesh) or a
  /// sample of the exact surface (then the mesh boundary is the farther one there).
  Vec3 Worst{ 0, 0, 0 };
  bool WorstOnMesh = true;
};

/// The boundary triangles are sampled about `spacing` apart (vertices included).
SurfaceAccuracy MeasureSurfaceAccuracy(const TetMesh& mesh,
  const ExactShape& shape,
  double spacing);
} // namespace voxeltet
