#include "index/index.h"

#include <algorithm>
#include <thread>

#include "absl/container/flat_hash_set.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "index/backend/local_backend.h"
#include "index/index_testing.h"
#include "index/ranker.h"
#include "index/search/context.h"
#include "index/search/weighting.h"

namespace radish::index {
namespace {

constexpr absl::string_view kMaximaKey = "normaliser.maxima";
constexpr absl::string_view kAnchorsKey = "normaliser.anchors";

std::vector<float> RowOf(const Descriptor& d) {
  std::vector<float> row;
  row.reserve(d.g.size() + d.l.size());
  row.insert(row.end(), d.g.begin(), d.g.end());
  row.insert(row.end(), d.l.begin(), d.l.end());
  return row;
}

}  // namespace

// A T made from the last identity asked for (the locked one: an index holds
// one), at most once per identity; null where `make` gives none.
template <typename T>
class Index::PerIdentity {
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

std::shared_ptr<Index::PoseGroups> Index::MakePoseGroups(
    const IndexOptions& o) {
  return std::make_shared<Index::PoseGroups>(
      [f = o.pose_permutations](const DescriptorIdentity& identity)
          -> std::shared_ptr<const PoseGroup> {
        if (!f) return nullptr;
        absl::StatusOr<std::shared_ptr<const PoseGroup>> group =
            PoseGroup::Create(f(identity), identity.g_size, identity.l_size);
        return group.ok() ? *std::move(group) : nullptr;
      });
}

std::unique_ptr<Index::Bounds> Index::MakeBounds(const IndexOptions& o) {
  return std::make_unique<Index::Bounds>(
      [f = o.value_bounds](const DescriptorIdentity& identity)
          -> std::shared_ptr<const ValueBounds> {
        if (!f) return nullptr;
        std::optional<ValueBounds> bounds = f(identity);
        if (!bounds ||
            bounds->upper.size() != identity.g_size + identity.l_size) {
          return nullptr;
        }
        return std::make_shared<const ValueBounds>(*std::move(bounds));
      });
}

Index::Index(std::unique_ptr<VectorBackend> backend,
             const IndexOptions& options,
             std::shared_ptr<PoseGroups> pose_groups)
    : options_(options),
      backend_(std::move(backend)),
      pose_groups_(std::move(pose_groups)),
      bounds_(MakeBounds(options)),
      context_(std::make_unique<ContextCache>(
          options.context_sync_max_items, options.backend.background_rebuild,
          [this](ContextKey key, const std::atomic<bool>& stop) {
            return ComputeContextInChunks(key, stop);
          })) {}

absl::StatusOr<ContextRadii> Index::ComputeContextInChunks(
    ContextKey key, const std::atomic<bool>& stop) const {
  constexpr size_t kChunk = 256;
  ContextRadii out;
  out.key = key;
  out.generation = generation_.load(std::memory_order_acquire);
  std::vector<std::string> ids;
  absl::Status s = backend_->Read([&](const BackendView& view) {
    ids.reserve(view.rows().size());
    for (size_t r = 0; r < view.rows().size(); ++r) {
      ids.emplace_back(view.rows().id(r));
    }
    return absl::OkStatus();
  });
  if (!s.ok()) return s;
  // Chunks go to the threads in turn; each reads the backend for one chunk
  // at a time, so writers wait at most one chunk.
  const size_t chunks = (ids.size() + kChunk - 1) / kChunk;
  const size_t threads = std::clamp<size_t>(
      options_.context_threads > 0
          ? static_cast<size_t>(options_.context_threads)
          : std::max(1u, std::thread::hardware_concurrency()),
      1, std::max<size_t>(chunks, 1));
  std::vector<double> radii(ids.size(), -1);  // -1: deleted since
  std::vector<absl::Status> status(threads);
  std::atomic<size_t> next{0};
  auto work = [&](size_t t) {
    for (size_t c; (c = next.fetch_add(1)) < chunks;) {
      if (stop.load()) {
        status[t] = absl::CancelledError("the index is closing");
        return;
      }
      status[t] = backend_->Read([&](const BackendView& view) {
        const Normalisers m =
            WeightedNormalisers(view.normalisers(), key.weight_local);
        for (size_t i = c * kChunk; i < std::min(ids.size(), (c + 1) * kChunk);
             ++i) {
          std::optional<size_t> row = view.FindId(ids[i]);
          if (!row) continue;
          absl::StatusOr<double> radius = RadiusOf(view, *row, key.k, m);
          if (!radius.ok()) return radius.status();
          radii[i] = *radius;
        }
        return absl::OkStatus();
      });
      if (!status[t].ok()) return;
    }
  };
  std::vector<std::thread> pool;
  for (size_t t = 1; t < threads; ++t) pool.emplace_back(work, t);
  work(0);
  for (std::thread& t : pool) t.join();
  for (const absl::Status& st : status) {
    if (!st.ok()) return st;
  }
  out.by_id.reserve(ids.size());
  for (size_t i = 0; i < ids.size(); ++i) {
    if (radii[i] >= 0) out.by_id[ids[i]] = radii[i];
  }
  return out;
}

// The backend's destructor stops its own background work.
Index::~Index() = default;

absl::StatusOr<std::unique_ptr<Index>> Index::Open(
    const std::string& dir, const IndexOptions& options) {
  absl::StatusOr<std::unique_ptr<LogStore>> store =
      LogStore::Open(dir, options.store);
  if (!store.ok()) return store.status();
  return Create(*std::move(store), options);
}

absl::StatusOr<std::unique_ptr<Index>> Index::Create(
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

absl::StatusOr<std::unique_ptr<Index>> Index::CreateWithBackend(
    std::unique_ptr<VectorBackend> backend, const IndexOptions& options) {
  return CreateWith(std::move(backend), options, MakePoseGroups(options));
}

absl::StatusOr<std::unique_ptr<Index>> Index::CreateWith(
    std::unique_ptr<VectorBackend> backend, const IndexOptions& options,
    std::shared_ptr<PoseGroups> pose_groups) {
  if (backend == nullptr) return absl::InvalidArgumentError("no backend");
  std::unique_ptr<Index> index(
      new Index(std::move(backend), options, std::move(pose_groups)));
  if (absl::Status s = index->Load(); !s.ok()) return s;
  return index;
}

absl::Status Index::Load() {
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
  if (!norm) return absl::OkStatus();
  persisted_anchors_generation_ = norm->anchors_generation();
  const Normalisers m = norm->value();
  {
    MutexLock l(&norm_mu_);
    norm_ = std::move(norm);
  }
  // The backend's candidate space follows the loaded normalisers.
  backend_->Rescale(m);
  return absl::OkStatus();
}

std::optional<GlobalNormaliser> Index::NormaliserCopy() const {
  ReaderMutexLock r(&norm_mu_);
  return norm_;
}

absl::Status Index::Commit(WriteBatch batch, GlobalNormaliser next) {
  batch.meta.emplace_back(kMaximaKey, next.EncodeMaxima());
  if (next.anchors_generation() != persisted_anchors_generation_) {
    batch.meta.emplace_back(kAnchorsKey, next.EncodeAnchors());
  }
  if (absl::Status s = backend_->Write(std::move(batch), next.value());
      !s.ok()) {
    return s;
  }
  persisted_anchors_generation_ = next.anchors_generation();
  {
    MutexLock l(&norm_mu_);
    norm_ = std::move(next);
  }
  generation_.fetch_add(1, std::memory_order_release);
  return absl::OkStatus();
}

absl::Status Index::Upsert(std::vector<DescriptorRecord> batch) {
  if (batch.empty()) return absl::OkStatus();
  if (batch.size() > options_.max_batch) {
    return absl::InvalidArgumentError(
        absl::StrCat("a batch of ", batch.size(),
                     " items exceeds the limit of ", options_.max_batch));
  }
  MutexLock w(&write_mu_);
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
  WriteBatch wb;
  wb.puts = std::move(batch);
  return Commit(std::move(wb), *std::move(next));
}

absl::Status Index::Delete(std::vector<std::string> ids) {
  if (ids.empty()) return absl::OkStatus();
  MutexLock w(&write_mu_);
  absl::Status s = backend_->Read([&](const BackendView& view) {
    absl::flat_hash_set<absl::string_view> seen;
    for (const std::string& id : ids) {
      if (id.empty()) {
        return absl::InvalidArgumentError("cannot delete an empty id");
      }
      if (absl::Status v = ValidateId(id, "the id to delete"); !v.ok()) {
        return v;
      }
      if (!seen.insert(id).second) {
        return absl::InvalidArgumentError(absl::StrCat(
            "id ", QuoteId(id), " appears more than once in one batch"));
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

absl::Status Index::RecomputeNormalisers() {
  MutexLock w(&write_mu_);
  std::optional<GlobalNormaliser> next = NormaliserCopy();
  if (!next) return absl::OkStatus();
  absl::Status s = backend_->Read([&](const BackendView& view) {
    next->Recompute(view.rows());
    return absl::OkStatus();
  });
  if (!s.ok()) return s;
  return Commit(WriteBatch{}, *std::move(next));
}

absl::StatusOr<DescriptorRecord> Index::Get(absl::string_view id) const {
  if (absl::Status s = ValidateId(id, "the id"); !s.ok()) return s;
  absl::StatusOr<DescriptorRecord> record = backend_->Get(id);
  if (absl::IsNotFound(record.status())) {
    return absl::NotFoundError(absl::StrCat("no item with id ", QuoteId(id)));
  }
  return record;
}

absl::Status Index::ValidateSearch(const SearchOptions& o) const {
  if (o.k < 1 || o.k > options_.max_k) {
    return absl::InvalidArgumentError(absl::StrCat(
        "k = ", o.k, " is out of range; it must be 1..", options_.max_k));
  }
  if (o.candidate_factor < 1 ||
      o.candidate_factor > options_.max_candidate_factor) {
    return absl::InvalidArgumentError(absl::StrCat(
        "candidate_factor = ", o.candidate_factor,
        " is out of range; it must be 1..", options_.max_candidate_factor));
  }
  if (o.checks < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("checks = ", o.checks, " must be >= 0 (0: the default)"));
  }
  if (o.context_k < 0 || o.context_k > options_.max_context_k) {
    return absl::InvalidArgumentError(absl::StrCat(
        "context_k = ", o.context_k, " is out of range; it must be 0 (off)..",
        options_.max_context_k));
  }
  if (o.context_k > 0 && (o.component != Component::kHybrid ||
                          o.normalisation != Normalisation::kGlobal)) {
    return absl::InvalidArgumentError(
        "contextual ranking (context_k > 0) needs the hybrid component and "
        "global normalisation");
  }
  return ValidateWeightLocal(o.weight_local);
}

absl::StatusOr<std::vector<SearchResult>> Index::Search(
    const Descriptor& query, const SearchOptions& options) const {
  if (absl::Status s = ValidateSearch(options); !s.ok()) return s;
  if (absl::Status s = ValidateDescriptor(query, "the query"); !s.ok()) {
    return s;
  }
  std::vector<SearchResult> results;
  absl::Status s = backend_->Read([&](const BackendView& view) {
    if (!view.identity()) return absl::OkStatus();
    if (absl::Status c = CheckIdentity(*view.identity(), query, "the query");
        !c.ok()) {
      return c;
    }
    if (absl::Status c = CheckValues(*view.identity(), query, "the query");
        !c.ok()) {
      return c;
    }
    std::vector<float> q = RowOf(query);
    const float* pose = q.data();
    absl::StatusOr<std::vector<SearchResult>> r =
        SearchPoses(view, absl::MakeConstSpan(&pose, 1), options);
    if (!r.ok()) return r.status();
    results = *std::move(r);
    return absl::OkStatus();
  });
  if (!s.ok()) return s;
  return results;
}

absl::StatusOr<std::vector<SearchResult>> Index::Search(
    const std::vector<Descriptor>& poses, const SearchOptions& options) const {
  if (poses.empty()) {
    return absl::InvalidArgumentError(
        "the query has no poses; give at least one descriptor");
  }
  if (poses.size() == 1) return Search(poses.front(), options);
  if (absl::Status s = ValidateSearch(options); !s.ok()) return s;
  auto label = [](size_t i) { return absl::StrCat("query pose ", i); };
  for (size_t i = 0; i < poses.size(); ++i) {
    if (absl::Status s = ValidateDescriptor(poses[i], label(i)); !s.ok()) {
      return s;
    }
  }
  std::vector<SearchResult> results;
  absl::Status s = backend_->Read([&](const BackendView& view) {
    if (!view.identity()) return absl::OkStatus();
    std::vector<std::vector<float>> rows;
    std::vector<const float*> pointers;
    rows.reserve(poses.size());
    for (size_t i = 0; i < poses.size(); ++i) {
      if (absl::Status c = CheckIdentity(*view.identity(), poses[i], label(i));
          !c.ok()) {
        return c;
      }
      if (absl::Status c = CheckValues(*view.identity(), poses[i], label(i));
          !c.ok()) {
        return c;
      }
      rows.push_back(RowOf(poses[i]));
      pointers.push_back(rows.back().data());
    }
    absl::StatusOr<std::vector<SearchResult>> r =
        SearchPoses(view, pointers, options);
    if (!r.ok()) return r.status();
    results = *std::move(r);
    return absl::OkStatus();
  });
  if (!s.ok()) return s;
  return results;
}

absl::StatusOr<std::vector<SearchResult>> Index::SearchById(
    absl::string_view id, const SearchOptions& options) const {
  if (absl::Status s = ValidateSearch(options); !s.ok()) return s;
  if (absl::Status s = ValidateId(id, "the query id"); !s.ok()) return s;
  std::vector<SearchResult> results;
  absl::Status s = backend_->Read([&](const BackendView& view) {
    std::optional<size_t> row = view.FindId(id);
    if (!row) {
      return absl::NotFoundError(absl::StrCat("no item with id ", QuoteId(id)));
    }
    const RowSet& rows = view.rows();
    const size_t dim = view.identity()->g_size + view.identity()->l_size;
    std::vector<float> q(rows.row(*row), rows.row(*row) + dim);
    const float* pose = q.data();
    absl::StatusOr<std::vector<SearchResult>> r =
        SearchPoses(view, absl::MakeConstSpan(&pose, 1), options, *row);
    if (!r.ok()) return r.status();
    results = *std::move(r);
    return absl::OkStatus();
  });
  if (!s.ok()) return s;
  return results;
}

absl::StatusOr<double> Index::RadiusOf(const BackendView& view, size_t row,
                                       size_t k, const Normalisers& m) const {
  return ContextRadiusOf(view, PosesOf(*view.identity()).get(), row, k, m);
}

absl::Status Index::CheckValues(const DescriptorIdentity& identity,
                                const Descriptor& d,
                                absl::string_view what) const {
  std::shared_ptr<const ValueBounds> bounds = bounds_->Get(identity);
  return bounds ? CheckValueBounds(d, *bounds, what) : absl::OkStatus();
}

std::shared_ptr<const PoseGroup> Index::PosesOf(
    const DescriptorIdentity& identity) const {
  return pose_groups_->Get(identity);
}

absl::StatusOr<std::shared_ptr<const ContextRadii>> Index::ContextFor(
    const BackendView& view, ContextKey key, const Normalisers& m) const {
  return context_->Get(key, generation_.load(std::memory_order_acquire),
                       view.rows().size(), [&]() {
                         return ComputeContextRadii(
                             view.rows(), key, [&](size_t row) {
                               return RadiusOf(view, row, key.k, m);
                             });
                       });
}

absl::StatusOr<std::vector<SearchResult>> Index::SearchPoses(
    const BackendView& view, absl::Span<const float* const> queries,
    const SearchOptions& options, std::optional<size_t> self_row) const {
  const std::shared_ptr<const PoseGroup> group = PosesOf(*view.identity());
  // Named: RankInputs refers to it.
  auto radii = [&](ContextKey key, const Normalisers& m) {
    return ContextFor(view, key, m);
  };
  return Rank(RankInputs{view, group.get(), radii},
              RankQuery{queries, self_row}, options);
}

void IndexTesting::WaitForPrefilter(const Index& index) {
  index.backend_->WaitForIdleForTesting();
}

void IndexTesting::WaitForContext(const Index& index) {
  index.context_->WaitForIdleForTesting();
}

IndexStats Index::Stats() const {
  IndexStats s;
  s.backend = backend_->Stats();
  s.context_radii = context_->size();
  backend_
      ->Read([&](const BackendView& view) {
        s.count = view.rows().size();
        s.identity = view.identity();
        return absl::OkStatus();
      })
      .IgnoreError();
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
