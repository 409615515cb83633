// The components of the domain that hold one label only (Documentation/Algorithm.md sections 2
// and 3): the thin-part rules (the medial axis's rod rule, the clustering's thickness cap) act
// there only; where labels meet, their small clusters scramble the dual's label vote.
#pragma once

#include "Common/LabelGrid.h"

#include <cstdint>
#include <vector>

namespace voxeltet
{
/// Per voxel: 1 when it is in the domain and its 6-connected component of domain voxels holds
/// one label only (no face between two labels), 0 elsewhere (the background, and every voxel of
/// a component with two or more labels). Deterministic: one serial flood per component.
std::vector<std::uint8_t> SingleLabelComponents(const LabelGrid& grid);
} // namespace voxeltet
