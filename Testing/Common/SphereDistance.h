// The distance between a tet mesh's domain boundary and an exact sphere: the accuracy measure of
// the synthetic sphere volumes (Filters/Core/Common/SyntheticVolumes), shared by the tests
// (TestDualTetrahedralizer, TestClusterToMesh) and the benchmark (Benchmarks/MeshMeasures.h).
// A test fixture, not part of voxeltet_core: the product never meets an exact sphere.
#pragma once

#include "Common/TetMesh.h"

#include <array>
#include <cstddef>
#include <vector>

namespace voxeltet
{
/// The faces that belong to one tet only (the domain boundary), oriented outward.
std::vector<std::array<int, 3>> DomainBoundaryFaces(const TetMesh& mesh);

struct SphereHausdorff
{
  double MeshToSphere = 0; // max over the boundary of the distance to the sphere (mm)
  double SphereToMesh = 0; // max over the sphere samples of the distance to the boundary (mm)
  double Hausdorff = 0;    // the larger one (mm)
  std::size_t SphereSamples = 0;
};

/// Mesh -> sphere is exact: over a triangle, |p - c| is largest at a vertex and smallest at
/// the point of the triangle closest to c. Sphere -> mesh samples the sphere (Fibonacci
/// points) and measures the distance to the boundary triangles with a CGAL AABB tree; the
/// sampling misses at most the samples' covering radius, about 0.6 x sampleSpacing.
SphereHausdorff HausdorffToSphere(const TetMesh& mesh,
  const Vec3& centre,
  double radius,
  double sampleSpacing);
} // namespace voxeltet
