// The synthetic label volumes of the tests, Data/ and the benchmark: one generator for all.
// Every volume is centred on the world origin; sizes in mm.
#pragma once

#include "Common/LabelGrid.h"

#include <cstdint>
#include <string>
#include <vector>

namespace voxeltet
{
/// Names accepted by MakeVolume:
///  sphere        ball of diameter 200 mm (label 1), n^3 voxels over a 220 mm cube
///  two-materials ball of radius 50 (label 1) inside a shell of outer radius 100 (label 2)
///  torus         major radius 60, minor radius 28 (label 1)
///  thin-plate    a plate 2 voxels thick (label 1), 150 x 150 mm
///  thin-plate-1  the same plate 1 voxel thick
///  border        a ball of radius 100 centred on the x = min face: the object touches the border
///  anisotropic   the sphere with spacing (s, s, 2.5 s): n x n x n/2.5 voxels
///  dumbbell      two balls of radius 50 at x = +-55 joined by a rod of radius 10 (label 1)
///  tail          a ball of radius 50 at x = -40 and a rod of radius 5 on the x axis from x = 0,
///                its end a half ball about x = 95: a protrusion whose tip, (100, 0, 0), is exact
///  blobs         random balls of labels 1..4 (use MakeRandomBlobs for the seed and label count)
std::vector<std::string> SyntheticVolumeNames();
/// Throws std::invalid_argument for an unknown name or n < 4.
LabelGrid MakeVolume(const std::string& name, int n);
/// Random union of balls with 1..numberOfLabels labels, deterministic for a seed.
LabelGrid MakeRandomBlobs(int n, int numberOfLabels, std::uint32_t seed);
/// The raw labels (background 0) of a LabelGrid, for writers.
std::vector<std::int32_t> RawLabels(const LabelGrid& grid);
} // namespace voxeltet
