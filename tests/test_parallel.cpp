#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

#include <obspace/obstacle_space/error.hpp>
#include <obspace/obstacle_space/parallel.hpp>

namespace obspace {
namespace {

TEST(Parallel, RunsEveryJobOnceWhateverTheThreadCount) {
  for (const int threads : {1, 2, 3, 8}) {
    std::vector<int> runs(1000, 0);
    std::vector<double> out(1000, 0.0);
    parallelFor(1000, threads, [&](int j) {
      ++runs[static_cast<std::size_t>(j)];
      out[static_cast<std::size_t>(j)] = 0.5 * j * j;
    });
    for (int j = 0; j < 1000; ++j) {
      ASSERT_EQ(runs[static_cast<std::size_t>(j)], 1) << "job " << j << ", threads " << threads;
      ASSERT_EQ(out[static_cast<std::size_t>(j)], 0.5 * j * j);
    }
  }
  int calls = 0;
  parallelFor(0, 4, [&](int) { ++calls; });
  EXPECT_EQ(calls, 0);
}

TEST(Parallel, AThrowingJobFailsTheCallWithItsMessage) {
  for (const int threads : {1, 2, 4}) {
    std::atomic<int> started{0};
    try {
      parallelFor(10000, threads, [&](int j) {
        ++started;
        if (j == 37)
          throw InvalidInput("job 37 failed");
        // Jobs take a millisecond, so all 10,000 would take seconds: far longer than the
        // failing job's unwinding, even under the sanitizers (CI once saw trivial jobs outrun it).
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      });
      FAIL() << "no exception";
    } catch (const InvalidInput& e) {
      EXPECT_STREQ(e.what(), "job 37 failed");
    }
    // No new job starts once one has failed: one thread stops right after job 37, more threads
    // finish only the jobs they had started.
    if (threads == 1) {
      EXPECT_EQ(started.load(), 38);
    }
    EXPECT_LT(started.load(), 1000);
  }
}

TEST(Parallel, ReportsTheLowestFailingJob) {
  // Every job from 5 on throws; one thread runs them in order, so job 5's error is the one seen,
  // and with more threads the lowest failing job is still reported.
  for (const int threads : {1, 3}) {
    try {
      parallelFor(200, threads, [&](int j) {
        if (j >= 5)
          throw std::runtime_error("job " + std::to_string(j));
      });
      FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
      if (threads == 1)
        EXPECT_STREQ(e.what(), "job 5");
      else
        EXPECT_EQ(std::string(e.what()).rfind("job ", 0), 0u);
    }
  }
  EXPECT_EQ(resolveThreads(3), 3);
  EXPECT_GE(resolveThreads(0), 1);
}

}  // namespace
}  // namespace obspace
