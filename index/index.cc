#include "index/index.h"

#include <algorithm>
#include <chrono>

#include "absl/container/flat_hash_set.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "index/search/rank.h"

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

// Per-component weights of the scaled L1 space (candidate_source.h).
float WeightOf(double m, size_t size) {
  return static_cast<float>(InverseOrZero(m) / size);
}

}  // namespace

// A built pre-filter: its source, the document of each point, the last
// document it covers, and the normalisers that scaled its space.
struct Index::Prefilter {
  std::unique_ptr<CandidateSource> source;
  std::vector<uint64_t> docs;
  uint64_t cut = 0;  // documents < cut were in the table or deleted
  Normalisers scale;
};

Index::Index(std::unique_ptr<DescriptorStore> store,
             const IndexOptions& options, PrefilterSpec spec)
    : options_(options), spec_(spec), store_(std::move(store)) {}

Index::~Index() {
  {
    MutexLock l(&bg_mu_);
    stop_ = true;
  }
  bg_cv_.notify_all();
  if (background_.joinable()) background_.join();
}

absl::StatusOr<std::unique_ptr<Index>> Index::Open(
    const std::string& dir, const IndexOptions& options) {
  absl::StatusOr<std::unique_ptr<LogStore>> store =
      LogStore::Open(dir, options.store);
  if (!store.ok()) return store.status();
  return Create(*std::move(store), options);
}

absl::StatusOr<std::unique_ptr<Index>> Index::Create(
    std::unique_ptr<DescriptorStore> store, const IndexOptions& options) {
  absl::StatusOr<PrefilterSpec> spec = ParsePrefilterSpec(options.prefilter);
  if (!spec.ok()) return spec.status();
  std::unique_ptr<Index> index(
      new Index(std::move(store), options, *std::move(spec)));
  if (absl::Status s = index->Load(); !s.ok()) return s;
  if (options.background_rebuild) {
    index->background_ =
        std::thread([p = index.get()] { p->BackgroundLoop(); });
  }
  index->MaybeRebuild();
  return index;
}

absl::Status Index::Load() {
  MutexLock w(&write_mu_);
  MutexLock l(&mu_);
  identity_ = store_->Identity();
  if (!identity_) return absl::OkStatus();
  table_ = RowTable(identity_->g_size + identity_->l_size);
  absl::Status s = store_->Scan(
      [this](const DescriptorRecord& r) ABSL_NO_THREAD_SAFETY_ANALYSIS {
        std::vector<float> row = RowOf(r.descriptor);
        table_.Append(r.id, next_doc_++, row.data());
        return absl::OkStatus();
      });
  if (!s.ok()) return s;
  norm_.emplace(options_.normaliser, identity_->g_size, identity_->l_size);
  std::optional<std::string> maxima = store_->GetMeta(kMaximaKey);
  if (maxima) {
    std::optional<std::string> anchors = store_->GetMeta(kAnchorsKey);
    if (absl::Status d = norm_->Decode(*maxima, anchors.value_or(""));
        !d.ok()) {
      return d;
    }
  } else {
    norm_->Recompute(table_);
  }
  persisted_anchors_generation_ = norm_->anchors_generation();
  return absl::OkStatus();
}

void Index::AddNormaliserMeta(const GlobalNormaliser& norm, WriteBatch* batch) {
  batch->meta.emplace_back(kMaximaKey, norm.EncodeMaxima());
  if (norm.anchors_generation() != persisted_anchors_generation_) {
    batch->meta.emplace_back(kAnchorsKey, norm.EncodeAnchors());
  }
}

absl::Status Index::Upsert(std::vector<DescriptorRecord> batch) {
  absl::Status s = UpsertImpl(std::move(batch));
  if (s.ok()) MaybeRebuild();
  return s;
}

absl::Status Index::Delete(std::vector<std::string> ids) {
  absl::Status s = DeleteImpl(std::move(ids));
  if (s.ok()) MaybeRebuild();
  return s;
}

