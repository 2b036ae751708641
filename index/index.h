// Index: the radish index library's facade. It owns a DescriptorStore (the
// durable truth), an in-memory RowTable of the live descriptors, the global
// normalisers, and a pre-filter (CandidateSource) rebuilt in the background.
//
// Search: under `global` normalisation with the hybrid component, the
// pre-filter proposes k * candidate_factor items in the scaled L1 space of
// its build (below), items written after that build (at most a few percent of
// the set) are added to them, and everything is re-ranked by the exact hybrid
// distance with the current normalisers. `exact`, the `global` and `local`
// components, per-query normalisation (which needs every distance anyway),
// small sets and a set whose pre-filter is not built yet scan exactly.
//
// Writes: Upsert and Delete validate the whole batch first (a bad batch
// changes nothing), compute the new normaliser state, write batch and state
// to the store as one atomic, durable write, then apply them in memory. They
// return once durable. Searches never wait for an fsync; they wait only for
// the short in-memory apply step.
//
// Memory: the RowTable holds the only in-memory copy of the rows the index
// keeps. The pre-filter does not copy them: it is built over a frozen view
// that shares the table's chunks (row_table.h) and searches raw rows in the
// weighted L1 space w_g L1(G) + w_l L1(L), w_c = 1 / (n_c M_c) with the
// normalisers of its build (flann_prefilter.h), which is the scaled L1 space
// without a scaled copy. A write to a row the view still shares copies that
// row's chunk first, so until the next build, deletes and replacements can
// cost up to one extra chunk (1024 rows) each. The store keeps its own copy
// (both LogStore and MemoryStore hold records in RAM).
//
// The pre-filter is immutable once built; rebuilding freezes the table's
// rows under the writer lock (no copy: a few pointers per 1024 rows and the
// document numbers), builds without locks, and swaps the new one in, so no
// search ever races FLANN and no insert waits for a build.
//
// Thread-safe: any number of searches, reads and writers at once (writers
// run one at a time).
#ifndef RADISH_INDEX_INDEX_H_
#define RADISH_INDEX_INDEX_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "index/descriptor_record.h"
#include "index/distance/normaliser.h"
#include "index/search/candidate_source.h"
#include "index/search/factory.h"
#include "index/search/row_table.h"
#include "index/search/search_options.h"
#include "index/storage/log_store.h"
#include "index/storage/store.h"
#include "index/sync.h"

namespace radish::index {

struct IndexOptions {
  // Pre-filter factory string (search/factory.h). Hierarchical clustering
  // reached recall@10 0.994 at 1M descriptors with p50 1.3 ms, where the
  // kd-tree stayed near 0.92 (docs/performance.md).
  std::string prefilter = "flann-hc:branching=32,trees=4,leaf=100,checks=1024";
  // Below this many items every search scans exactly (cheaper than FLANN).
  size_t prefilter_min_items = 2000;
  // Rebuild once this many items (at least rebuild_min_pending, and this
  // fraction of the set) were written or deleted since the last build.
  size_t rebuild_min_pending = 1024;
  double rebuild_fraction = 0.02;
  // Rebuild on a background thread (false: inside the write call, for tests).
  bool background_rebuild = true;
  GlobalNormaliserOptions normaliser;
  // Request limits.
  int max_k = 10000;
  int max_candidate_factor = 1000;
  size_t max_batch = 100000;
  // For Open(dir): the log store's options.
  LogStoreOptions store;
};

struct IndexStats {
  uint64_t count = 0;
  std::optional<DescriptorIdentity> identity;
  Normalisers normalisers;  // global M_g, M_l
  bool normaliser_approximate = false;
  bool normaliser_stale = false;
  size_t normaliser_anchors = 0;
  std::string prefilter;         // the factory string
  uint64_t prefilter_items = 0;  // points in the current pre-filter
  uint64_t pending_items = 0;    // written since it was built, scanned exactly
  uint64_t prefilter_builds = 0;
  double last_build_seconds = 0;
  uint64_t memory_bytes = 0;  // rows, ids, maps and pre-filter, estimated
  StoreStats store;
};

class Index {
 public:
  // A durable index in `dir` (created if missing) over a LogStore.
  static absl::StatusOr<std::unique_ptr<Index>> Open(
      const std::string& dir, const IndexOptions& options = {});
  // An index over any store (e.g. NewMemoryStore()), loading what it holds.
  static absl::StatusOr<std::unique_ptr<Index>> Create(
      std::unique_ptr<DescriptorStore> store, const IndexOptions& options = {});
  ~Index();

