// Closed-surface shapes for the sub-voxel surface benchmark (issue 13): stand-ins for the
// issue's "armadillo-like" and "bunny-like" meshes, which Debian does not ship under a licence we
// may bundle. Each shape is a smooth union (polynomial smooth minimum) of ellipsoids, capsules
// and spheres: lumps, thin ears, limbs and a tail. The reference surface is the field's zero set
// triangulated by flying edges on a grid twice as fine as the voxels (its nodes include the voxel
// centres, so the voxelisation and the reference agree on every centre's side); the distances are
// to that triangulation, signed by the field.
#pragma once

#include "SurfaceAccuracy.h"

#include "Common/LabelGrid.h"

#include <string>

namespace voxeltet
{
struct ClosedSurfaceCase
{
  LabelGrid Grid;   // label 1 inside, 0 outside, `voxel` mm voxels, background margin
  ExactShape Exact; // the fine triangulation of the zero set
};

/// "armadillo" or "bunny", scaled so that the longest bounding-box side is `length` voxels;
/// `sampling` is the reference samples' spacing (mm); the reference triangulation is written to
/// `surfaceFile` (.vtp) unless it is empty. An empty Grid for another name.
ClosedSurfaceCase MakeClosedSurface(const std::string& name,
  int length,
  double sampling,
  const std::string& surfaceFile);
} // namespace voxeltet
