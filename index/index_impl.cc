// Index::Impl (index_impl.h): creation, writes and what they share with
// searches; the searches are in index_search.cc.
#include "index/index_impl.h"

#include <algorithm>
#include <functional>
#include <utility>

#include "absl/container/flat_hash_set.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "index/backend/local_backend.h"
#include "index/error_reason.h"

namespace radish::index {
namespace {

constexpr absl::string_view kMaximaKey = "normaliser.maxima";
constexpr absl::string_view kAnchorsKey = "normaliser.anchors";
constexpr absl::string_view kProfileKey = "index.profile";

}  // namespace

// A T made from the last identity asked for (the locked one: an index holds
// one), at most once per identity; null where `make` gives none.
template <typename T>
class Index::Impl::PerIdentity {
 public:
  using Make =
      std::function<std::shared_ptr<const T>(const DescriptorIdentity&)>;
  explicit PerIdentity(Make make) : make_(std::move(make)) {}

  std::shared_ptr<const T> Get(const DescriptorIdentity& identity) {
    {
      // Every search asks; the identity changes at most when the index is
      // first filled, so readers share the lock.
      ReaderMutexLock lock(&mu_);
      if (identity_ == identity) return value_;
    }
    MutexLock lock(&mu_);
    if (identity_ != identity) {
      value_ = make_(identity);
      identity_ = identity;
    }
    return value_;
  }

