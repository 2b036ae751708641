// LocalBackend: the one-node VectorBackend (vector_backend.h). It owns a
// DescriptorStore (the durable truth), an in-memory RowTable of the live
// descriptors and a pre-filter (CandidateSource) rebuilt in the background.
//
// Proposals: the pre-filter proposes `count` items in the scaled L1 space of
// its build, and items written after that build (at most a few percent of
// the set) are added to them. Small sets and a set whose pre-filter is not
// built yet get no proposal (the Index scans exactly).
//
// Memory: the RowTable holds the only in-memory copy of the rows. The
// pre-filter does not copy them: it is built over a frozen view that shares
// the table's chunks (row_table.h) and searches raw rows (or keys, below) in
// the weighted L1
// space w_g L1(G) + w_l L1(L), w_c = 1 / (n_c M_c) with the normalisers of
// its build (flann_prefilter.h), which is the scaled L1 space without a
// scaled copy. A write to a row the view still shares copies that row's chunk
// first, so until the next build, deletes and replacements can cost up to one
// extra chunk (1024 rows) each. A rescale therefore costs no copy: the next
// build uses the new weights; it is wanted once either normaliser moved by
// more than 25 % since the build.
//
// The pre-filter is immutable once built; rebuilding freezes the table's
// rows under the writer lock (no copy: a few pointers per 1024 rows and the
// document numbers), builds without locks, and swaps the new one in, so no
// read ever races FLANN and no write waits for a build.
//
// Bulk loads hold the pre-filter (HoldCandidateSource): their writes only
// append rows, and releasing it builds the pre-filter once over all of them.
//
// Pose groups: when `pose_group` gives the identity a group, the table keeps
// every row as its pose-invariant key (search/pose_group.h) and its orbit
// ranks (search/orbit_ranks.h), from which it rebuilds the row exactly, and
// the pre-filter is built over the keys, so one proposal serves every pose
// of a query. That costs no second copy: 4 dim + (moving coordinates) bytes
// a row instead of 4 dim for the row alone.
//
// Thread-safe (vector_backend.h).
#ifndef RADISH_INDEX_BACKEND_LOCAL_BACKEND_H_
#define RADISH_INDEX_BACKEND_LOCAL_BACKEND_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/statusor.h"
#include "index/backend/local_backend_options.h"
#include "index/backend/vector_backend.h"
#include "index/background_task.h"
#include "index/search/candidate_source.h"
#include "index/search/factory.h"
#include "index/search/pose_group.h"
#include "index/search/row_table.h"
#include "index/storage/store.h"
#include "index/sync.h"

namespace radish::index {

// The pose group of an identity's records, or null (none).
using PoseGroupOf =
    std::function<std::shared_ptr<const PoseGroup>(const DescriptorIdentity&)>;

class LocalBackend final : public VectorBackend {
 public:
  // Loads every record `store` holds. No pre-filter is built before the
  // first Rescale or Write says which normalisers scale its space.
  // `pose_group` may be null: records compare as they are.
  static absl::StatusOr<std::unique_ptr<LocalBackend>> Create(
      std::unique_ptr<DescriptorStore> store,
      const LocalBackendOptions& options, PoseGroupOf pose_group);
  ~LocalBackend() override;

  std::optional<std::string> GetMeta(absl::string_view key) const override {
    return store_->GetMeta(key);
  }
  absl::Status Write(WriteBatch batch, Normalisers normalisers) override;
  void Rescale(Normalisers normalisers) override;
  void HoldCandidateSource(bool hold) override;
  absl::StatusOr<DescriptorRecord> Get(absl::string_view id) const override {
    return store_->Get(id);
  }
  absl::Status ScanAfter(
      absl::string_view after,
      absl::FunctionRef<absl::Status(const DescriptorRecord&)> fn)
      const override {
    return store_->ScanAfter(after, fn);
  }
  absl::Status Read(
      absl::FunctionRef<absl::Status(const BackendView&)> fn) const override;
  BackendStats Stats() const override;
  absl::Status Compact() override { return store_->Compact(); }
  void WaitForIdleForTesting() override;

 private:
  struct Prefilter;
  class View;

  LocalBackend(std::unique_ptr<DescriptorStore> store,
               const LocalBackendOptions& options, PoseGroupOf pose_group,
               PrefilterSpec spec);
  absl::Status Load();
  // Locks the identity: the table's layout and the pose group (GroupOf's).
  void SetIdentity(const DescriptorIdentity& identity,
                   std::shared_ptr<const PoseGroup> group)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // pose_group_'s group for `identity`; null when none, not of the
  // identity's row length, or with an orbit too large for one-byte ranks
  // (search/orbit_ranks.h; the Index still ranks in every pose, and the
  // pre-filter proposes for each pose of a query).
  std::shared_ptr<const PoseGroup> GroupOf(
      const DescriptorIdentity& identity) const;
  bool RebuildWanted() const ABSL_SHARED_LOCKS_REQUIRED(mu_);
  // The spec a build uses: spec_ with its automatic choices made for this
  // table (pivot_bits by whether the table is keyed).
  PrefilterSpec BuiltSpec() const ABSL_SHARED_LOCKS_REQUIRED(mu_);
  // Removes `id`'s row if present, counting a point a pre-filter loses.
  void RemoveRow(absl::string_view id) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // Queues a rebuild (or runs it, without background_rebuild) if wanted.
  void MaybeRebuild() ABSL_LOCKS_EXCLUDED(mu_);
  void Rebuild() ABSL_LOCKS_EXCLUDED(mu_);
  // Rebuild(), then whether writes during it already call for the next one.
  bool RebuildAndAskAgain() ABSL_LOCKS_EXCLUDED(mu_);

  const LocalBackendOptions options_;
  const PoseGroupOf pose_group_;
  const PrefilterSpec spec_;
  const std::unique_ptr<DescriptorStore> store_;

  // Lock order: write_mu_, then mu_.
  Mutex write_mu_ ABSL_ACQUIRED_BEFORE(mu_);

  mutable Mutex mu_;
  std::optional<DescriptorIdentity> identity_ ABSL_GUARDED_BY(mu_);
  // The identity's pose group; the table is keyed when set.
  std::shared_ptr<const PoseGroup> group_ ABSL_GUARDED_BY(mu_);
  RowTable table_ ABSL_GUARDED_BY(mu_);
  // The normalisers of the last Write or Rescale; nullopt before either.
  std::optional<Normalisers> scale_ ABSL_GUARDED_BY(mu_);
  // No rebuild is wanted while held (HoldCandidateSource).
  bool held_ ABSL_GUARDED_BY(mu_) = false;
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

  // Runs the rebuilds; null without background_rebuild.
  std::unique_ptr<BackgroundTask> rebuilds_;
};

}  // namespace radish::index

#endif  // RADISH_INDEX_BACKEND_LOCAL_BACKEND_H_
