// The one validity checker every mesh of the project goes through (tests, CLI, benchmark):
// orientation with exact predicates, conforming faces, no overlap, closed material boundaries.
#pragma once

#include "Common/TetMesh.h"

#include <string>
#include <vector>

namespace voxeltet
{
struct ValidityOptions
{
  bool RequireAllVerticesUsed = true;
  /// Look for tets whose centroid lies strictly inside another tet (bucket grid, exact tests).
  bool CheckOverlap = true;
  /// Check each material's boundary surface is a closed 2-manifold (edges and vertices).
  bool CheckMaterialBoundaries = true;
  /// Materials whose boundary need not be a manifold (e.g. thin parts at this resolution).
  std::vector<int> ExemptMaterials;
  std::size_t MaximumMessages = 8;
};

struct ValidityReport
{
  std::size_t BadIndices = 0;       // vertex index out of range or repeated in a tet
  std::size_t NonPositiveTets = 0;  // exact orientation not POSITIVE (inverted or flat)
  std::size_t OverSharedFaces = 0;  // a triangle shared by more than two tets
  std::size_t MisorientedFaces = 0; // a shared triangle seen with the same orientation twice
  std::size_t OverlappingTets = 0;  // a tet's centroid strictly inside another tet
  std::size_t UnusedVertices = 0;
  std::size_t NonManifoldEdges = 0;    // material-boundary edges not on exactly two faces
  std::size_t NonManifoldVertices = 0; // material-boundary vertices whose faces form >1 fan
  std::size_t BoundaryFaces = 0;       // faces on the domain boundary
  std::size_t InterfaceFaces = 0;      // faces between two materials
  std::vector<std::string> Messages;   // the first few violations, readable

  bool Valid() const
  {
    return BadIndices + NonPositiveTets + OverSharedFaces + MisorientedFaces + OverlappingTets +
             UnusedVertices + NonManifoldEdges + NonManifoldVertices ==
           0;
  }
  std::string Summary() const;
};

ValidityReport CheckTetMesh(const TetMesh& mesh, const ValidityOptions& options = {});

/// Exact orientation of four points (CGAL Epick): +1 positive, 0 coplanar, -1 negative.
int ExactOrientation(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);
} // namespace voxeltet
