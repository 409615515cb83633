// The input check of FlipOptimizer::Run (FlipOptimizer.h).
#pragma once

#include "Flips/FlipOptimizer.h"

namespace voxeltet
{
/// Whether the mesh is conforming (indices, shared and oriented faces) and the material and
/// class arrays match it; else result holds StopReason::Error and the problem.
bool ValidateInput(const TetMesh& mesh,
  const std::vector<std::uint8_t>* classes,
  FlipOptimizerResult& result);
} // namespace voxeltet
