// The one way the cores run in parallel (OpenMP underneath): the thread-count rule, a stop flag
// the workers share, fixed-chunk loops whose results do not depend on the thread count, and
// progress sub-ranges. Documentation/Algorithm.md, "Threads and determinism".
#pragma once

#include "Common/Progress.h"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <vector>

namespace voxeltet
{
/// The thread count a stage runs with: a positive request as given (at most 1024); 0 or less
/// means all cores (OpenMP's default team size, so OMP_NUM_THREADS is honoured).
inline int ResolveThreads(int requested)
{
  return std::clamp(requested > 0 ? requested : omp_get_max_threads(), 1, 1024);
}

/// A stop request shared by the workers of a stage, VTK's CheckAbort pattern: only the thread
/// that called the stage (OpenMP's thread 0) asks the Progress, which is not thread-safe; every
/// worker reads the flag. Poll() is cheap enough to call once per chunk of work.
class StopFlag
{
public:
  explicit StopFlag(Progress* progress = nullptr)
    : Source(progress)
  {
  }
  StopFlag(const StopFlag&) = delete;
  StopFlag& operator=(const StopFlag&) = delete;

  /// From any thread: true once a stop was requested. On the calling thread it also asks the
  /// Progress.
  bool Poll()
  {
    if (this->Flag.load(std::memory_order_relaxed))
    {
      return true;
    }
    if (this->Source && omp_get_thread_num() == 0 && this->Source->ShouldStop())
    {
      this->Request();
      return true;
    }
    return false;
  }
  /// True once a stop was requested (does not ask the Progress).
  bool Requested() const { return this->Flag.load(std::memory_order_relaxed); }
  void Request() { this->Flag.store(true, std::memory_order_relaxed); }

private:
  Progress* Source;
  std::atomic<bool> Flag{ false };
};

/// body(lo, hi, thread) over [begin, end) cut into chunks of `grain` items. The chunk bounds
/// depend on begin, end and grain only, never on the thread count, so per-chunk results merged
/// in chunk order are deterministic. Chunks are handed out dynamically; before each one the
/// worker polls `stop` (may be null) and skips the rest once it is set. Returns false when
/// stopped (then some chunks did not run).
template<class Body>
bool ParallelFor(std::int64_t begin,
  std::int64_t end,
  std::int64_t grain,
  int threads,
  StopFlag* stop,
  Body&& body)
{
  grain = std::max<std::int64_t>(grain, 1);
  const std::int64_t chunks = end > begin ? (end - begin + grain - 1) / grain : 0;
#pragma omp parallel for schedule(dynamic, 1) num_threads(std::max(threads, 1))
  for (std::int64_t c = 0; c < chunks; ++c)
  {
    if (stop && stop->Poll())
    {
      continue;
    }
    const std::int64_t lo = begin + c * grain;
    body(lo, std::min(end, lo + grain), omp_get_thread_num());
  }
  return !(stop && stop->Requested());
}

/// A reduction over fixed chunks: partial = body(lo, hi) per chunk, then combined in chunk
/// order, so a floating-point sum is the same whatever the thread count. `identity` is returned
/// for an empty range; when stopped, the chunks that ran are combined (check stop->Requested()).
template<class T, class Body, class Combine>
T ParallelReduce(std::int64_t begin,
  std::int64_t end,
  std::int64_t grain,
  int threads,
  StopFlag* stop,
  T identity,
  Body&& body,
  Combine&& combine)
{
  grain = std::max<std::int64_t>(grain, 1);
  const std::int64_t chunks = end > begin ? (end - begin + grain - 1) / grain : 0;
  std::vector<T> partial(static_cast<std::size_t>(chunks), identity);
  ParallelFor(0,
    chunks,
    1,
    threads,
    stop,
    [&](std::int64_t c, std::int64_t, int)
    {
      const std::int64_t lo = begin + c * grain;
      partial[static_cast<std::size_t>(c)] = body(lo, std::min(end, lo + grain));
    });
  T total = identity;
  for (const T& value : partial)
  {
    total = combine(total, value);
  }
  return total;
}

/// The progress of one phase of a stage: Report(f) with f in [0,1] of the phase goes to the
/// stage's Progress as Lo + f (Hi - Lo). Sub() nests phases, so no stage does the arithmetic by
/// hand. Call from the thread that called the stage.
class ProgressRange
{
public:
  explicit ProgressRange(Progress* progress, double lo = 0.0, double hi = 1.0)
    : Target(progress)
    , Lo(lo)
    , Hi(hi)
  {
  }
  void Report(double fraction, const char* phase) const
  {
    if (this->Target)
    {
      this->Target->Report(
        this->Lo + std::clamp(fraction, 0.0, 1.0) * (this->Hi - this->Lo), phase);
    }
  }
  /// The part [a, b] (fractions of this range) of this range.
  ProgressRange Sub(double a, double b) const
  {
    const double w = this->Hi - this->Lo;
    return ProgressRange(this->Target, this->Lo + a * w, this->Lo + b * w);
  }
  bool ShouldStop() const { return this->Target && this->Target->ShouldStop(); }
  Progress* Get() const { return this->Target; }

private:
  Progress* Target;
  double Lo;
  double Hi;
};
} // namespace voxeltet
