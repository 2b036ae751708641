// NeighbourWalk: every item is handed out exactly once, whatever the
// threads and the neighbours they follow; a thread goes on from the nearest
// unclaimed neighbour of its last item, else in index order.
#include "index/search/neighbour_walk.h"

#include <atomic>
#include <cstddef>
#include <optional>
#include <random>
#include <thread>
#include <vector>

#include "gtest/gtest.h"

namespace radish::index {
namespace {

// Every item `walk` hands to `cursor` until none is left.
std::vector<size_t> Drain(NeighbourWalk& walk, NeighbourWalk::Cursor& cursor) {
  std::vector<size_t> out;
  while (std::optional<size_t> i = walk.Next(cursor)) out.push_back(*i);
  return out;
}

TEST(NeighbourWalkTest, EmptyHandsOutNothing) {
  NeighbourWalk walk(0);
  NeighbourWalk::Cursor cursor;
  EXPECT_EQ(walk.Next(cursor), std::nullopt);
  walk.Follow(cursor, {0, 1});  // out of range: ignored
  EXPECT_EQ(walk.Next(cursor), std::nullopt);
}

TEST(NeighbourWalkTest, WithoutNeighboursGoesInIndexOrder) {
  NeighbourWalk walk(5);
  NeighbourWalk::Cursor cursor;
  EXPECT_EQ(Drain(walk, cursor), (std::vector<size_t>{0, 1, 2, 3, 4}));
  EXPECT_EQ(walk.Next(cursor), std::nullopt);
}

TEST(NeighbourWalkTest, FollowsTheNearestUnclaimedNeighbourFirst) {
  NeighbourWalk walk(10);
  NeighbourWalk::Cursor cursor;
  ASSERT_EQ(walk.Next(cursor), 0u);
  walk.Follow(cursor, {6, 3, 42, 8});  // 42 is not an item
  ASSERT_EQ(walk.Next(cursor), 6u);
  // 6's neighbours: 0 is claimed, 7 is new, 3 is pending already.
  walk.Follow(cursor, {0, 7, 3});
  std::vector<size_t> rest = Drain(walk, cursor);
  // 7, then 3 (taken once, though offered twice), then 8, then the scan.
  EXPECT_EQ(rest, (std::vector<size_t>{7, 3, 8, 1, 2, 4, 5, 9}));
}

TEST(NeighbourWalkTest, NeighboursClaimedByAnotherCursorAreSkipped) {
  NeighbourWalk walk(6);
  NeighbourWalk::Cursor a, b;
  ASSERT_EQ(walk.Next(a), 0u);
  walk.Follow(a, {4, 5});
  ASSERT_EQ(walk.Next(b), 1u);
  walk.Follow(b, {4});
  ASSERT_EQ(walk.Next(b), 4u);
  // a's nearest, 4, went to b: a takes 5, then the scan's next.
  EXPECT_EQ(walk.Next(a), 5u);
  EXPECT_EQ(walk.Next(a), 2u);
  EXPECT_EQ(walk.Next(b), 3u);
  EXPECT_EQ(walk.Next(a), std::nullopt);
  EXPECT_EQ(walk.Next(b), std::nullopt);
}

TEST(NeighbourWalkTest, ManyNeighboursPerItemStillHandEachOutOnce) {
  // Each item offers far more neighbours than it takes, past the cursor's
  // bound on pending ones: the dropped ones come from the scan.
  constexpr size_t kN = 50000;
  NeighbourWalk walk(kN);
  NeighbourWalk::Cursor cursor;
  std::mt19937 rng(7);
  std::uniform_int_distribution<size_t> any(0, kN - 1);
  std::vector<int> taken(kN, 0);
  std::vector<size_t> near(40);
  while (std::optional<size_t> i = walk.Next(cursor)) {
    ++taken[*i];
    for (size_t& j : near) j = any(rng);
    walk.Follow(cursor, near);
  }
  for (size_t i = 0; i < kN; ++i) ASSERT_EQ(taken[i], 1) << "item " << i;
}

TEST(NeighbourWalkTest, ThreadsTogetherTakeEveryItemExactlyOnce) {
  constexpr size_t kN = 200000;
  constexpr int kThreads = 4;
  NeighbourWalk walk(kN);
  std::vector<std::atomic<int>> taken(kN);
  for (std::atomic<int>& t : taken) t = 0;
  std::vector<size_t> per_thread(kThreads, 0);
  std::vector<std::thread> pool;
  for (int t = 0; t < kThreads; ++t) {
    pool.emplace_back([&, t] {
      NeighbourWalk::Cursor cursor;
      std::mt19937 rng(t);
      std::vector<size_t> near(20);
      while (std::optional<size_t> i = walk.Next(cursor)) {
        taken[*i].fetch_add(1);
        ++per_thread[t];
        // Neighbours near the item, as a real neighbourhood is, so that
        // threads contend for the same ones.
        for (size_t& j : near) j = (*i + rng() % 64) % kN;
        walk.Follow(cursor, near);
      }
    });
  }
  for (std::thread& t : pool) t.join();
  size_t total = 0;
  for (size_t n : per_thread) total += n;
  EXPECT_EQ(total, kN);
  for (size_t i = 0; i < kN; ++i) ASSERT_EQ(taken[i].load(), 1) << "item " << i;
  NeighbourWalk::Cursor late;
  EXPECT_EQ(walk.Next(late), std::nullopt);
}

}  // namespace
}  // namespace radish::index
