// The context radii (context.h) of the stored set, kept between searches.
// Radii describe the set at one write generation; a search that finds them
// stale either recomputes them at once (small sets, where that costs a few
// milliseconds to a second) or, above `sync_max_items`, keeps using the
// stale ones while a background thread recomputes them, so no search waits
// minutes after a write to a large set. Items written since get their
// radius on the fly (ContextualTopK's radius_of).
#ifndef RADISH_INDEX_SEARCH_CONTEXT_CACHE_H_
#define RADISH_INDEX_SEARCH_CONTEXT_CACHE_H_

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <thread>

#include "absl/base/thread_annotations.h"
#include "absl/functional/function_ref.h"
#include "absl/status/statusor.h"
#include "index/search/context.h"
#include "index/sync.h"

namespace radish::index {

class ContextCache {
 public:
  // Computes the radii of the set as it is now, for `key`; `stop` turns true
  // when the cache is being destroyed (return early with any status).
  using Compute = std::function<absl::StatusOr<ContextRadii>(
      ContextKey key, const std::atomic<bool>& stop)>;

  // background: refresh large sets on a thread of its own (false: inside
  // Get, for tests).
  ContextCache(size_t sync_max_items, bool background, Compute compute);
  ~ContextCache();
  ContextCache(const ContextCache&) = delete;
  ContextCache& operator=(const ContextCache&) = delete;

  // Radii for `key` usable for a view at `generation` holding `items` rows:
  // the cached ones when they describe that generation; else, for at most
  // sync_max_items rows, `compute_now()` (from the caller's view); else the
  // cached ones for `key` if any (an empty set if none) while a refresh is
  // requested.
  absl::StatusOr<std::shared_ptr<const ContextRadii>> Get(
      ContextKey key, uint64_t generation, size_t items,
      absl::FunctionRef<absl::StatusOr<ContextRadii>()> compute_now);

  // Items with a cached radius (0 before the first contextual search).
  size_t size() const;

  // Blocks until no refresh is requested or running.
  void WaitForIdleForTesting();

 private:
  void Store(std::shared_ptr<const ContextRadii> radii);
  void Loop();

  const size_t sync_max_items_;
  const bool background_;
  const Compute compute_;

  // One synchronous computation at a time: searches that find the radii
  // stale wait for it rather than all computing them.
  Mutex compute_mu_;
  mutable Mutex mu_;
  std::shared_ptr<const ContextRadii> radii_ ABSL_GUARDED_BY(mu_);

  Mutex bg_mu_;
  CondVar bg_cv_;
  std::optional<ContextKey> requested_ ABSL_GUARDED_BY(bg_mu_);
  bool refreshing_ ABSL_GUARDED_BY(bg_mu_) = false;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace radish::index

#endif  // RADISH_INDEX_SEARCH_CONTEXT_CACHE_H_
