// SpareThreads: both halves always run, exactly once, before RunPair
// returns; the second goes to a spare thread only when one is idle, and the
// caller runs it otherwise (no spare threads, or all busy).
#include "index/search/spare_threads.h"

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "gtest/gtest.h"

namespace radish::index {
namespace {

TEST(SpareThreadsTest, WithoutSpareThreadsTheCallerRunsBothInOrder) {
  SpareThreads spare(0);
  std::vector<int> order;
  std::thread::id second_on;
  spare.RunPair([&] { order.push_back(1); },
                [&] {
                  order.push_back(2);
                  second_on = std::this_thread::get_id();
                });
  EXPECT_EQ(order, (std::vector<int>{1, 2}));
  EXPECT_EQ(second_on, std::this_thread::get_id());
  EXPECT_EQ(spare.handed(), 0u);
}

TEST(SpareThreadsTest, AnIdleSpareThreadTakesTheSecondHalf) {
  SpareThreads spare(1);
  // The spare thread counts as idle once it has started: wait until a pair
  // is handed (or give up after a few seconds).
  std::thread::id second_on = std::this_thread::get_id();
  for (int i = 0; i < 2000 && spare.handed() == 0; ++i) {
    spare.RunPair([] {}, [&] { second_on = std::this_thread::get_id(); });
    if (spare.handed() == 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  ASSERT_EQ(spare.handed(), 1u);
  EXPECT_NE(second_on, std::this_thread::get_id());
}

TEST(SpareThreadsTest, BothHalvesAreDoneWhenRunPairReturns) {
  SpareThreads spare(1);
  for (int i = 0; i < 200; ++i) {
    std::atomic<int> done{0};
    spare.RunPair([&] { done.fetch_add(1); },
                  [&] {
                    // Slower than the first, so the caller must wait for it.
                    std::this_thread::sleep_for(std::chrono::microseconds(50));
                    done.fetch_add(1);
                  });
    ASSERT_EQ(done.load(), 2) << "pair " << i;
  }
}

TEST(SpareThreadsTest, ManyCallersAtOnceEachGetBothHalvesOnce) {
  SpareThreads spare(2);
  constexpr int kCallers = 6;
  constexpr int kPairs = 2000;
  std::vector<std::atomic<int>> first(kCallers), second(kCallers);
  for (int c = 0; c < kCallers; ++c) first[c] = second[c] = 0;
  std::vector<std::thread> callers;
  for (int c = 0; c < kCallers; ++c) {
    callers.emplace_back([&, c] {
      for (int i = 0; i < kPairs; ++i) {
        int local = 0;
        spare.RunPair([&] { first[c].fetch_add(1); },
                      [&] {
                        second[c].fetch_add(1);
                        ++local;  // the caller's stack, written by either
                      });
        ASSERT_EQ(local, 1);
      }
    });
  }
  for (std::thread& t : callers) t.join();
  for (int c = 0; c < kCallers; ++c) {
    EXPECT_EQ(first[c].load(), kPairs);
    EXPECT_EQ(second[c].load(), kPairs);
  }
  // Spare threads took some halves (they start idle).
  EXPECT_GT(spare.handed(), 0u);
}

}  // namespace
}  // namespace radish::index
