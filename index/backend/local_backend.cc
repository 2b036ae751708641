#include "index/backend/local_backend.h"

#include <algorithm>
#include <chrono>

#include "index/search/orbit_ranks.h"

namespace radish::index {
namespace {

// Per-component weights of the scaled L1 space (candidate_source.h).
// An empty component (L of a one-component record) weighs nothing.
float WeightOf(double m, size_t size) {
  return size == 0 ? 0.0f : static_cast<float>(InverseOrZero(m) / size);
}

void AppendRow(const Descriptor& d, std::vector<float>* rows) {
  rows->insert(rows->end(), d.g.begin(), d.g.end());
  rows->insert(rows->end(), d.l.begin(), d.l.end());
}

}  // namespace

// A built pre-filter: its source, the document of each point, the last
// document it covers, and the normalisers that scaled its space.
struct LocalBackend::Prefilter {
  std::unique_ptr<CandidateSource> source;
  std::vector<uint64_t> docs;
  uint64_t cut = 0;  // documents < cut were in the table or deleted
  Normalisers scale;
  uint64_t build = 0;  // which build (ProposalWeights::source_build)
};

// Reads under mu_ held shared by Read().
class LocalBackend::View final : public BackendView {
 public:
  explicit View(const LocalBackend& b) ABSL_SHARED_LOCKS_REQUIRED(b.mu_)
      : b_(b) {}

  const std::optional<DescriptorIdentity>& identity() const override
      ABSL_NO_THREAD_SAFETY_ANALYSIS {
    return b_.identity_;
  }
  const RowSet& rows() const override ABSL_NO_THREAD_SAFETY_ANALYSIS {
    return b_.table_;
  }
  std::optional<size_t> FindId(absl::string_view id) const override
      ABSL_NO_THREAD_SAFETY_ANALYSIS {
    return b_.table_.FindId(id);
  }
  Normalisers normalisers() const override ABSL_NO_THREAD_SAFETY_ANALYSIS {
    return b_.scale_.value_or(Normalisers{});
  }
  absl::StatusOr<std::optional<std::vector<size_t>>> Propose(
      const float* query, size_t count,
      int checks) const override ABSL_NO_THREAD_SAFETY_ANALYSIS {
    std::optional<std::vector<size_t>> out;
    absl::Status s =
        Search(query, [&](const CandidateSource& source, const float* q) {
          std::vector<uint32_t> points;
          absl::Status st = source.Propose(q, count, checks, &points);
          if (st.ok()) out = RowsOf(points);
          return st;
        });
    if (!s.ok()) return s;
    return out;
  }
  uint64_t source_build() const override ABSL_NO_THREAD_SAFETY_ANALYSIS {
    return b_.prefilter_ ? b_.prefilter_->build : 0;
  }
  ProposalWeights MakeProposalWeights(absl::FunctionRef<float(size_t)> weight,
                                      float absent) const override
      ABSL_NO_THREAD_SAFETY_ANALYSIS {
    const std::shared_ptr<const Prefilter>& pf = b_.prefilter_;
    if (pf == nullptr) return {};
    ProposalWeights w{pf->build, std::vector<float>(pf->docs.size(), absent)};
    for (size_t p = 0; p < pf->docs.size(); ++p) {
      if (std::optional<size_t> row = b_.table_.FindDoc(pf->docs[p])) {
        w.by_point[p] = weight(*row);
      }
    }
    return w;
  }
  absl::StatusOr<std::optional<WeightedProposals>> ProposeWeighted(
      const float* query, size_t count, int checks,
      const ProposalWeights& weights,
      size_t plain_count) const override ABSL_NO_THREAD_SAFETY_ANALYSIS {
    const std::shared_ptr<const Prefilter>& pf = b_.prefilter_;
    if (pf == nullptr || weights.source_build != pf->build) {
      return BackendView::ProposeWeighted(query, count, checks, weights,
                                          plain_count);
    }
    std::optional<WeightedProposals> out;
    absl::Status s =
        Search(query, [&](const CandidateSource& source, const float* q) {
          std::vector<uint32_t> points, plain;
          absl::Status st = source.ProposeWeighted(
              q, count, checks, weights.by_point, plain_count, &points, &plain);
          if (st.ok()) out = WeightedProposals{RowsOf(points), RowsOf(plain)};
          return st;
        });
    if (!s.ok()) return s;
    return out;
  }
  bool keyed() const override ABSL_NO_THREAD_SAFETY_ANALYSIS {
    return b_.group_ != nullptr;
  }
  const float* key(size_t row) const override ABSL_NO_THREAD_SAFETY_ANALYSIS {
    return b_.table_.key(row);
  }