absl::Status Index::UpsertImpl(std::vector<DescriptorRecord> batch) {
  if (batch.empty()) return absl::OkStatus();
  if (batch.size() > options_.max_batch) {
    return absl::InvalidArgumentError(
        absl::StrCat("a batch of ", batch.size(),
                     " items exceeds the limit of ", options_.max_batch));
  }
  MutexLock w(&write_mu_);
  std::optional<DescriptorIdentity> identity;
  {
    ReaderMutexLock r(&mu_);
    identity = identity_;
  }
  if (absl::Status s =
          ValidateBatch(batch, identity.has_value() ? &*identity : nullptr);
      !s.ok()) {
    return s;
  }
  const DescriptorIdentity ident =
      identity.value_or(batch.front().descriptor.identity());
  const size_t dim = ident.g_size + ident.l_size;
  DenseRowSet added(dim);
  for (const DescriptorRecord& rec : batch) {
    added.Add(rec.id, RowOf(rec.descriptor).data());
  }
  std::optional<GlobalNormaliser> next;
  {
    ReaderMutexLock r(&mu_);
    next = norm_.value_or(
        GlobalNormaliser(options_.normaliser, ident.g_size, ident.l_size));
    for (const DescriptorRecord& rec : batch) {
      if (table_.FindId(rec.id)) {
        next->NoteRemoval();
        break;
      }
    }
    // Existing rows include the old versions of replaced items: the result
    // is an upper bound, marked stale above.
    if (identity) {
      next->Add(table_, added);
    } else {
      next->Add(DenseRowSet(dim), added);
    }
  }
  WriteBatch wb;
  AddNormaliserMeta(*next, &wb);
  wb.puts = std::move(batch);
  std::vector<std::string> ids;
  ids.reserve(wb.puts.size());
  for (const DescriptorRecord& rec : wb.puts) ids.push_back(rec.id);
  if (absl::Status s = store_->Write(std::move(wb)); !s.ok()) return s;
  persisted_anchors_generation_ = next->anchors_generation();
  {
    MutexLock l(&mu_);
    if (!identity_) {
      identity_ = ident;
      table_ = RowTable(dim);
    }
    for (size_t i = 0; i < ids.size(); ++i) {
      if (std::optional<uint64_t> old = table_.Remove(ids[i])) {
        if (prefilter_ != nullptr && *old < prefilter_->cut) ++prefilter_dead_;
        if (building_cut_ && *old < *building_cut_) ++building_dead_;
      }
      const uint64_t doc = next_doc_++;
      table_.Append(std::move(ids[i]), doc, added.row(i));
      pending_.push_back(doc);
    }
    norm_ = std::move(next);
  }
  return absl::OkStatus();
}

absl::Status Index::DeleteImpl(std::vector<std::string> ids) {
  if (ids.empty()) return absl::OkStatus();
  MutexLock w(&write_mu_);
  std::optional<GlobalNormaliser> next;
  {
    ReaderMutexLock r(&mu_);
    absl::flat_hash_set<absl::string_view> seen;
    for (const std::string& id : ids) {
      if (id.empty()) {
        return absl::InvalidArgumentError("cannot delete an empty id");
      }
      if (!seen.insert(id).second) {
        return absl::InvalidArgumentError(
            absl::StrCat("id '", id, "' appears more than once in one batch"));
      }
      if (!table_.FindId(id)) {
        return absl::NotFoundError(
            absl::StrCat("cannot delete '", id, "': no such id"));
      }
    }
    next = norm_;
  }
  next->NoteRemoval();
  WriteBatch wb;
  AddNormaliserMeta(*next, &wb);
  wb.deletes = ids;
  if (absl::Status s = store_->Write(std::move(wb)); !s.ok()) return s;
  {
    MutexLock l(&mu_);
    for (const std::string& id : ids) {
      if (std::optional<uint64_t> old = table_.Remove(id)) {
        if (prefilter_ != nullptr && *old < prefilter_->cut) ++prefilter_dead_;
        if (building_cut_ && *old < *building_cut_) ++building_dead_;
      }
    }
    norm_ = std::move(next);
  }
  return absl::OkStatus();
}

