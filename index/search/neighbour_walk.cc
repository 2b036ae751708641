#include "index/search/neighbour_walk.h"

#include <algorithm>

namespace radish::index {

NeighbourWalk::NeighbourWalk(size_t n)
    : n_(n), claimed_(std::make_unique<std::atomic<bool>[]>(n)) {
  for (size_t i = 0; i < n; ++i) {
    claimed_[i].store(false, std::memory_order_relaxed);
  }
}

std::optional<size_t> NeighbourWalk::Next(Cursor& cursor) {
  while (!cursor.next_.empty()) {
    const size_t i = cursor.next_.back();
    cursor.next_.pop_back();
    if (Claim(i)) return i;
  }
  size_t i = scan_.load(std::memory_order_relaxed);
  while (i < n_ && !Claim(i)) ++i;
  // Every item up to i is claimed now: move the shared scan past them (it
  // only grows), so that no thread reads their flags again.
  const size_t past = std::min(i + 1, n_);
  for (size_t s = scan_.load(std::memory_order_relaxed);
       s < past &&
       !scan_.compare_exchange_weak(s, past, std::memory_order_relaxed);) {
  }
  if (i < n_) return i;
  return std::nullopt;
}

void NeighbourWalk::Follow(Cursor& cursor, absl::Span<const size_t> nearest) {
  std::vector<uint32_t>& next = cursor.next_;
  if (next.size() + nearest.size() > kMaxPending) {
    next.erase(next.begin(), next.begin() + next.size() / 2);
  }
  // Farthest pushed first, so the nearest is on top.
  for (size_t j = nearest.size(); j-- > 0;) {
    const size_t i = nearest[j];
    if (i < n_ && !claimed_[i].load(std::memory_order_relaxed)) {
      next.push_back(static_cast<uint32_t>(i));
    }
  }
}

}  // namespace radish::index
