// Progress and abort as an interface: the cores report through it, the VTK adapters
// implement it with UpdateProgress / SetProgressText / CheckAbort.
#pragma once

namespace voxeltet
{
class Progress
{
public:
  virtual ~Progress() = default;
  /// Fraction in [0,1] of the whole stage, with the name of the current phase.
  /// Call it from the thread that called Run, at most ~100 times a stage.
  virtual void Report(double fraction, const char* phase) {}
  /// True when the user asked to stop; the core then returns StopReason::Aborted.
  virtual bool ShouldStop() { return false; }
};

/// Why a stage stopped (every core Result carries one).
enum class StopReason
{
  Converged,     // no move / flip improves any more
  PassLimit,     // the pass or iteration budget ran out
  TargetReached, // the requested quality or size was reached
  Aborted,       // Progress::ShouldStop() said so
  Error          // bad input: the Result's Message says what
};

inline const char* ToString(StopReason r)
{
  switch (r)
  {
    case StopReason::Converged:
      return "converged";
    case StopReason::PassLimit:
      return "pass limit";
    case StopReason::TargetReached:
      return "target reached";
    case StopReason::Aborted:
      return "aborted";
    case StopReason::Error:
      return "error";
  }
  return "unknown";
}
} // namespace voxeltet
