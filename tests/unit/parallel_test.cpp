// SPDX-License-Identifier: MIT
// curio's one thread pool (curio/util/parallel.hpp).
#include <atomic>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include <curio/util/parallel.hpp>

namespace {

TEST(ParallelFor, EveryItemRunsOnceOnASlotBelowTheThreadCount) {
  for (int threads : {1, 2, 3, 8}) {
    std::vector<std::atomic<int>> runs(100);
    std::atomic<bool> bad_slot{false};
    curio::parallel_for(100, threads, [&](int i, int slot) {
      ++runs[static_cast<size_t>(i)];
      if (slot < 0 || slot >= threads) bad_slot = true;
    });
    for (const auto& r : runs) EXPECT_EQ(r.load(), 1) << threads << " threads";
    EXPECT_FALSE(bad_slot);
  }
  int calls = 0;
  curio::parallel_for(0, 4, [&](int, int) { ++calls; });
  EXPECT_EQ(calls, 0);
}

TEST(ParallelFor, TheFirstFailureIsRethrownAndStopsNewItems) {
  std::atomic<int> started{0};
  EXPECT_THROW(curio::parallel_for(1000, 1,
                                   [&](int i, int) {
                                     ++started;
                                     if (i == 3) throw std::runtime_error("item 3");
                                   }),
               std::runtime_error);
  EXPECT_EQ(started.load(), 4);  // on one thread, nothing after the failing item
  EXPECT_THROW(curio::parallel_for(50, 4,
                                   [](int i, int) {
                                     if (i % 7 == 0) throw std::runtime_error("every seventh");
                                   }),
               std::runtime_error);
}

TEST(ParallelFor, AStopFlagEndsItBeforeTheNextItem) {
  std::atomic<bool> stop{false};
  int done = 0;
  curio::parallel_for(
      10, 1,
      [&](int i, int) {
        ++done;
        if (i == 4) stop = true;
      },
      &stop);
  EXPECT_EQ(done, 5);
}

TEST(ThreadCount, ZeroMeansOnePerCoreAndNeverMoreThanTheItems) {
  EXPECT_GE(curio::thread_count(0), 1);
  EXPECT_EQ(curio::thread_count(8, 3), 3);
  EXPECT_EQ(curio::thread_count(2, 0), 1);
  EXPECT_EQ(curio::thread_count(-1, 1), 1);
}

}  // namespace
