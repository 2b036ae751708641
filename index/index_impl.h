// Index::Impl: what the Index facade (index.h) keeps and does, apart from
// its header so that users of the index see only its API. index_impl.cc
// holds the writes, index_search.cc the searches and the context radii.
#ifndef RADISH_INDEX_INDEX_IMPL_H_
#define RADISH_INDEX_INDEX_IMPL_H_

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/container/flat_hash_set.h"
#include "absl/functional/function_ref.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/types/span.h"
#include "index/backend/vector_backend.h"
#include "index/bulk_load.h"
#include "index/context_weights.h"
#include "index/distance/normaliser.h"
#include "index/index.h"
#include "index/ranker.h"
#include "index/search/context.h"
#include "index/search/context_cache.h"
#include "index/search/pose_group.h"
#include "index/sync.h"

namespace radish::index {

class Index::Impl {
 public:
  // Over a LocalBackend of `store` that shares the index's pose groups.
  static absl::StatusOr<std::unique_ptr<Impl>> Create(
      std::unique_ptr<DescriptorStore> store, const IndexOptions& options);
  static absl::StatusOr<std::unique_ptr<Impl>> CreateWithBackend(
      std::unique_ptr<VectorBackend> backend, const IndexOptions& options);
  ~Impl();

  absl::Status Upsert(std::vector<DescriptorRecord> batch);
  absl::Status Delete(std::vector<std::string> ids);
  absl::Status RecomputeNormalisers();
  absl::Status SetProfile(const IndexProfile& profile);
  absl::StatusOr<DescriptorRecord> Get(absl::string_view id) const;
  absl::StatusOr<std::vector<DescriptorRecord>> List(absl::string_view after,
                                                     size_t limit) const;
  // A query in one or more poses (one descriptor is a list of one), each
  // validated and identity-checked; ranked as Rank() does (ranker.h).
  absl::StatusOr<std::vector<SearchResult>> Search(
      absl::Span<const Descriptor> poses, const SearchOptions& options) const;
  absl::StatusOr<std::vector<SearchResult>> SearchById(
      absl::string_view id, const SearchOptions& options) const;
  absl::Status Compact() { return backend_->Compact(); }
  IndexStats Stats() const;
  std::optional<IndexProfile> ProfileCopy() const;

  // Bulk loads (bulk_load.h; index_bulk_load.cc). StartBulkLoad marks one
  // as running; BulkAdd stores what passes its checks of `batch`, recording
  // the stored ids in *seen; FinishBulkLoad ends it.
  absl::Status StartBulkLoad();
  absl::StatusOr<std::vector<RefusedRecord>> BulkAdd(
      std::vector<DescriptorRecord> batch, bool upsert,
      absl::flat_hash_set<std::string>* seen);
  absl::Status FinishBulkLoad();
  // The identity the backend's rows are locked to, if any.
  std::optional<DescriptorIdentity> LockedIdentity() const;

 private:
  friend class IndexTesting;

  // What depends on the locked identity alone, made once (index_impl.cc):
  // its pose group (shared with the backend, which keys its rows by it) and
  // its value bounds.
  template <typename T>
  class PerIdentity;
  using PoseGroups = PerIdentity<PoseGroup>;
  using Bounds = PerIdentity<ValueBounds>;
  // The pose group IndexOptions::pose_permutations gives an identity; null
  // when there are none or PoseGroup::Create refuses them.
  static std::shared_ptr<PoseGroups> MakePoseGroups(const IndexOptions& o);
  // IndexOptions::value_bounds of an identity; null when there are none or
  // they do not have the row's length.
  static std::unique_ptr<Bounds> MakeBounds(const IndexOptions& o);

  Impl(std::unique_ptr<VectorBackend> backend, const IndexOptions& options,
       std::shared_ptr<PoseGroups> pose_groups);
  static absl::StatusOr<std::unique_ptr<Impl>> CreateWith(
      std::unique_ptr<VectorBackend> backend, const IndexOptions& options,
      std::shared_ptr<PoseGroups> pose_groups);
  absl::Status Load();

