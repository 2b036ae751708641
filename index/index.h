// Index: the radish index library's facade. It keeps what is radish's own:
// the API, request and batch validation, the identity lock check, the global
// normalisers, and the exact ranking. Where the vectors live and how
// candidates are proposed is behind a VectorBackend (backend/vector_backend.h):
// by default a LocalBackend (backend/local_backend.h: a DescriptorStore, an
// in-memory RowTable and a FLANN pre-filter rebuilt in the background).
//
// Search: under `global` normalisation with the hybrid component, the
// backend proposes k * candidate_factor items in the scaled L1 space (plus
// any its candidate source has not indexed yet), and everything is re-ranked
// by the exact hybrid distance with the current normalisers. `exact`, the
// `global` and `local` components, per-query normalisation (which needs every
// distance anyway), and a backend with no proposal (small sets, a pre-filter
// not built yet) scan exactly.
//
// Writes: Upsert and Delete validate the whole batch first (a bad batch
// changes nothing), compute the new normaliser state, and hand batch and
// state to the backend as one atomic, durable write, which then becomes
// visible to searches at once with the new normalisers. They return once
// durable. Searches never wait for an fsync; they wait only for the short
// in-memory apply step.
//
// Bulk loads (bulk_load.h): large durable batches, the normalisers and the
// pre-filter computed once at the end; searches and other writes are
// Unavailable while one runs.
//
// Thread-safe: any number of searches, reads and writers at once (writers
// run one at a time).
//
// This header is the API only; the work is Index::Impl's (index_impl.h),
// the ranking ranker.h's, and test hooks are in index_testing.h.
#ifndef RADISH_INDEX_INDEX_H_
#define RADISH_INDEX_INDEX_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "index/backend/local_backend_options.h"
#include "index/backend/vector_backend.h"
#include "index/descriptor_record.h"
#include "index/distance/metric.h"
#include "index/distance/normaliser.h"
#include "index/index_profile.h"
#include "index/search/search_options.h"
#include "index/storage/log_store_options.h"
#include "index/storage/store.h"

namespace radish::index {

class BulkLoad;  // bulk_load.h
struct BulkLoadOptions;

struct IndexOptions {
  // The LocalBackend's options, which Open and Create hand it as they are.
  // background_rebuild also refreshes context radii in the background, over
  // any backend.
  LocalBackendOptions backend;
  GlobalNormaliserOptions normaliser;
  // Request limits.
  int max_k = 10000;
  int max_candidate_factor = 1000;
  int max_context_k = 1000;
  // Contextual ranking: sets up to this many items recompute stale radii
  // inside the search that finds them stale (300 items: ~50 ms; 2000: ~2 s
  // exactly); larger sets refresh them in the background (with
  // background_rebuild) and rank with the previous ones meanwhile.
  size_t context_sync_max_items = 2000;
  // Threads that compute the radii (one search per item, each reading a
  // chunk of items at a time); 0: one per core.
  int context_threads = 0;
  // How hard each radius searches for its item's k nearest neighbours: the
  // pre-filter proposes (k + 1) * context_candidate_factor items with
  // context_checks (0: the pre-filter's own), each scored exactly. Radii
  // are means of k distances, so they tolerate a lighter search than
  // results do (docs/performance.md "Context radii at scale").
  int context_checks = 256;
  int context_candidate_factor = 2;
  // A search's effort where it leaves SearchOptions::checks and
  // candidate_factor at 0: plain ranking proposes k * candidate_factor with
  // the pre-filter's own checks; contextual ranking proposes in its own
  // order (index/context_weights.h) and must reach items sparse
  // neighbourhoods lift from further out, so it looks further: at 1M
  // items of the default record, 1,536 checks and 16 x (k + context_k)
  // proposals gave recall@10 0.992 (p50 3.9 to 5.4 ms with rows fetched
  // ahead), the pre-filter's 1,024 and 8 x 0.983 (docs/performance.md
  // "Proposing in the contextual order", "Fetching rows ahead").
  int candidate_factor = 8;
  int contextual_checks = 1536;
  int contextual_candidate_factor = 16;
  size_t max_batch = 100000;
  // Poses (docs/retrieval.md "Pose group"): for a record identity, the
  // permutations of its row [G | L], identity first, under which two records
  // compare by the minimum of their distances; none (empty, or unset) for
  // records compared as they are. Every search, by descriptor or by id, and
  // every context radius then takes that minimum; the pre-filter indexes
  // pose-invariant keys, which also bound the minimum from below so exact
  // ranking skips most rows (search/pose_group.h). The index service
  // supplies them from the descriptor library (RecordPosePermutations). A
  // list PoseGroup::Create refuses (fewer than two permutations, another
  // length than the row, not a permutation, or mixing G and L) is ignored
  // whole.
  std::function<std::vector<std::vector<uint32_t>>(const DescriptorIdentity&)>
      pose_permutations;
  // Value ranges (docs/operations.md "Bad input"): for a record identity,
  // the largest value each entry of [G | L] can hold (all >= 0); a record
  // or query outside them is InvalidArgument and changes nothing. Unset, or
  // nullopt, or bounds of another length than the row: any finite value.
  // The index service supplies them from the descriptor library
  // (HybridValueBounds).
  std::function<std::optional<ValueBounds>(const DescriptorIdentity&)>
      value_bounds;
  // The profile (index_profile.h) an index without one takes from its first
  // records' identity, stored in the same write. Unset, or nullopt: it has
  // none until SetProfile. The index service supplies the named profile of
  // that identity (record/profile.h), else a "custom" one.
  std::function<std::optional<IndexProfile>(const DescriptorIdentity&)>
      profile_of_records;
  // For Open(dir): the log store's options.
  LogStoreOptions store;
};

// `o` with the effort it leaves at 0 (checks, candidate_factor) filled in
// from `index` for its ranking (IndexOptions::candidate_factor): what a
// search with `o` proposes with. checks stays 0 for plain ranking (the
// pre-filter's own).
SearchOptions WithDefaultEffort(SearchOptions o, const IndexOptions& index);

struct IndexStats {
  uint64_t count = 0;
  std::optional<DescriptorIdentity> identity;
  Normalisers normalisers;  // global M_g, M_l
  bool normaliser_approximate = false;
  bool normaliser_stale = false;
  size_t normaliser_anchors = 0;
  // Context radii (search/context_cache.h): items with one; writes not yet
  // reflected in them; whether a whole recomputation is queued or running;
  // whether they were measured under other normalisers than the current
  // ones (a recomputation is due); whole recomputations so far and the
  // last one's duration.
  uint64_t context_radii = 0;
  uint64_t context_pending_writes = 0;
  bool context_recomputing = false;
  bool context_normalisers_differ = false;
  uint64_t context_recomputations = 0;
  double context_last_recompute_seconds = 0;
  std::optional<IndexProfile> profile;  // nullopt until set or first filled
  BackendStats backend;                 // the pre-filter, memory and the store
  // A bulk load (bulk_load.h) is in progress, and the records it stored.
  bool bulk_loading = false;
  uint64_t bulk_loaded = 0;
  // Opening found a bulk load a crash interrupted and finished it.
  bool interrupted_load_finished = false;
};

class Index {
 public:
  // A durable index in `dir` (created if missing) over a LogStore.
  static absl::StatusOr<std::unique_ptr<Index>> Open(
      const std::string& dir, const IndexOptions& options = {});
  // An index over any store (e.g. NewMemoryStore()), loading what it holds,
  // with a LocalBackend.
  static absl::StatusOr<std::unique_ptr<Index>> Create(
      std::unique_ptr<DescriptorStore> store, const IndexOptions& options = {});
  // An index over any backend. Of `options.backend` only background_rebuild
  // is read (for the context radii); `options.store` is not used.
  static absl::StatusOr<std::unique_ptr<Index>> CreateWithBackend(
      std::unique_ptr<VectorBackend> backend, const IndexOptions& options = {});
  ~Index();

