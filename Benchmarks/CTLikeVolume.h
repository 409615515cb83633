// The CT-like label volume of the real-data benchmark (issue 14): what a segmented abdominal CT
// looks like to a mesher, generated so that anyone can rebuild it. A large, mostly background,
// anisotropic image (400 x 400 x 160 voxels of 0.7 x 0.7 x 2 mm) holding
//   1 the body: a slowly varying elliptic cylinder (about 21 % of the image);
//   2 an organ: a lobed ellipsoid inside the body;
//   3 vessels: tubes of radius 0.7-1.05 mm (2-3 voxels wide in-plane, about 1 voxel across in
//     z when they run in-plane): six trunks along z and branches into the organ;
//   4 a wall 2 voxels thin (radially, in-plane) about 6 voxels under the body's surface, open
//     at the back and over 120 of the 144 body slices: a sheet with free edges.
// Deterministic: the shapes come from std::mt19937 (whose output the standard fixes) through
// plain arithmetic, so one seed gives the same labels on every platform.
#pragma once

#include "Common/LabelGrid.h"

#include <cstdint>

namespace voxeltet
{
/// The labels above (background 0), origin 0, identity direction.
LabelGrid MakeCTLikeVolume(std::uint32_t seed);
} // namespace voxeltet
