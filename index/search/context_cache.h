// The context radii (context.h) of the stored set, kept between searches
// and kept current as the set changes.
//
// Small sets (at most `sync_max_items`), or every set without a background
// thread, are recomputed whole inside the search that finds them stale: a
// few milliseconds to a second. Larger ones are computed whole once in the
// background (the first contextual search, a bulk load, a change of k,
// weight or normalisers), and after that each write updates only what it
// changes, on the background thread, in the order written:
// - an inserted item gets its own neighbourhood, and enters that of every
//   stored item it is nearer to than their k-th neighbour (the items found
//   near it: the candidates its own search scores);
// - a removed item's row (kept until it is handled) finds the stored items
//   that held it among their k nearest, and those are searched again.
// Searches meanwhile rank with what is there; an item whose radius is not
// there yet gets one on the fly (the ranker's fallback). How far the radii
// lag is in Stats(): the writes still to handle, and whether a whole
// recomputation is running or the radii describe older normalisers.
#ifndef RADISH_INDEX_SEARCH_CONTEXT_CACHE_H_
#define RADISH_INDEX_SEARCH_CONTEXT_CACHE_H_

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/functional/function_ref.h"
#include "absl/status/statusor.h"
#include "index/search/context.h"
#include "index/sync.h"

namespace radish::index {

// One written item, as the radii see it: an id removed (its row as it was,
// to find whose neighbourhoods held it) or inserted (read from the set).
// A replacement is both, removal first.
struct ContextWrite {
  std::string id;
  std::vector<float> removed_row;  // empty: not removed
  bool inserted = false;
};

// What handling one write changes in a table.
struct ContextChanges {
  std::vector<std::pair<std::string, Neighbourhood>> set;
  std::vector<std::string> erase;
};

struct ContextCacheStats {
  size_t radii = 0;          // items with a radius
  size_t pending = 0;        // writes not yet reflected
  bool recomputing = false;  // a whole recomputation is running
  // The radii were measured under other normalisers than the last search's
  // (a recomputation is due or running).
  bool normalisers_differ = false;
  uint64_t recomputations = 0;  // whole ones so far
  double last_recompute_seconds = 0;
};

class ContextCache {
 public:
  struct Hooks {
    // Every stored item's neighbourhood for `key` under the current
    // normalisers; `stop` turns true when the cache is being destroyed
    // (return early with any status).
    std::function<absl::StatusOr<ContextTable>(ContextKey key,
                                               const std::atomic<bool>& stop)>
        compute_all;
    // What `write` changes in `table` (read only here: only the cache's
    // thread changes a table after it is published).
    std::function<absl::StatusOr<ContextChanges>(const ContextTable& table,
                                                 const ContextWrite& write)>
        apply;
    // Called on the background thread with each table it computed whole,
    // once published (what searches will want from it can be made then);
    // may be empty.
    std::function<void(const ContextTable& table)> published;
  };

  // background: refresh large sets on a thread of its own (false: inside
  // Use, for tests and benchmarks).
  ContextCache(size_t sync_max_items, bool background, Hooks hooks);
  ~ContextCache();
  ContextCache(const ContextCache&) = delete;
  ContextCache& operator=(const ContextCache&) = delete;

  // Calls `use` with radii for `key` under the weighted normalisers `m` for
  // a view at `generation` holding `items` rows, under the cache's read
  // lock: the current table when it is up to date; else, for at most
  // sync_max_items rows (or without a background thread), a table from
  // `compute_now()` (the caller's view); else the current table for `key`
  // (an empty one if none) while the background thread catches up.
  absl::Status Use(
      ContextKey key, uint64_t generation, size_t items, const Normalisers& m,
      absl::FunctionRef<absl::StatusOr<ContextTable>()> compute_now,
      absl::FunctionRef<void(const ContextTable&)> use);

  // Writes committed as `generation`, for the background thread to apply.
  // A generation not noted here (a bulk load) makes the radii recompute
  // whole.
  void NoteWrites(std::vector<ContextWrite> writes, uint64_t generation);
  // Whether writes are worth noting: a table exists that they would update.
  bool tracking() const;

  ContextCacheStats Stats() const;

  // Blocks until no recomputation or write is pending or running.
  void WaitForIdleForTesting();

 private:
  struct Pending {
    uint64_t generation;
    ContextWrite write;
  };
  void Publish(std::shared_ptr<ContextTable> table)
      ABSL_LOCKS_EXCLUDED(mu_, bg_mu_);
  void Loop();
  // One step of the background thread: a whole recomputation or one write.
  void Step(std::optional<ContextKey> recompute) ABSL_LOCKS_EXCLUDED(bg_mu_);
  bool Idle() const ABSL_EXCLUSIVE_LOCKS_REQUIRED(bg_mu_);
  void CountRecomputation(std::chrono::steady_clock::time_point start)
      ABSL_LOCKS_EXCLUDED(bg_mu_);

  const size_t sync_max_items_;
  const bool background_;
  const Hooks hooks_;

  // One synchronous computation at a time: searches that find the radii
  // stale wait for it rather than all computing them.
  Mutex compute_mu_;
  // Readers rank under it; the background thread changes the table under
  // it exclusively, one write's changes at a time. Lock order: mu_, then
  // bg_mu_.
  mutable Mutex mu_;
  std::shared_ptr<ContextTable> table_ ABSL_GUARDED_BY(mu_);
  uint64_t published_ ABSL_GUARDED_BY(mu_) = 0;  // tables so far (serial)

  mutable Mutex bg_mu_;
  CondVar bg_cv_;
  // The key a whole recomputation is wanted for.
  std::optional<ContextKey> requested_ ABSL_GUARDED_BY(bg_mu_);
  std::deque<Pending> pending_ ABSL_GUARDED_BY(bg_mu_);
  // The last generation noted by NoteWrites (or recomputed).
  uint64_t noted_generation_ ABSL_GUARDED_BY(bg_mu_) = 0;
  bool busy_ ABSL_GUARDED_BY(bg_mu_) = false;
  bool normalisers_differ_ ABSL_GUARDED_BY(bg_mu_) = false;
  uint64_t recomputations_ ABSL_GUARDED_BY(bg_mu_) = 0;
  double last_recompute_seconds_ ABSL_GUARDED_BY(bg_mu_) = 0;
  // The key of the whole recomputation running, if one is.
  std::optional<ContextKey> recomputing_ ABSL_GUARDED_BY(bg_mu_);
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace radish::index

#endif  // RADISH_INDEX_SEARCH_CONTEXT_CACHE_H_