 private:
  // Runs `propose` with the current source and `query` as the source
  // takes it (its key under a pose group); nothing (the caller keeps no
  // proposal) without a source or below the pre-filter's minimum.
  absl::Status Search(
      const float* query,
      absl::FunctionRef<absl::Status(const CandidateSource&, const float*)>
          propose) const ABSL_NO_THREAD_SAFETY_ANALYSIS {
    const std::shared_ptr<const Prefilter>& pf = b_.prefilter_;
    if (pf == nullptr || b_.table_.size() < b_.options_.prefilter_min_items) {
      return absl::OkStatus();
    }
    std::vector<float> key;
    if (b_.group_ != nullptr) {
      key.resize(b_.group_->dim());
      b_.group_->Key(query, key.data());
      query = key.data();
    }
    return propose(*pf->source, query);
  }
  // The rows of the current source's `points` that are still stored, and
  // every item written since its build.
  std::vector<size_t> RowsOf(const std::vector<uint32_t>& points) const
      ABSL_NO_THREAD_SAFETY_ANALYSIS {
    const Prefilter& pf = *b_.prefilter_;
    const RowTable& table = b_.table_;
    std::vector<size_t> candidates;
    candidates.reserve(points.size() + b_.pending_.size());
    for (uint32_t p : points) {
      if (std::optional<size_t> row = table.FindDoc(pf.docs[p])) {
        candidates.push_back(*row);
      }
    }
    for (uint64_t doc : b_.pending_) {
      if (std::optional<size_t> row = table.FindDoc(doc)) {
        candidates.push_back(*row);
      }
    }
    return candidates;
  }

