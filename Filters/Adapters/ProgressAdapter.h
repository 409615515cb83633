// voxeltet::Progress implemented on a vtkAlgorithm: progress bar, phase text and Abort.
#pragma once

#include "Common/Progress.h"

#include <vtkAlgorithm.h>

namespace voxeltet
{
class ProgressAdapter : public Progress
{
public:
  explicit ProgressAdapter(vtkAlgorithm* algorithm)
    : Algorithm(algorithm)
  {
  }
  void Report(double fraction, const char* phase) override
  {
    this->Algorithm->SetProgressText(phase);
    this->Algorithm->UpdateProgress(fraction);
  }
  bool ShouldStop() override { return this->Algorithm->CheckAbort(); }

private:
  vtkAlgorithm* Algorithm;
};
} // namespace voxeltet
