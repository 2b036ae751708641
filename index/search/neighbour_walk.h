// NeighbourWalk: hands the items 0 .. n-1 out to threads, each item once, so
// that one thread's consecutive items are near one another.
//
// Why. Computing every item's neighbourhood (the context radii, context.h)
// is one search per item, and at scale most of a search is waiting for the
// scattered rows it reads. An item's search reads much of what its
// neighbours' searches read (the same pre-filter leaves, the same
// candidates), so taking a neighbour next finds those rows still in cache.
// Each thread walks depth first: the nearest unclaimed neighbour of its last
// items, else the next unclaimed item in index order. The order changes no
// result, only how soon rows come.
//
// Thread-safe: any number of threads, each with its own Cursor.
#ifndef RADISH_INDEX_SEARCH_NEIGHBOUR_WALK_H_
#define RADISH_INDEX_SEARCH_NEIGHBOUR_WALK_H_

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "absl/types/span.h"

namespace radish::index {

class NeighbourWalk {
 public:
  // One thread's place in the walk: the neighbours it may take next.
  class Cursor {
   private:
    friend class NeighbourWalk;
    std::vector<uint32_t> next_;  // a stack: the top is taken first
  };

  explicit NeighbourWalk(size_t n);

  size_t size() const { return n_; }

  // Claims the next item for `cursor`'s thread; nullopt once every item has
  // been claimed (by any thread).
  std::optional<size_t> Next(Cursor& cursor);

  // The neighbours of the item `cursor` took last, nearest first (items
  // of n or more are ignored): the walk goes on from the nearest one not
  // yet claimed.
  void Follow(Cursor& cursor, absl::Span<const size_t> nearest);

 private:
  // Neighbours kept per cursor: a depth-first walk's stack grows by about
  // k per item; past this the oldest half goes (the scan finds them).
  static constexpr size_t kMaxPending = 1 << 14;

  bool Claim(size_t i) {
    return !claimed_[i].exchange(true, std::memory_order_relaxed);
  }

  size_t n_;
  std::unique_ptr<std::atomic<bool>[]> claimed_;
  std::atomic<size_t> scan_{0};  // items below it are claimed
};

}  // namespace radish::index

#endif  // RADISH_INDEX_SEARCH_NEIGHBOUR_WALK_H_