  // Inserts or replaces every record; all or nothing; durable on OK.
  absl::Status Upsert(std::vector<DescriptorRecord> batch);
  // Deletes every id; NotFound (and nothing deleted) if one is unknown.
  absl::Status Delete(std::vector<std::string> ids);
  absl::StatusOr<DescriptorRecord> Get(absl::string_view id) const;

  absl::StatusOr<std::vector<SearchResult>> Search(
      const Descriptor& query, const SearchOptions& options) const;
  // Searches with a stored item's descriptor; the item itself is included
  // (at distance 0 unless ties put equal items first).
  absl::StatusOr<std::vector<SearchResult>> SearchById(
      absl::string_view id, const SearchOptions& options) const;

  // Recomputes the global normalisers from scratch (clears `stale`).
  absl::Status RecomputeNormalisers();
  absl::Status Compact() { return store_->Compact(); }
  IndexStats Stats() const;

  // Blocks until no pre-filter rebuild is queued or running.
  void WaitForPrefilterForTesting();

 private:
  struct Prefilter;

  Index(std::unique_ptr<DescriptorStore> store, const IndexOptions& options,
        PrefilterSpec spec);
  absl::Status Load();
  absl::Status UpsertImpl(std::vector<DescriptorRecord> batch)
      ABSL_LOCKS_EXCLUDED(write_mu_);
  absl::Status DeleteImpl(std::vector<std::string> ids)
      ABSL_LOCKS_EXCLUDED(write_mu_);
  absl::Status ValidateSearch(const SearchOptions& o) const;
  absl::StatusOr<std::vector<SearchResult>> SearchRow(
      const float* q, const SearchOptions& options) const
      ABSL_SHARED_LOCKS_REQUIRED(mu_);
  // Adds the normaliser state to `batch` (only what changed).
  void AddNormaliserMeta(const GlobalNormaliser& norm, WriteBatch* batch)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(write_mu_);
  bool RebuildWanted() const ABSL_SHARED_LOCKS_REQUIRED(mu_);
  // Queues a rebuild (or runs it, without background_rebuild) if wanted.
  void MaybeRebuild() ABSL_LOCKS_EXCLUDED(mu_);
  void Rebuild() ABSL_LOCKS_EXCLUDED(mu_);
  void BackgroundLoop();

  const IndexOptions options_;
  const PrefilterSpec spec_;
  const std::unique_ptr<DescriptorStore> store_;

  // Lock order: write_mu_, then mu_; bg_mu_ is a leaf.
  Mutex write_mu_ ABSL_ACQUIRED_BEFORE(mu_);
  uint64_t persisted_anchors_generation_ ABSL_GUARDED_BY(write_mu_) = 0;

  mutable Mutex mu_;
  std::optional<DescriptorIdentity> identity_ ABSL_GUARDED_BY(mu_);
  RowTable table_ ABSL_GUARDED_BY(mu_);
  std::optional<GlobalNormaliser> norm_ ABSL_GUARDED_BY(mu_);
  uint64_t next_doc_ ABSL_GUARDED_BY(mu_) = 0;
  std::shared_ptr<const Prefilter> prefilter_ ABSL_GUARDED_BY(mu_);
  // Documents written after prefilter_'s cut, ascending.
  std::vector<uint64_t> pending_ ABSL_GUARDED_BY(mu_);
  // prefilter_ points whose document left the table.
  size_t prefilter_dead_ ABSL_GUARDED_BY(mu_) = 0;
  // While a build runs: its cut and the points it holds that died since.
  std::optional<uint64_t> building_cut_ ABSL_GUARDED_BY(mu_);
  size_t building_dead_ ABSL_GUARDED_BY(mu_) = 0;
  uint64_t builds_ ABSL_GUARDED_BY(mu_) = 0;
  double last_build_seconds_ ABSL_GUARDED_BY(mu_) = 0;
  absl::Status last_build_status_ ABSL_GUARDED_BY(mu_);

  Mutex bg_mu_;
  CondVar bg_cv_;
  bool stop_ ABSL_GUARDED_BY(bg_mu_) = false;
  bool rebuild_requested_ ABSL_GUARDED_BY(bg_mu_) = false;
  bool rebuilding_ ABSL_GUARDED_BY(bg_mu_) = false;
  std::thread background_;
};

}  // namespace radish::index

#endif  // RADISH_INDEX_INDEX_H_
