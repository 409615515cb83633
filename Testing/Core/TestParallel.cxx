// Common/Parallel.h: the thread rule, fixed chunks (results independent of the thread count),
// the stop flag seen by every worker, progress sub-ranges.
#include "Common/Parallel.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>
#include <vector>

using namespace voxeltet;

namespace
{
class CountingProgress : public Progress
{
public:
  void Report(double fraction, const char*) override { this->Fractions.push_back(fraction); }
  bool ShouldStop() override { return ++this->Asked >= this->StopAfter; }
  std::vector<double> Fractions;
  int Asked = 0;
  int StopAfter = 1 << 30;
};

double SumOfInverseSquares(int threads)
{
  return ParallelReduce<double>(
    1,
    2000001,
    4096,
    threads,
    nullptr,
    0.0,
    [](std::int64_t lo, std::int64_t hi)
    {
      double s = 0;
      for (std::int64_t i = lo; i < hi; ++i)
      {
        s += 1.0 / (double(i) * double(i));
      }
      return s;
    },
    [](double a, double b) { return a + b; });
}
} // namespace

TEST(Parallel, ResolveThreads)
{
  EXPECT_EQ(ResolveThreads(3), 3);
  EXPECT_EQ(ResolveThreads(5000), 1024);
  EXPECT_GE(ResolveThreads(0), 1);
  EXPECT_EQ(ResolveThreads(-2), ResolveThreads(0));
}

TEST(Parallel, ForVisitsEveryItemOnce)
{
  std::vector<int> seen(10007, 0);
  EXPECT_TRUE(ParallelFor(0,
    10007,
    100,
    4,
    nullptr,
    [&](std::int64_t lo, std::int64_t hi, int thread)
    {
      EXPECT_GE(thread, 0);
      EXPECT_LT(thread, 4);
      for (std::int64_t i = lo; i < hi; ++i)
      {
        ++seen[i];
      }
    }));
  for (int s : seen)
  {
    ASSERT_EQ(s, 1);
  }
  EXPECT_TRUE(ParallelFor(5, 5, 10, 2, nullptr, [&](std::int64_t, std::int64_t, int) { FAIL(); }));
}

TEST(Parallel, ReduceIsBitIdenticalForAnyThreadCount)
{
  const double one = SumOfInverseSquares(1);
  EXPECT_NEAR(one, M_PI * M_PI / 6, 1e-6);
  EXPECT_EQ(one, SumOfInverseSquares(2));
  EXPECT_EQ(one, SumOfInverseSquares(3));
  EXPECT_EQ(one, SumOfInverseSquares(8));
}

TEST(Parallel, StopReachesEveryWorker)
{
  CountingProgress progress;
  progress.StopAfter = 3; // the third poll of the calling thread asks to stop
  StopFlag stop(&progress);
  std::vector<int> ran(1000, 0);
  const bool finished = ParallelFor(0,
    1000,
    1,
    2,
    &stop,
    [&](std::int64_t lo, std::int64_t, int)
    {
      ran[lo] = 1; // real work per chunk, so that the calling thread takes chunks too
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    });
  EXPECT_FALSE(finished);
  EXPECT_TRUE(stop.Requested());
  int count = 0;
  for (int r : ran)
  {
    count += r;
  }
  EXPECT_LT(count, 1000); // the rest was skipped
  EXPECT_GE(progress.Asked, 3);
}

TEST(Parallel, ProgressRangesNest)
{
  CountingProgress progress;
  const ProgressRange stage(&progress, 0.2, 0.6);
  stage.Report(0.5, "half");
  stage.Sub(0.5, 1.0).Report(0.5, "three quarters");
  stage.Report(2.0, "clamped");
  ASSERT_EQ(progress.Fractions.size(), 3u);
  EXPECT_DOUBLE_EQ(progress.Fractions[0], 0.4);
  EXPECT_DOUBLE_EQ(progress.Fractions[1], 0.5);
  EXPECT_DOUBLE_EQ(progress.Fractions[2], 0.6);
  ProgressRange(nullptr).Report(0.5, "no target"); // must not crash
}