 private:
  const Make make_;
  Mutex mu_;
  std::optional<DescriptorIdentity> identity_ ABSL_GUARDED_BY(mu_);
  std::shared_ptr<const T> value_ ABSL_GUARDED_BY(mu_);
};

std::shared_ptr<Index::Impl::PoseGroups> Index::Impl::MakePoseGroups(
    const IndexOptions& o) {
  return std::make_shared<PoseGroups>(
      [f = o.pose_permutations](const DescriptorIdentity& identity)
          -> std::shared_ptr<const PoseGroup> {
        if (!f) return nullptr;
        absl::StatusOr<std::shared_ptr<const PoseGroup>> group =
            PoseGroup::Create(f(identity), identity.g_size, identity.l_size);
        return group.ok() ? *std::move(group) : nullptr;
      });
}

std::unique_ptr<Index::Impl::Bounds> Index::Impl::MakeBounds(
    const IndexOptions& o) {
  return std::make_unique<Bounds>([f = o.value_bounds](
                                      const DescriptorIdentity& identity)
                                      -> std::shared_ptr<const ValueBounds> {
    if (!f) return nullptr;
    std::optional<ValueBounds> bounds = f(identity);
    if (!bounds || bounds->upper.size() != identity.g_size + identity.l_size) {
      return nullptr;
    }
    return std::make_shared<const ValueBounds>(*std::move(bounds));
  });
}

Index::Impl::Impl(std::unique_ptr<VectorBackend> backend,
                  const IndexOptions& options,
                  std::shared_ptr<PoseGroups> pose_groups)
    : options_(options),
      backend_(std::move(backend)),
      pose_groups_(std::move(pose_groups)),
      bounds_(MakeBounds(options)),
      context_(std::make_unique<ContextCache>(
          options.context_sync_max_items, options.backend.background_rebuild,
          ContextCache::Hooks{
              [this](ContextKey key, const std::atomic<bool>& stop) {
                return ComputeContextInChunks(key, stop);
              },
              [this](const ContextTable& table, const ContextWrite& write) {
                return ApplyContextWrite(table, write);
              },
              [this](const ContextTable& table) {
                // So that no search waits for the proposal weights.
                backend_
                    ->Read([&](const BackendView& view) {
                      context_weights_.For(view, table);
                      return absl::OkStatus();
                    })
                    .IgnoreError();
              }})) {}

absl::StatusOr<std::unique_ptr<Index::Impl>> Index::Impl::Create(
    std::unique_ptr<DescriptorStore> store, const IndexOptions& options) {
  std::shared_ptr<PoseGroups> pose_groups = MakePoseGroups(options);
  absl::StatusOr<std::unique_ptr<LocalBackend>> backend =
      LocalBackend::Create(std::move(store), options.backend,
                           [pose_groups](const DescriptorIdentity& identity) {
                             return pose_groups->Get(identity);
                           });
  if (!backend.ok()) return backend.status();
  return CreateWith(*std::move(backend), options, std::move(pose_groups));
}

absl::StatusOr<std::unique_ptr<Index::Impl>> Index::Impl::CreateWithBackend(
    std::unique_ptr<VectorBackend> backend, const IndexOptions& options) {
  return CreateWith(std::move(backend), options, MakePoseGroups(options));
}

absl::StatusOr<std::unique_ptr<Index::Impl>> Index::Impl::CreateWith(
    std::unique_ptr<VectorBackend> backend, const IndexOptions& options,
    std::shared_ptr<PoseGroups> pose_groups) {
  if (backend == nullptr) return absl::InvalidArgumentError("no backend");
  std::unique_ptr<Impl> impl(
      new Impl(std::move(backend), options, std::move(pose_groups)));
  if (absl::Status s = impl->Load(); !s.ok()) return s;
  return impl;
}

// The backend's destructor stops its own background work.
Index::Impl::~Impl() = default;

absl::Status Index::Impl::Load() {
  MutexLock w(&write_mu_);
  std::optional<GlobalNormaliser> norm;
  absl::Status s = backend_->Read([&](const BackendView& view) {
    if (!view.identity()) return absl::OkStatus();
    norm.emplace(options_.normaliser, view.identity()->g_size,
                 view.identity()->l_size, view.identity()->metric);
    std::optional<std::string> maxima = backend_->GetMeta(kMaximaKey);
    if (!maxima) {
      norm->Recompute(view.rows());
      return absl::OkStatus();
    }
    std::optional<std::string> anchors = backend_->GetMeta(kAnchorsKey);
    return norm->Decode(*maxima, anchors.value_or(""));
  });
  if (!s.ok()) return s;
  std::optional<IndexProfile> profile;
  if (std::optional<std::string> stored = backend_->GetMeta(kProfileKey)) {
    absl::StatusOr<IndexProfile> decoded = DecodeProfile(*stored);
    if (!decoded.ok()) return decoded.status();
    profile = *std::move(decoded);
    profile_persisted_ = true;
  } else if (norm && options_.profile_of_records) {
    // Filled before profiles existed: the profile of its records, written
    // with the next write.
    if (std::optional<DescriptorIdentity> identity = LockedIdentity()) {
      profile = options_.profile_of_records(*identity);
    }
  }
  {
    MutexLock l(&profile_mu_);
    profile_ = std::move(profile);
  }
  if (norm) {
    persisted_anchors_generation_ = norm->anchors_generation();
    const Normalisers m = norm->value();
    {
      MutexLock l(&norm_mu_);
      norm_ = std::move(norm);
    }
    // The backend's candidate space follows the loaded normalisers.
    backend_->Rescale(m);
  }
  return FinishInterruptedLoad();
}

std::optional<GlobalNormaliser> Index::Impl::NormaliserCopy() const {
  ReaderMutexLock r(&norm_mu_);
  return norm_;
}

std::optional<DescriptorIdentity> Index::Impl::LockedIdentity() const {
  std::optional<DescriptorIdentity> identity;
  backend_
      ->Read([&](const BackendView& view) {
        identity = view.identity();
        return absl::OkStatus();
      })
      .IgnoreError();
  return identity;
}

std::optional<IndexProfile> Index::Impl::ProfileCopy() const {
  ReaderMutexLock r(&profile_mu_);
  return profile_;
}

absl::Status Index::Impl::Commit(WriteBatch batch,
                                 std::optional<GlobalNormaliser> next,
                                 std::optional<IndexProfile> profile) {
  if (next) {
    batch.meta.emplace_back(kMaximaKey, next->EncodeMaxima());
    if (next->anchors_generation() != persisted_anchors_generation_) {
      batch.meta.emplace_back(kAnchorsKey, next->EncodeAnchors());
    }
  }
  if (!profile && !profile_persisted_) profile = ProfileCopy();
  if (profile) batch.meta.emplace_back(kProfileKey, EncodeProfile(*profile));
  std::vector<ContextWrite> context_writes;
  if (next) context_writes = ContextWritesOf(batch);
  if (absl::Status s = backend_->Write(std::move(batch),
                                       next ? next->value() : Normalisers{});
      !s.ok()) {
    return s;
  }
  if (profile) {
    profile_persisted_ = true;
    MutexLock l(&profile_mu_);
    profile_ = std::move(profile);
  }
  if (!next) return absl::OkStatus();
  persisted_anchors_generation_ = next->anchors_generation();
  {
    MutexLock l(&norm_mu_);
    norm_ = std::move(next);
  }
  // Noted before the generation moves, so no search sees a generation whose
  // writes the radii do not know of.
  context_->NoteWrites(std::move(context_writes),
                       generation_.load(std::memory_order_relaxed) + 1);
  generation_.fetch_add(1, std::memory_order_release);
  return absl::OkStatus();
}

std::vector<ContextWrite> Index::Impl::ContextWritesOf(
    const WriteBatch& batch) const {
  std::vector<ContextWrite> writes;
  if (!context_->tracking()) return writes;
  backend_
      ->Read([&](const BackendView& view) {
        const size_t dim =
            view.identity() ? view.identity()->g_size + view.identity()->l_size
                            : 0;
        auto old_row = [&](absl::string_view id) {
          std::optional<size_t> r = view.FindId(id);
          return r ? RowCopy(view.rows(), *r, dim) : std::vector<float>();
        };
        for (const std::string& id : batch.deletes) {
          writes.push_back({id, old_row(id), false});
        }
        for (const DescriptorRecord& rec : batch.puts) {
          writes.push_back({rec.id, old_row(rec.id), true});
        }
        return absl::OkStatus();
      })
      .IgnoreError();
  return writes;
}

absl::Status Index::Impl::CheckProfileTakes(
    absl::Span<const DescriptorRecord> batch) const {
  std::optional<IndexProfile> profile = ProfileCopy();
  if (!profile) return absl::OkStatus();
  for (const DescriptorRecord& rec : batch) {
    if (absl::Status s = radish::index::CheckProfileTakes(*profile, rec);
        !s.ok()) {
      return s;
    }
  }
  return absl::OkStatus();
}

absl::Status Index::Impl::SetProfile(const IndexProfile& profile) {
  if (absl::Status s = ValidateProfile(profile); !s.ok()) return s;
  MutexLock w(&write_mu_);
  if (absl::Status s = CheckNotLoading("setting the profile"); !s.ok()) {
    return s;
  }
  const std::optional<IndexProfile> current = ProfileCopy();
  if (current == profile) {
    return profile_persisted_ ? absl::OkStatus()
                              : Commit(WriteBatch{}, NormaliserCopy(), profile);
  }
  if (current) {
    return WithErrorReason(
        ErrorReason::kIdentityMismatch,
        absl::FailedPreconditionError(absl::StrCat(
            "this index's profile is ", current->ToString(), ", not ",
            profile.ToString(),
            "; an index keeps the profile it was created with (start it "
            "without a profile, or give it another data directory)")));
  }
  const std::optional<DescriptorIdentity> identity = LockedIdentity();
  if (identity && (identity->version != profile.version ||
                   identity->params != profile.params)) {
    return WithErrorReason(
        ErrorReason::kIdentityMismatch,
        absl::FailedPreconditionError(absl::StrCat(
            "this index holds ", identity->version, " [", identity->params,
            "] records; profile ", profile.ToString(),
            " takes other ones (start it without a profile, or give it "
            "another data directory)")));
  }
  return Commit(WriteBatch{}, NormaliserCopy(), profile);
}

absl::Status Index::Impl::Upsert(std::vector<DescriptorRecord> batch) {
  if (batch.empty()) return absl::OkStatus();
  if (batch.size() > options_.max_batch) {
    return absl::InvalidArgumentError(
        absl::StrCat("a batch of ", batch.size(),
                     " items exceeds the limit of ", options_.max_batch));
  }
  MutexLock w(&write_mu_);
  if (absl::Status s = CheckNotLoading("an insert"); !s.ok()) return s;
  std::optional<GlobalNormaliser> next = NormaliserCopy();
  // Writers run one at a time, so the rows this reads stay as they are
  // until Commit applies the batch.
  absl::Status s = backend_->Read([&](const BackendView& view) {
    const std::optional<DescriptorIdentity>& identity = view.identity();
    if (absl::Status v =
            ValidateBatch(batch, identity.has_value() ? &*identity : nullptr);
        !v.ok()) {
      return v;
    }
    if (!identity) {
      if (absl::Status v = CheckProfileTakes(batch); !v.ok()) return v;
    }
    const DescriptorIdentity ident =
        identity.value_or(batch.front().descriptor.identity());
    for (const DescriptorRecord& rec : batch) {
      if (absl::Status v = CheckValues(ident, rec.descriptor,
                                       absl::StrCat("item ", QuoteId(rec.id)));
          !v.ok()) {
        return v;
      }
    }
    const size_t dim = ident.g_size + ident.l_size;
    DenseRowSet added(dim);
    for (const DescriptorRecord& rec : batch) {
      added.Add(rec.id, RowOf(rec.descriptor).data());
    }
    if (!next) {
      next.emplace(options_.normaliser, ident.g_size, ident.l_size,
                   ident.metric);
    }
    for (const DescriptorRecord& rec : batch) {
      if (view.FindId(rec.id)) {
        next->NoteRemoval();
        break;
      }
    }
    // Existing rows include the old versions of replaced items: the result
    // is an upper bound, marked stale above.
    if (identity) {
      next->Add(view.rows(), added);
    } else {
      next->Add(DenseRowSet(dim), added);
    }
    return absl::OkStatus();
  });
  if (!s.ok()) return s;
  // The first records of an index without a profile give it theirs.
  std::optional<IndexProfile> profile;
  if (!profile_persisted_ && !ProfileCopy() && options_.profile_of_records) {
    profile = options_.profile_of_records(batch.front().descriptor.identity());
  }
  WriteBatch wb;
  wb.puts = std::move(batch);
  return Commit(std::move(wb), *std::move(next), std::move(profile));
}

absl::Status Index::Impl::Delete(std::vector<std::string> ids) {
  if (ids.empty()) return absl::OkStatus();
  MutexLock w(&write_mu_);
  if (absl::Status s = CheckNotLoading("a delete"); !s.ok()) return s;
  absl::Status s = backend_->Read([&](const BackendView& view) {
    absl::flat_hash_set<absl::string_view> seen;
    for (const std::string& id : ids) {
      if (id.empty()) {
        return WithErrorReason(
            ErrorReason::kInvalidId,
            absl::InvalidArgumentError("cannot delete an empty id"));
      }
      if (absl::Status v = ValidateId(id, "the id to delete"); !v.ok()) {
        return v;
      }
      if (!seen.insert(id).second) {
        return WithErrorReason(
            ErrorReason::kDuplicateId,
            absl::InvalidArgumentError(absl::StrCat(
                "id ", QuoteId(id), " appears more than once in one batch")));
      }
      if (!view.FindId(id)) {
        return absl::NotFoundError(
            absl::StrCat("cannot delete ", QuoteId(id), ": no such id"));
      }
    }
    return absl::OkStatus();
  });
  if (!s.ok()) return s;
  // Every id was found, so an identity is locked and the normalisers exist.
  std::optional<GlobalNormaliser> next = NormaliserCopy();
  next->NoteRemoval();
  WriteBatch wb;
  wb.deletes = std::move(ids);
  return Commit(std::move(wb), *std::move(next));
}

absl::Status Index::Impl::RecomputeNormalisers() {
  MutexLock w(&write_mu_);
  if (absl::Status s = CheckNotLoading("recomputing the normalisers");
      !s.ok()) {
    return s;
  }
  std::optional<GlobalNormaliser> next = NormaliserCopy();
  if (!next) return absl::OkStatus();
  absl::Status s = backend_->Read([&](const BackendView& view) {
    next->Recompute(view.rows());
    return absl::OkStatus();
  });
  if (!s.ok()) return s;
  return Commit(WriteBatch{}, *std::move(next));
}

absl::StatusOr<DescriptorRecord> Index::Impl::Get(absl::string_view id) const {
  if (absl::Status s = ValidateId(id, "the id"); !s.ok()) return s;
  absl::StatusOr<DescriptorRecord> record = backend_->Get(id);
  if (absl::IsNotFound(record.status())) {
    return absl::NotFoundError(absl::StrCat("no item with id ", QuoteId(id)));
  }
  return record;
}

absl::StatusOr<std::vector<DescriptorRecord>> Index::Impl::List(
    absl::string_view after, size_t limit) const {
  if (limit == 0) {
    return absl::InvalidArgumentError("a page holds at least one item");
  }
  std::vector<DescriptorRecord> page;
  absl::Status s = backend_->ScanAfter(after, [&](const DescriptorRecord& r) {
    page.push_back(r);
    // Not an error: it stops the scan once the page is full.
    return page.size() < limit ? absl::OkStatus() : absl::CancelledError();
  });
  if (!s.ok() && page.size() < limit) return s;
  return page;
}

absl::Status Index::Impl::CheckValues(const DescriptorIdentity& identity,
                                      const Descriptor& d,
                                      absl::string_view what) const {
  std::shared_ptr<const ValueBounds> bounds = bounds_->Get(identity);
  return bounds ? CheckValueBounds(d, *bounds, what) : absl::OkStatus();
}

std::shared_ptr<const PoseGroup> Index::Impl::PosesOf(
    const DescriptorIdentity& identity) const {
  return pose_groups_->Get(identity);
}

std::vector<float> Index::Impl::RowOf(const Descriptor& d) {
  std::vector<float> row;
  row.reserve(d.g.size() + d.l.size());
  row.insert(row.end(), d.g.begin(), d.g.end());
  row.insert(row.end(), d.l.begin(), d.l.end());
  return row;
}

IndexStats Index::Impl::Stats() const {
  IndexStats s;
  s.backend = backend_->Stats();
  const ContextCacheStats c = context_->Stats();
  s.context_radii = c.radii;
  s.context_pending_writes = c.pending;
  s.context_recomputing = c.recomputing;
  s.context_normalisers_differ = c.normalisers_differ;
  s.context_recomputations = c.recomputations;
  s.context_last_recompute_seconds = c.last_recompute_seconds;
  backend_
      ->Read([&](const BackendView& view) {
        s.count = view.rows().size();
        s.identity = view.identity();
        return absl::OkStatus();
      })
      .IgnoreError();
  s.profile = ProfileCopy();
  s.bulk_loading = loading_.load();
  s.bulk_loaded = loaded_.load();
  s.interrupted_load_finished = interrupted_load_finished_;
  ReaderMutexLock r(&norm_mu_);
  if (norm_) {
    s.normalisers = norm_->value();
    s.normaliser_approximate = norm_->approximate();
    s.normaliser_stale = norm_->stale();
    s.normaliser_anchors = norm_->anchor_count();
  }
  return s;
}

}  // namespace radish::index
