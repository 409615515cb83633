// voxeltet::Progress implemented on a vtkAlgorithm (progress bar, phase text and Abort), and the
// one mapping of a core's stop reason onto the pipeline.
#pragma once

#include "Common/Progress.h"

#include <vtkAlgorithm.h>
#include <vtkSetGet.h>

#include <string>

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

/// What RequestData returns after a core stopped: 0 for an error (reported through VTK's error
/// mechanism), 1 for an abort (the output stays empty), -1 to go on and write the result (a
/// message, e.g. a budget that ran out, becomes a warning).
inline int MapStopReason(vtkAlgorithm* algorithm, StopReason reason, const std::string& message)
{
  if (reason == StopReason::Error)
  {
    vtkErrorWithObjectMacro(algorithm, << message);
    return 0;
  }
  if (reason == StopReason::Aborted)
  {
    return 1;
  }
  if (!message.empty())
  {
    vtkWarningWithObjectMacro(algorithm, << message);
  }
  return -1;
}
} // namespace voxeltet