absl::Status Index::RecomputeNormalisers() {
  MutexLock w(&write_mu_);
  std::optional<GlobalNormaliser> next;
  {
    ReaderMutexLock r(&mu_);
    if (!norm_) return absl::OkStatus();
    next = norm_;
    next->Recompute(table_);
  }
  WriteBatch wb;
  AddNormaliserMeta(*next, &wb);
  if (absl::Status s = store_->Write(std::move(wb)); !s.ok()) return s;
  persisted_anchors_generation_ = next->anchors_generation();
  MutexLock l(&mu_);
  norm_ = std::move(next);
  return absl::OkStatus();
}

absl::StatusOr<DescriptorRecord> Index::Get(absl::string_view id) const {
  if (id.empty()) return absl::InvalidArgumentError("the id is empty");
  return store_->Get(id);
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
  return absl::OkStatus();
}

absl::StatusOr<std::vector<SearchResult>> Index::Search(
    const Descriptor& query, const SearchOptions& options) const {
  if (absl::Status s = ValidateSearch(options); !s.ok()) return s;
  if (absl::Status s = ValidateDescriptor(query, "the query"); !s.ok()) {
    return s;
  }
  ReaderMutexLock r(&mu_);
  if (!identity_) return std::vector<SearchResult>{};
  if (absl::Status s = CheckIdentity(*identity_, query, "the query"); !s.ok()) {
    return s;
  }
  std::vector<float> q = RowOf(query);
  return SearchRow(q.data(), options);
}

absl::StatusOr<std::vector<SearchResult>> Index::SearchById(
    absl::string_view id, const SearchOptions& options) const {
  if (absl::Status s = ValidateSearch(options); !s.ok()) return s;
  if (id.empty()) return absl::InvalidArgumentError("the query id is empty");
  ReaderMutexLock r(&mu_);
  std::optional<size_t> row = table_.FindId(id);
  if (!row) {
    return absl::NotFoundError(absl::StrCat("no item with id '", id, "'"));
  }
  std::vector<float> q(table_.row(*row), table_.row(*row) + table_.dim());
  return SearchRow(q.data(), options);
}

absl::StatusOr<std::vector<SearchResult>> Index::SearchRow(
    const float* q, const SearchOptions& options) const {
  const size_t g = identity_->g_size, l = identity_->l_size;
  const size_t k = static_cast<size_t>(options.k);
  std::vector<ScoredRow> ranked;
  if (options.normalisation == Normalisation::kPerQuery) {
    Normalisers used;
    ranked =
        ExhaustivePerQueryTopK(q, table_, g, l, options.component, k, &used);
    return ToResults(q, table_, g, l, ranked);
  }
  const Normalisers m = norm_->value();
  const bool use_prefilter = !options.exact && prefilter_ != nullptr &&
                             options.component == Component::kHybrid &&
                             table_.size() >= options_.prefilter_min_items;
  if (!use_prefilter) {
    ranked = ExhaustiveTopK(q, table_, g, l, options.component, m, k);
    return ToResults(q, table_, g, l, ranked);
  }
  std::vector<uint32_t> points;
  if (absl::Status s = prefilter_->source->Propose(
          q, k * static_cast<size_t>(options.candidate_factor), options.checks,
          &points);
      !s.ok()) {
    return s;
  }
  std::vector<size_t> candidates;
  candidates.reserve(points.size() + pending_.size());
  for (uint32_t p : points) {
    if (std::optional<size_t> row = table_.FindDoc(prefilter_->docs[p])) {
      candidates.push_back(*row);
    }
  }
  for (uint64_t doc : pending_) {
    if (std::optional<size_t> row = table_.FindDoc(doc)) {
      candidates.push_back(*row);
    }
  }
  ranked = RerankTopK(q, table_, g, l, std::move(candidates), options.component,
                      m, k);
  return ToResults(q, table_, g, l, ranked);
}

