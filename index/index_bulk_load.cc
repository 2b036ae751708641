// Bulk loads (bulk_load.h): Index::Impl's part (index_impl.h) and BulkLoad.
#include <utility>

#include "absl/strings/str_cat.h"
#include "index/bulk_load.h"
#include "index/error_reason.h"
#include "index/index_impl.h"

namespace radish::index {
namespace {

// Store meta: "loading" from a load's first stored batch until its Commit,
// "" after.
constexpr absl::string_view kBulkLoadKey = "index.bulk_load";
constexpr absl::string_view kLoading = "loading";

}  // namespace

absl::Status Index::Impl::CheckNotLoading(absl::string_view what) const {
  if (!loading_.load(std::memory_order_acquire)) return absl::OkStatus();
  return WithErrorReason(
      ErrorReason::kBulkLoadInProgress,
      absl::UnavailableError(absl::StrCat(
          "a bulk load is in progress (", loaded_.load(), " records so far); ",
          what, " waits until it commits: try again then")));
}

absl::Status Index::Impl::RecomputeInto(GlobalNormaliser* next) const {
  return backend_->Read([&](const BackendView& view) {
    next->Recompute(view.rows());
    return absl::OkStatus();
  });
}

absl::Status Index::Impl::FinishInterruptedLoad() {
  std::optional<std::string> mark = backend_->GetMeta(kBulkLoadKey);
  if (!mark || mark->empty()) return absl::OkStatus();
  std::optional<DescriptorIdentity> identity = LockedIdentity();
  std::optional<GlobalNormaliser> next;
  if (identity) {
    next.emplace(options_.normaliser, identity->g_size, identity->l_size,
                 identity->metric);
    if (absl::Status s = RecomputeInto(&*next); !s.ok()) return s;
    // The recomputed anchors are not persisted yet: Commit writes them.
    persisted_anchors_generation_ = 0;
  }
  WriteBatch wb;
  wb.meta.emplace_back(kBulkLoadKey, "");
  if (absl::Status s = Commit(std::move(wb), next); !s.ok()) return s;
  interrupted_load_finished_ = true;
  return absl::OkStatus();
}

absl::Status Index::Impl::StartBulkLoad() {
  MutexLock w(&write_mu_);
  if (absl::Status s = CheckNotLoading("another bulk load"); !s.ok()) {
    return s;
  }
  loaded_.store(0);
  load_marked_ = false;
  backend_->HoldCandidateSource(true);
  loading_.store(true, std::memory_order_release);
  return absl::OkStatus();
}

absl::StatusOr<std::vector<RefusedRecord>> Index::Impl::BulkAdd(
    std::vector<DescriptorRecord> batch, bool upsert,
    absl::flat_hash_set<std::string>* seen) {
  if (batch.size() > options_.max_batch) {
    return absl::InvalidArgumentError(
        absl::StrCat("a batch of ", batch.size(),
                     " items exceeds the limit of ", options_.max_batch));
  }
  MutexLock w(&write_mu_);
  std::vector<RefusedRecord> refused;
  std::vector<DescriptorRecord> accepted;
  accepted.reserve(batch.size());
  const std::optional<IndexProfile> profile = ProfileCopy();
  // Each record alone, against the index as it is and this load so far
  // (writers wait for write_mu_, so the rows stay as they are meanwhile).
  absl::Status s = backend_->Read([&](const BackendView& view) {
    std::optional<DescriptorIdentity> identity = view.identity();
    const bool locked = identity.has_value();
    for (DescriptorRecord& rec : batch) {
      absl::Status v = ValidateBatch(absl::MakeConstSpan(&rec, 1),
                                     identity ? &*identity : nullptr);
      if (v.ok() && !locked && profile) {
        v = radish::index::CheckProfileTakes(*profile, rec);
      }
      if (v.ok()) {
        v = CheckValues(identity.value_or(rec.descriptor.identity()),
                        rec.descriptor, absl::StrCat("item ", QuoteId(rec.id)));
      }
      if (v.ok() && seen->contains(rec.id)) {
        v = WithErrorReason(
            ErrorReason::kDuplicateId,
            absl::InvalidArgumentError(absl::StrCat(
                "id ", QuoteId(rec.id),
                " was already loaded by this bulk load; send each id once")));
      }
      if (v.ok() && !upsert && view.FindId(rec.id)) {
        v = absl::AlreadyExistsError(
            absl::StrCat("id ", QuoteId(rec.id),
                         " is already stored; load with upsert to replace it"));
      }
      if (!v.ok()) {
        refused.push_back({std::move(rec.id), std::move(v)});
        continue;
      }
      // The first record of an empty index locks the identity for the rest.
      if (!identity) identity = rec.descriptor.identity();
      seen->insert(rec.id);
      accepted.push_back(std::move(rec));
    }
    return absl::OkStatus();
  });
  if (!s.ok()) return s;
  if (accepted.empty()) return refused;
  std::optional<IndexProfile> new_profile;
  if (!profile_persisted_ && !profile && options_.profile_of_records) {
    new_profile =
        options_.profile_of_records(accepted.front().descriptor.identity());
  }
  std::vector<std::string> ids;
  ids.reserve(accepted.size());
  for (const DescriptorRecord& rec : accepted) ids.push_back(rec.id);
  WriteBatch wb;
  wb.puts = std::move(accepted);
  if (!load_marked_) wb.meta.emplace_back(kBulkLoadKey, kLoading);
  // The normalisers stay as they are until FinishBulkLoad.
  if (absl::Status c =
          Commit(std::move(wb), NormaliserCopy(), std::move(new_profile));
      !c.ok()) {
    // None of the batch was stored: its ids may come again.
    for (const std::string& id : ids) seen->erase(id);
    return c;
  }
  load_marked_ = true;
  loaded_.fetch_add(ids.size());
  return refused;
}

absl::Status Index::Impl::FinishBulkLoad() {
  MutexLock w(&write_mu_);
  if (!loading_.load()) return absl::OkStatus();
  absl::Status s = absl::OkStatus();
  if (load_marked_) {
    std::optional<DescriptorIdentity> identity = LockedIdentity();
    GlobalNormaliser next(options_.normaliser, identity->g_size,
                          identity->l_size, identity->metric);
    s = RecomputeInto(&next);
    if (s.ok()) {
      WriteBatch wb;
      wb.meta.emplace_back(kBulkLoadKey, "");
      s = Commit(std::move(wb), std::move(next));
    }
  }
  // On an error the mark stays: the next open finishes the load.
  loading_.store(false, std::memory_order_release);
  backend_->HoldCandidateSource(false);
  return s;
}

BulkLoad::~BulkLoad() { Commit().IgnoreError(); }

absl::StatusOr<std::vector<RefusedRecord>> BulkLoad::Add(
    std::vector<DescriptorRecord> batch) {
  if (committed_) {
    return absl::FailedPreconditionError("this bulk load has committed");
  }
  absl::StatusOr<std::vector<RefusedRecord>> refused =
      impl_->BulkAdd(std::move(batch), options_.upsert, &seen_);
  stored_ = seen_.size();
  return refused;
}

absl::Status BulkLoad::Commit() {
  if (committed_) return absl::OkStatus();
  committed_ = true;
  return impl_->FinishBulkLoad();
}

}  // namespace radish::index