  // Inserts or replaces every record; all or nothing; durable on OK.
  absl::Status Upsert(std::vector<DescriptorRecord> batch);
  // Deletes every id; NotFound (and nothing deleted) if one is unknown.
  absl::Status Delete(std::vector<std::string> ids);
  absl::StatusOr<DescriptorRecord> Get(absl::string_view id) const;
  // A page of a scroll through the index: up to `limit` (>= 1) stored
  // records in id order whose ids sort after `after` ("": from the first).
  // The next page starts after the last id returned; fewer than `limit`
  // means the end. Writes between pages show in the pages after them.
  absl::StatusOr<std::vector<DescriptorRecord>> List(absl::string_view after,
                                                     size_t limit) const;

  absl::StatusOr<std::vector<SearchResult>> Search(
      const Descriptor& query, const SearchOptions& options) const;
  // Pose-tolerant search (docs/retrieval.md): the query described in several
  // poses, each validated and identity-checked like a query. An item's
  // distance is the minimum over the poses (d_g, d_l reported are the
  // minimising pose's); the pre-filter proposes with every pose (union),
  // or, with a record pose group, once per pose in key space.
  // Under per-query normalisation M_c is the maximum of d_c over all poses
  // and items. One pose is exactly Search(poses[0]); none is InvalidArgument.
  absl::StatusOr<std::vector<SearchResult>> Search(
      const std::vector<Descriptor>& poses, const SearchOptions& options) const;
  // Searches with a stored item's descriptor; the item itself is included
  // (at distance 0 unless ties put equal items first).
  absl::StatusOr<std::vector<SearchResult>> SearchById(
      absl::string_view id, const SearchOptions& options) const;

  // Gives the index its profile, durably: OK when it has that one already,
  // or none and holds no records of another identity; then only records the
  // profile takes are accepted. FailedPrecondition (IDENTITY_MISMATCH)
  // naming both when it has another profile or other records: a profile is
  // the index's for life. InvalidArgument for an invalid profile.
  absl::Status SetProfile(const IndexProfile& profile);

  // Starts a bulk load (bulk_load.h): Unavailable while another runs.
  // Searches and other writes are refused until its Commit.
  absl::StatusOr<std::unique_ptr<BulkLoad>> StartBulkLoad(
      const BulkLoadOptions& options);

  // Recomputes the global normalisers from scratch (clears `stale`).
  absl::Status RecomputeNormalisers();
  absl::Status Compact();
  IndexStats Stats() const;
  // Stats().profile alone, without gathering the rest.
  std::optional<IndexProfile> Profile() const;

 private:
  friend class IndexTesting;
  friend class BulkLoad;
  class Impl;  // index_impl.h

  explicit Index(std::unique_ptr<Impl> impl);

  const std::unique_ptr<Impl> impl_;
};

}  // namespace radish::index

#endif  // RADISH_INDEX_INDEX_H_