bool Index::RebuildWanted() const {
  if (spec_.kind == PrefilterSpec::Kind::kExact || !identity_ ||
      table_.size() < options_.prefilter_min_items) {
    return false;
  }
  if (prefilter_ == nullptr) return true;
  const size_t threshold =
      std::max(options_.rebuild_min_pending,
               static_cast<size_t>(options_.rebuild_fraction * table_.size()));
  if (pending_.size() + prefilter_dead_ >= threshold) return true;
  // The normalisers moved enough to skew the pre-filter's space.
  const Normalisers now = norm_->value(), then = prefilter_->scale;
  auto drift = [](double a, double b) {
    return a > 0 && b > 0 && std::max(a / b, b / a) > 1.25;
  };
  return drift(now.m_g, then.m_g) || drift(now.m_l, then.m_l);
}

void Index::MaybeRebuild() {
  {
    ReaderMutexLock r(&mu_);
    if (!RebuildWanted()) return;
  }
  if (!options_.background_rebuild) {
    Rebuild();
    return;
  }
  {
    MutexLock l(&bg_mu_);
    rebuild_requested_ = true;
  }
  bg_cv_.notify_all();
}

void Index::Rebuild() {
  const auto start = std::chrono::steady_clock::now();
  auto pf = std::make_shared<Prefilter>();
  RowTable::Frozen rows;
  size_t g_size;
  {
    // The writer lock keeps the view and the cut consistent with the
    // dead-point counting. No rows are copied: the view shares the table's
    // chunks (a write to one of them copies it first, row_table.h), so the
    // exclusive section is short and searches resume at once.
    MutexLock w(&write_mu_);
    MutexLock l(&mu_);
    if (!RebuildWanted()) return;
    g_size = identity_->g_size;
    const size_t n = table_.size();
    pf->scale = norm_->value();
    pf->cut = next_doc_;
    pf->docs.resize(n);
    for (size_t i = 0; i < n; ++i) pf->docs[i] = table_.doc(i);
    rows = table_.Freeze();
    building_cut_ = pf->cut;
    building_dead_ = 0;
  }
  const size_t l_size = rows.dim - g_size;
  absl::StatusOr<std::unique_ptr<CandidateSource>> source =
      BuildCandidateSource(spec_, std::move(rows), g_size,
                           WeightOf(pf->scale.m_g, g_size),
                           WeightOf(pf->scale.m_l, l_size));
  MutexLock l(&mu_);
  building_cut_.reset();
  if (!source.ok()) {
    // Searches keep the previous pre-filter (or scan exactly).
    last_build_status_ = source.status();
    return;
  }
  pf->source = *std::move(source);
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

void Index::BackgroundLoop() {
  MutexLock l(&bg_mu_);
  for (;;) {
    bg_cv_.wait(bg_mu_, [this]() ABSL_NO_THREAD_SAFETY_ANALYSIS {
      return stop_ || rebuild_requested_;
    });
    if (stop_) return;
    rebuild_requested_ = false;
    rebuilding_ = true;
    bg_mu_.Unlock();
    Rebuild();
    bool again;
    {
      ReaderMutexLock r(&mu_);
      // Writes during the build may already call for the next one.
      again = RebuildWanted() && last_build_status_.ok();
    }
    bg_mu_.Lock();
    rebuilding_ = false;
    if (again) rebuild_requested_ = true;
    bg_cv_.notify_all();
  }
}

void Index::WaitForPrefilterForTesting() {
  MutexLock l(&bg_mu_);
  bg_cv_.wait(bg_mu_, [this]() ABSL_NO_THREAD_SAFETY_ANALYSIS {
    return stop_ || (!rebuild_requested_ && !rebuilding_);
  });
}

IndexStats Index::Stats() const {
  IndexStats s;
  s.store = store_->Stats();
  ReaderMutexLock r(&mu_);
  s.count = table_.size();
  s.identity = identity_;
  if (norm_) {
    s.normalisers = norm_->value();
    s.normaliser_approximate = norm_->approximate();
    s.normaliser_stale = norm_->stale();
    s.normaliser_anchors = norm_->anchor_count();
  }
  s.prefilter = spec_.ToString();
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
