// ValidateInput (FlipOptimizerInput.h): the conformity checks of MeshValidity.h that the
// optimizer needs, and the sizes of the optional arrays.
#include "Flips/FlipOptimizerInput.h"

#include "Common/MeshValidity.h"

namespace voxeltet
{
bool ValidateInput(const TetMesh& mesh,
  const std::vector<std::uint8_t>* classes,
  FlipOptimizerResult& result)
{
  ValidityOptions options;
  options.CheckOverlap = false;
  options.CheckMaterialBoundaries = false;
  options.RequireAllVerticesUsed = false;
  const ValidityReport report = CheckTetMesh(mesh, options);
  std::string problem;
  if (!mesh.Material.empty() && mesh.Material.size() != mesh.Tets.size())
  {
    problem = "the material array does not match the number of tets";
  }
  else if (classes && classes->size() != mesh.Points.size())
  {
    problem = "the vertex class array does not match the number of points";
  }
  else if (report.BadIndices + report.OverSharedFaces + report.MisorientedFaces > 0)
  {
    problem = "the input is not a conforming tet mesh: " + report.Summary();
  }
  if (!problem.empty())
  {
    result.Reason = StopReason::Error;
    result.Message = problem;
    return false;
  }
  return true;
}
} // namespace voxeltet
