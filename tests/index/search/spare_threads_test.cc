// SpareThreads: both halves always run, exactly once, before RunPair
// returns; the second goes to a spare thread only when one is idle, and the
// caller runs it otherwise (no spare threads, or all busy).
#include "index/search/spare_threads.h"

#include <atomic>
#include <chrono>
#include <optional>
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

// What one Split() saw: how often each index was handed to a part, and
// whether a part ran on another thread.
struct SplitRecord {
  explicit SplitRecord(size_t n) : seen(n) {
    for (auto& s : seen) s = 0;
  }
  std::vector<std::atomic<int>> seen;
  std::atomic<int> parts{0};
  std::atomic<bool> elsewhere{false};

  void Run(size_t n) {
    const std::thread::id caller = std::this_thread::get_id();
    SpareThreads::Split(n, [&](size_t begin, size_t end) {
      for (size_t i = begin; i < end; ++i) seen[i].fetch_add(1);
      parts.fetch_add(1);
      if (std::this_thread::get_id() != caller) elsewhere = true;
    });
  }
  bool EachOnce() const {
    for (const auto& s : seen) {
      if (s.load() != 1) return false;
    }
    return true;
  }
};

// Splits under `lease` until a half runs on the lent thread (the thread
// arrives a little after the lease is made), at most for a few seconds.
bool SplitUntilHanded(size_t n) {
  for (int i = 0; i < 20000; ++i) {
    SplitRecord r(n);
    r.Run(n);
    if (!r.EachOnce()) return false;
    if (r.elsewhere) return true;
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  return false;
}

// Makes `lease` until one lends a thread (the pool's threads count as idle
// once they have started), for at most a few seconds.
bool LeaseWhenLent(SpareThreads& spare,
                   std::optional<SpareThreads::Lease>& lease) {
  for (int i = 0; i < 2000; ++i) {
    lease.emplace(spare);
    if (lease->lent()) return true;
    lease.reset();
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return false;
}

TEST(SpareThreadsLeaseTest, WithoutALeaseSplitRunsTheWholeRangeHere) {
  SplitRecord r(10);
  r.Run(10);
  EXPECT_TRUE(r.EachOnce());
  EXPECT_EQ(r.parts.load(), 1);
  EXPECT_FALSE(r.elsewhere);
}

TEST(SpareThreadsLeaseTest, ALentThreadTakesHalvesAndEachIndexOnce) {
  SpareThreads spare(1);
  std::optional<SpareThreads::Lease> lease;
  ASSERT_TRUE(LeaseWhenLent(spare, lease));
  const size_t before = SpareThreads::split_handed();
  ASSERT_TRUE(SplitUntilHanded(101));
  EXPECT_GT(SpareThreads::split_handed(), before);
  {
    // A lease inside it (a search's walk inside the search) shares its
    // thread, and leaves it lent when it ends.
    SpareThreads::Lease inner(spare);
    EXPECT_TRUE(inner.lent());
    ASSERT_TRUE(SplitUntilHanded(33));
  }
  ASSERT_TRUE(SplitUntilHanded(17));
  // Every split after that hands each index to exactly one part, whatever
  // the size (one index: no split).
  for (size_t n : {1, 2, 3, 64, 1000}) {
    for (int i = 0; i < 200; ++i) {
      SplitRecord r(n);
      r.Run(n);
      ASSERT_TRUE(r.EachOnce()) << "n " << n;
      ASSERT_LE(r.parts.load(), n == 1 ? 1 : 2);
    }
  }
}

// A pair under a lease with a thread goes to that thread (the pool's
// threads are all lent, so RunPair could not hand it otherwise).
TEST(SpareThreadsLeaseTest, APairUnderALeaseGoesToTheLentThread) {
  SpareThreads spare(1);
  std::optional<SpareThreads::Lease> lease;
  ASSERT_TRUE(LeaseWhenLent(spare, lease));
  ASSERT_TRUE(SplitUntilHanded(8));
  bool elsewhere = false;
  for (int i = 0; i < 2000 && !elsewhere; ++i) {
    std::atomic<int> first{0}, second{0};
    std::thread::id second_on;
    spare.RunPair([&] { first.fetch_add(1); },
                  [&] {
                    second_on = std::this_thread::get_id();
                    second.fetch_add(1);
                  });
    ASSERT_EQ(first.load(), 1);
    ASSERT_EQ(second.load(), 1);
    elsewhere = second_on != std::this_thread::get_id();
    if (!elsewhere) std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  EXPECT_TRUE(elsewhere);
  EXPECT_EQ(spare.handed(), 0u);  // not through the pool's queue
}

// radish-index --lend_spare_core=false: no lease lends, until lending is
// on again.
TEST(SpareThreadsLeaseTest, WithLendingOffNoLeaseLends) {
  SpareThreads spare(1);
  std::optional<SpareThreads::Lease> lease;
  ASSERT_TRUE(LeaseWhenLent(spare, lease));  // the pool's thread is idle
  lease.reset();
  SpareThreads::SetLending(false);
  for (int i = 0; i < 50; ++i) {
    SpareThreads::Lease off(spare);
    EXPECT_FALSE(off.lent());
    SplitRecord r(20);
    r.Run(20);
    EXPECT_FALSE(r.elsewhere);
  }
  SpareThreads::SetLending(true);
  EXPECT_TRUE(LeaseWhenLent(spare, lease));
}

TEST(SpareThreadsLeaseTest, KeepingHalvesHereLendsNothing) {
  SpareThreads spare(1);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  SpareThreads::KeepHalvesHere keep;
  SpareThreads::Lease lease(spare);
  EXPECT_FALSE(lease.lent());
  SplitRecord r(50);
  r.Run(50);
  EXPECT_TRUE(r.EachOnce());
  EXPECT_FALSE(r.elsewhere);
}

TEST(SpareThreadsLeaseTest, ALentThreadGoesBackWhenAnotherSearchStarts) {
  // One spare thread: two cores. A second search makes them crowded.
  SpareThreads spare(1);
  std::optional<SpareThreads::Lease> lease;
  ASSERT_TRUE(LeaseWhenLent(spare, lease));
  ASSERT_TRUE(SplitUntilHanded(64));
  std::atomic<bool> other_started{false}, release{false};
  std::thread other([&] {
    SpareThreads::Lease theirs(spare);
    EXPECT_FALSE(theirs.lent());  // no core to spare
    other_started = true;
    while (!release) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  });
  while (!other_started) std::this_thread::yield();
  // The lent thread sees it and leaves: from then on every split runs here.
  bool left = false;
  for (int i = 0; i < 20000 && !left; ++i) {
    SplitRecord r(64);
    r.Run(64);
    ASSERT_TRUE(r.EachOnce());
    left = !r.elsewhere && r.parts.load() == 1;
    if (!left) std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  EXPECT_TRUE(left);
  for (int i = 0; i < 100; ++i) {
    SplitRecord r(64);
    r.Run(64);
    EXPECT_FALSE(r.elsewhere);
  }
  release = true;
  other.join();
}

TEST(SpareThreadsLeaseTest, ManySearchersWithLeasesEachSeeEveryIndexOnce) {
  SpareThreads spare(2);
  constexpr int kSearchers = 5;
  std::vector<std::thread> searchers;
  std::atomic<int> failures{0};
  for (int t = 0; t < kSearchers; ++t) {
    searchers.emplace_back([&, t] {
      for (int round = 0; round < 200; ++round) {
        SpareThreads::Lease lease(spare);
        for (int i = 0; i < 20; ++i) {
          const size_t n = 1 + static_cast<size_t>((t * 31 + i * 7) % 97);
          SplitRecord r(n);
          r.Run(n);
          if (!r.EachOnce()) failures.fetch_add(1);
        }
      }
    });
  }
  for (std::thread& t : searchers) t.join();
  EXPECT_EQ(failures.load(), 0);
  // Leases ended before their thread arrived do not hold the pool up: a
  // pool made and dropped with leases in flight finishes.
  for (int i = 0; i < 100; ++i) {
    SpareThreads quick(1);
    SpareThreads::Lease lease(quick);
  }
}

}  // namespace
}  // namespace radish::index