  const LocalBackend& b_;
};

LocalBackend::LocalBackend(std::unique_ptr<DescriptorStore> store,
                           const LocalBackendOptions& options,
                           PoseGroupOf pose_group, PrefilterSpec spec)
    : options_(options),
      pose_group_(std::move(pose_group)),
      spec_(spec),
      store_(std::move(store)) {}

LocalBackend::~LocalBackend() {
  rebuilds_.reset();  // a build in progress finishes first
}

absl::StatusOr<std::unique_ptr<LocalBackend>> LocalBackend::Create(
    std::unique_ptr<DescriptorStore> store, const LocalBackendOptions& options,
    PoseGroupOf pose_group) {
  absl::StatusOr<PrefilterSpec> spec = ParsePrefilterSpec(options.prefilter);
  if (!spec.ok()) return spec.status();
  std::unique_ptr<LocalBackend> backend(new LocalBackend(
      std::move(store), options, std::move(pose_group), *std::move(spec)));
  if (absl::Status s = backend->Load(); !s.ok()) return s;
  if (options.background_rebuild) {
    backend->rebuilds_ = std::make_unique<BackgroundTask>(
        [p = backend.get()] { return p->RebuildAndAskAgain(); });
  }
  return backend;
}

std::shared_ptr<const PoseGroup> LocalBackend::GroupOf(
    const DescriptorIdentity& identity) const {
  if (!pose_group_) return nullptr;
  std::shared_ptr<const PoseGroup> group = pose_group_(identity);
  return group != nullptr &&
                 group->dim() == identity.g_size + identity.l_size &&
                 RanksFit(*group)
             ? group
             : nullptr;
}

void LocalBackend::SetIdentity(const DescriptorIdentity& identity,
                               std::shared_ptr<const PoseGroup> group) {
  identity_ = identity;
  group_ = std::move(group);
  table_ = RowTable(identity.g_size + identity.l_size, group_);
}

absl::Status LocalBackend::Load() {
  MutexLock w(&write_mu_);
  MutexLock l(&mu_);
  std::optional<DescriptorIdentity> identity = store_->Identity();
  if (!identity) return absl::OkStatus();
  SetIdentity(*identity, GroupOf(*identity));
  std::vector<float> row;
  auto append = [&](const DescriptorRecord& r) ABSL_NO_THREAD_SAFETY_ANALYSIS {
    row.clear();
    AppendRow(r.descriptor, &row);
    table_.Append(r.id, next_doc_++, row.data());
    if (options_.on_load) options_.on_load(r);
    return absl::OkStatus();
  };
  return store_->Scan(append);
}

void LocalBackend::RemoveRow(absl::string_view id) {
  if (std::optional<uint64_t> old = table_.Remove(id)) {
    if (prefilter_ != nullptr && *old < prefilter_->cut) ++prefilter_dead_;
    if (building_cut_ && *old < *building_cut_) ++building_dead_;
  }
}

absl::Status LocalBackend::Write(WriteBatch batch, Normalisers normalisers) {
  {
    MutexLock w(&write_mu_);
    // What the in-memory apply needs, taken before the store owns the batch.
    std::optional<DescriptorIdentity> ident;
    std::vector<std::string> put_ids;
    std::vector<float> put_rows;
    if (!batch.puts.empty()) {
      ident = batch.puts.front().descriptor.identity();
      put_ids.reserve(batch.puts.size());
      put_rows.reserve(batch.puts.size() * (ident->g_size + ident->l_size));
      for (const DescriptorRecord& rec : batch.puts) {
        put_ids.push_back(rec.id);
        AppendRow(rec.descriptor, &put_rows);
      }
    }
    // Keys and ranks before the lock (writes are serialised by write_mu_,
    // so the identity and its group cannot change meanwhile).
    std::shared_ptr<const PoseGroup> group;
    bool first = false;
    {
      ReaderMutexLock r(&mu_);
      first = !identity_.has_value();
      group = group_;
    }
    if (first && ident) group = GroupOf(*ident);
    std::vector<float> put_keys;
    std::vector<uint8_t> put_ranks;
    if (group != nullptr) {
      const size_t dim = group->dim(), moving = group->moving_count();
      put_keys.resize(put_rows.size());
      put_ranks.resize(put_ids.size() * moving);
      for (size_t i = 0; i < put_ids.size(); ++i) {
        EncodeRow(*group, put_rows.data() + i * dim, put_keys.data() + i * dim,
                  put_ranks.data() + i * moving);
      }
    }
    std::vector<std::string> deletes = batch.deletes;
    if (absl::Status s = store_->Write(std::move(batch)); !s.ok()) return s;
    MutexLock l(&mu_);
    if (!identity_ && ident) SetIdentity(*ident, group);
    const size_t dim = table_.dim();
    for (size_t i = 0; i < put_ids.size(); ++i) {
      RemoveRow(put_ids[i]);
      const uint64_t doc = next_doc_++;
      if (group_ != nullptr) {
        table_.AppendEncoded(std::move(put_ids[i]), doc,
                             put_keys.data() + i * dim,
                             put_ranks.data() + i * group_->moving_count());
      } else {
        table_.Append(std::move(put_ids[i]), doc, put_rows.data() + i * dim);
      }
      pending_.push_back(doc);
    }
    for (const std::string& id : deletes) RemoveRow(id);
    scale_ = normalisers;
  }
  MaybeRebuild();
  return absl::OkStatus();
}

void LocalBackend::Rescale(Normalisers normalisers) {
  {
    MutexLock w(&write_mu_);
    MutexLock l(&mu_);
    scale_ = normalisers;
  }
  MaybeRebuild();
}

void LocalBackend::HoldCandidateSource(bool hold) {
  {
    MutexLock l(&mu_);
    held_ = hold;
  }
  if (!hold) MaybeRebuild();
}

absl::Status LocalBackend::Read(
    absl::FunctionRef<absl::Status(const BackendView&)> fn) const {
  ReaderMutexLock r(&mu_);
  return fn(View(*this));
}

bool LocalBackend::RebuildWanted() const {
  // The pre-filter's space is L1 (flann_prefilter.h); an L2 index is never
  // pre-filtered, so Propose() gives no proposal and searches scan exactly.
  if (held_ || spec_.kind == PrefilterSpec::Kind::kExact || !identity_ ||
      !scale_ || identity_->metric != DistanceMetric::kMeanL1 ||
      table_.size() < options_.prefilter_min_items) {
    return false;
  }
  if (prefilter_ == nullptr) return true;
  const size_t threshold =
      std::max(options_.rebuild_min_pending,
               static_cast<size_t>(options_.rebuild_fraction * table_.size()));
  if (pending_.size() + prefilter_dead_ >= threshold) return true;
  // The normalisers moved enough to skew the pre-filter's space.
  const Normalisers now = *scale_, then = prefilter_->scale;
  auto drift = [](double a, double b) {
    return a > 0 && b > 0 && std::max(a / b, b / a) > 1.25;
  };
  return drift(now.m_g, then.m_g) || drift(now.m_l, then.m_l);
}

void LocalBackend::MaybeRebuild() {
  {
    ReaderMutexLock r(&mu_);
    if (!RebuildWanted()) return;
  }
  if (rebuilds_ == nullptr) {
    Rebuild();
    return;
  }
  rebuilds_->Request();
}

void LocalBackend::Rebuild() {
  const auto start = std::chrono::steady_clock::now();
  auto pf = std::make_shared<Prefilter>();
  RowTable::Frozen rows;
  size_t g_size;
  PrefilterSpec spec;
  {
    // The writer lock keeps the view and the cut consistent with the
    // dead-point counting. No rows are copied: the view shares the table's
    // chunks (a write to one of them copies it first, row_table.h), so the
    // exclusive section is short and reads resume at once.
    MutexLock w(&write_mu_);
    MutexLock l(&mu_);
    if (!RebuildWanted()) return;
    g_size = identity_->g_size;
    const size_t n = table_.size();
    pf->scale = *scale_;
    pf->cut = next_doc_;
    pf->docs.resize(n);
    for (size_t i = 0; i < n; ++i) pf->docs[i] = table_.doc(i);
    // With a pose group the pre-filter indexes the keys (file comment).
    rows = table_.Freeze();
    spec = BuiltSpec();
    building_cut_ = pf->cut;
    building_dead_ = 0;
  }
  const size_t l_size = rows.dim - g_size;
  absl::StatusOr<std::unique_ptr<CandidateSource>> source =
      BuildCandidateSource(spec, std::move(rows), g_size,
                           WeightOf(pf->scale.m_g, g_size),
                           WeightOf(pf->scale.m_l, l_size));
  MutexLock l(&mu_);
  building_cut_.reset();
  if (!source.ok()) {
    // Reads keep the previous pre-filter (or get no proposal).
    last_build_status_ = source.status();
    return;
  }
  pf->source = *std::move(source);
  pf->build = builds_ + 1;
  const uint64_t cut = pf->cut;
  prefilter_ = std::move(pf);
  prefilter_dead_ = building_dead_;
  pending_.erase(pending_.begin(),
                 std::lower_bound(pending_.begin(), pending_.end(), cut));
  ++builds_;
  last_build_seconds_ =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  last_build_status_ = absl::OkStatus();
}

bool LocalBackend::RebuildAndAskAgain() {
  Rebuild();
  ReaderMutexLock r(&mu_);
  // Writes during the build may already call for the next one.
  return RebuildWanted() && last_build_status_.ok();
}

void LocalBackend::WaitForIdleForTesting() {
  if (rebuilds_ != nullptr) rebuilds_->WaitForIdle();
}

PrefilterSpec LocalBackend::BuiltSpec() const {
  PrefilterSpec spec = spec_;
  spec.pivot_bits = spec_.PivotBitsFor(table_.keyed());
  return spec;
}

BackendStats LocalBackend::Stats() const {
  BackendStats s;
  s.store = store_->Stats();
  ReaderMutexLock r(&mu_);
  s.prefilter = BuiltSpec().ToString();
  s.memory_bytes = table_.memory_bytes();
  if (prefilter_ != nullptr) {
    s.prefilter_items = prefilter_->docs.size();
    s.memory_bytes += prefilter_->source->memory_bytes() +
                      prefilter_->docs.capacity() * sizeof(uint64_t);
  }
  s.pending_items = pending_.size();
  s.prefilter_builds = builds_;
  s.last_build_seconds = last_build_seconds_;
  return s;
}

}  // namespace radish::index