  // The row [G | L] the kernels read.
  static std::vector<float> RowOf(const Descriptor& d);
  // The bounds of the locked identity `identity`, if any.
  absl::Status CheckValues(const DescriptorIdentity& identity,
                           const Descriptor& d, absl::string_view what) const;
  absl::Status ValidateSearch(const SearchOptions& o) const;
  // `rank`'s results over a view of the backend.
  absl::StatusOr<std::vector<SearchResult>> ReadRanked(
      absl::FunctionRef<
          absl::StatusOr<std::vector<SearchResult>>(const BackendView&)>
          rank) const;
  // Ranks `query` (rows of `view`'s identity) over `view`.
  absl::StatusOr<std::vector<SearchResult>> Ranked(
      const BackendView& view, const RankQuery& query,
      const SearchOptions& options) const;
  // How hard the radii search for neighbours (IndexOptions).
  NeighbourSearch ContextSearch() const;
  // Threads computing radii over `work_units` chunks.
  size_t ContextThreads(size_t work_units) const;
  // Every row's neighbourhood in `view` for `key` under the weighted
  // normalisers `m`, on ContextThreads() threads sharing the caller's view.
  absl::StatusOr<ContextTable> ComputeContextOver(const BackendView& view,
                                                  ContextKey key,
                                                  const Normalisers& m) const;
  // The background computation of every radius: reading the backend a
  // chunk of items at a time so writers are not held up for the whole pass.
  absl::StatusOr<ContextTable> ComputeContextInChunks(
      ContextKey key, const std::atomic<bool>& stop) const;
  // What one write changes in `table` (search/context_cache.h).
  absl::StatusOr<ContextChanges> ApplyContextWrite(
      const ContextTable& table, const ContextWrite& write) const;
  // The context writes of `batch` (old rows of replaced and deleted items),
  // read before it is committed; empty when no radii would use them.
  std::vector<ContextWrite> ContextWritesOf(const WriteBatch& batch) const;
  // The poses of `identity`'s rows (IndexOptions::pose_permutations), made
  // once; null when its records compare as they are.
  std::shared_ptr<const PoseGroup> PosesOf(
      const DescriptorIdentity& identity) const;

  // Writes `batch` with the normaliser state `next` (only what changed of
  // it) and makes `next` the current state; with `profile`, that becomes the
  // index's profile in the same write (and an unwritten one is written).
  absl::Status Commit(WriteBatch batch, std::optional<GlobalNormaliser> next,
                      std::optional<IndexProfile> profile = std::nullopt)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(write_mu_);
  // FailedPrecondition (IDENTITY_MISMATCH) unless the profile `profile_`
  // takes every record of `batch`: before the identity is locked it is
  // what the records must match.
  absl::Status CheckProfileTakes(
      absl::Span<const DescriptorRecord> batch) const;
  // Unavailable while a bulk load runs, naming `what` was refused.
  absl::Status CheckNotLoading(absl::string_view what) const;
  // Opening found the loading mark (bulk_load.h): the normalisers over every
  // stored row, durably, and the mark cleared.
  absl::Status FinishInterruptedLoad() ABSL_EXCLUSIVE_LOCKS_REQUIRED(write_mu_);
  // `next` recomputed over the backend's rows.
  absl::Status RecomputeInto(GlobalNormaliser* next) const;
  // A copy of the normaliser state (nullopt before the first item).
  std::optional<GlobalNormaliser> NormaliserCopy() const;

  const IndexOptions options_;
  const std::unique_ptr<VectorBackend> backend_;

  // Lock order: write_mu_, then the backend's locks; norm_mu_ is a leaf.
  Mutex write_mu_;
  uint64_t persisted_anchors_generation_ ABSL_GUARDED_BY(write_mu_) = 0;
  // Whether profile_ is in the store's meta yet: one derived on loading an
  // index filled before profiles existed is written with the next write.
  bool profile_persisted_ ABSL_GUARDED_BY(write_mu_) = false;

  // Written only with write_mu_ held too; a leaf.
  mutable Mutex profile_mu_;
  std::optional<IndexProfile> profile_ ABSL_GUARDED_BY(profile_mu_);

  // Written only with write_mu_ held too. Searches take the normalisers
  // from the backend's view, published with its rows.
  mutable Mutex norm_mu_;
  std::optional<GlobalNormaliser> norm_ ABSL_GUARDED_BY(norm_mu_);

  const std::shared_ptr<PoseGroups> pose_groups_;
  const std::unique_ptr<Bounds> bounds_;

  // A bulk load runs; read lock-free by searches, set with write_mu_ held.
  std::atomic<bool> loading_{false};
  std::atomic<uint64_t> loaded_{0};  // records the running load stored
  // The loading mark is in the store (bulk_load.h).
  bool load_marked_ ABSL_GUARDED_BY(write_mu_) = false;
  bool interrupted_load_finished_ = false;  // set by Load() only

  // Bumped after every write; context radii computed before are stale.
  std::atomic<uint64_t> generation_{0};
  // Made from the radii context_ publishes: declared before it.
  ContextWeights context_weights_;
  // Declared after backend_: destroyed (its thread joined) first.
  std::unique_ptr<ContextCache> context_;
};

}  // namespace radish::index

#endif  // RADISH_INDEX_INDEX_IMPL_H_
