#include "tests/index/exhaustive_backend.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "absl/container/flat_hash_set.h"
#include "absl/strings/str_cat.h"

namespace radish::index::testing {

uint64_t ExhaustiveEngine::rescaled_vectors() const {
  ReaderMutexLock r(&mu_);
  return rescaled_vectors_;
}

uint64_t ExhaustiveEngine::rescales() const {
  ReaderMutexLock r(&mu_);
  return rescales_;
}

void ExhaustiveEngine::Scale(const float* raw, float* out) const {
  const size_t g = identity_->g_size, l = identity_->l_size;
  const float w_g = static_cast<float>(InverseOrZero(scale_.m_g) / g);
  const float w_l = static_cast<float>(InverseOrZero(scale_.m_l) / l);
  for (size_t i = 0; i < g; ++i) out[i] = raw[i] * w_g;
  for (size_t i = g; i < g + l; ++i) out[i] = raw[i] * w_l;
}

void ExhaustiveEngine::Remove(absl::string_view id) {
  auto it = rows_.id_to_row.find(id);
  if (it == rows_.id_to_row.end()) return;
  const size_t hole = it->second, last = rows_.size() - 1;
  rows_.id_to_row.erase(it);
  if (hole != last) {
    std::copy_n(rows_.raw.begin() + last * rows_.dim, rows_.dim,
                rows_.raw.begin() + hole * rows_.dim);
    std::copy_n(rows_.scaled.begin() + last * rows_.dim, rows_.dim,
                rows_.scaled.begin() + hole * rows_.dim);
    rows_.ids[hole] = std::move(rows_.ids[last]);
    rows_.id_to_row[rows_.ids[hole]] = hole;
  }
  rows_.ids.pop_back();
  rows_.raw.resize(last * rows_.dim);
  rows_.scaled.resize(last * rows_.dim);
  records_.erase(id);
}

class ExhaustiveBackend::View final : public BackendView {
 public:
  explicit View(const ExhaustiveEngine& e) : e_(e) {}

  const std::optional<DescriptorIdentity>& identity() const override
      ABSL_NO_THREAD_SAFETY_ANALYSIS {
    return e_.identity_;
  }
  const RowSet& rows() const override ABSL_NO_THREAD_SAFETY_ANALYSIS {
    return e_.rows_;
  }
  std::optional<size_t> FindId(absl::string_view id) const override
      ABSL_NO_THREAD_SAFETY_ANALYSIS {
    auto it = e_.rows_.id_to_row.find(id);
    if (it == e_.rows_.id_to_row.end()) return std::nullopt;
    return it->second;
  }
  Normalisers normalisers() const override ABSL_NO_THREAD_SAFETY_ANALYSIS {
    return e_.scale_;
  }
  // What a vector engine answers: the `count` nearest scaled vectors to the
  // scaled query in plain L1, by brute force.
  absl::StatusOr<std::optional<std::vector<size_t>>> Propose(
      const float* query, size_t count,
      int /*checks*/) const override ABSL_NO_THREAD_SAFETY_ANALYSIS {
    const ExhaustiveEngine::Rows& rows = e_.rows_;
    std::vector<float> q(rows.dim);
    e_.Scale(query, q.data());
    std::vector<std::pair<double, size_t>> scored(rows.size());
    for (size_t r = 0; r < rows.size(); ++r) {
      const float* v = rows.scaled.data() + r * rows.dim;
      double d = 0;
      for (size_t i = 0; i < rows.dim; ++i) d += std::fabs(v[i] - q[i]);
      scored[r] = {d, r};
    }
    count = std::min(count, scored.size());
    std::partial_sort(scored.begin(), scored.begin() + count, scored.end());
    std::vector<size_t> out;
    out.reserve(count);
    for (size_t i = 0; i < count; ++i) out.push_back(scored[i].second);
    return out;
  }

 private:
  const ExhaustiveEngine& e_;
};

std::optional<std::string> ExhaustiveBackend::GetMeta(
    absl::string_view key) const {
  ReaderMutexLock r(&engine_->mu_);
  auto it = engine_->meta_.find(key);
  if (it == engine_->meta_.end()) return std::nullopt;
  return it->second;
}

void ExhaustiveBackend::RescaleLocked(ExhaustiveEngine& e, Normalisers m) {
  if (m.m_g == e.scale_.m_g && m.m_l == e.scale_.m_l) return;
  e.scale_ = m;
  ++e.rescales_;
  ExhaustiveEngine::Rows& rows = e.rows_;
  for (size_t r = 0; r < rows.size(); ++r) {
    e.Scale(rows.raw.data() + r * rows.dim, rows.scaled.data() + r * rows.dim);
  }
  e.rescaled_vectors_ += rows.size();
}

absl::Status ExhaustiveBackend::Write(WriteBatch batch,
                                      Normalisers normalisers) {
  ExhaustiveEngine& e = *engine_;
  MutexLock l(&e.mu_);
  // The engine checks the batch on its own too: a bad one changes nothing.
  if (absl::Status s = ValidateBatch(
          batch.puts, e.identity_.has_value() ? &*e.identity_ : nullptr);
      !s.ok()) {
    return s;
  }
  absl::flat_hash_set<absl::string_view> seen;
  for (const DescriptorRecord& r : batch.puts) seen.insert(r.id);
  for (const std::string& id : batch.deletes) {
    if (!seen.insert(id).second) {
      return absl::InvalidArgumentError(
          absl::StrCat("id '", id, "' appears more than once in one batch"));
    }
    if (!e.records_.contains(id)) {
      return absl::NotFoundError(
          absl::StrCat("cannot delete '", id, "': no such id"));
    }
  }
  if (!e.identity_ && !batch.puts.empty()) {
    e.identity_ = batch.puts.front().descriptor.identity();
    e.rows_.dim = e.identity_->g_size + e.identity_->l_size;
  }
  for (const std::string& id : batch.deletes) e.Remove(id);
  if (e.identity_) RescaleLocked(e, normalisers);
  ExhaustiveEngine::Rows& rows = e.rows_;
  for (DescriptorRecord& rec : batch.puts) {
    e.Remove(rec.id);
    const size_t r = rows.size();
    rows.ids.push_back(rec.id);
    rows.id_to_row[rec.id] = r;
    const Descriptor& d = rec.descriptor;
    rows.raw.insert(rows.raw.end(), d.g.begin(), d.g.end());
    rows.raw.insert(rows.raw.end(), d.l.begin(), d.l.end());
    rows.scaled.resize(rows.raw.size());
    e.Scale(rows.raw.data() + r * rows.dim, rows.scaled.data() + r * rows.dim);
    e.records_[rec.id] = std::move(rec);
  }
  for (auto& [key, value] : batch.meta) e.meta_[key] = std::move(value);
  ++e.writes_;
  return absl::OkStatus();
}

void ExhaustiveBackend::Rescale(Normalisers normalisers) {
  MutexLock l(&engine_->mu_);
  if (engine_->identity_) RescaleLocked(*engine_, normalisers);
}

absl::Status ExhaustiveBackend::ScanAfter(
    absl::string_view after,
    absl::FunctionRef<absl::Status(const DescriptorRecord&)> fn) const {
  ReaderMutexLock r(&engine_->mu_);
  std::vector<const DescriptorRecord*> sorted;
  for (const auto& [id, record] : engine_->records_) {
    if (id > after) sorted.push_back(&record);
  }
  std::sort(sorted.begin(), sorted.end(),
            [](const DescriptorRecord* a, const DescriptorRecord* b) {
              return a->id < b->id;
            });
  for (const DescriptorRecord* record : sorted) {
    if (absl::Status s = fn(*record); !s.ok()) return s;
  }
  return absl::OkStatus();
}

absl::StatusOr<DescriptorRecord> ExhaustiveBackend::Get(
    absl::string_view id) const {
  ReaderMutexLock r(&engine_->mu_);
  auto it = engine_->records_.find(id);
  if (it == engine_->records_.end()) {
    return absl::NotFoundError(absl::StrCat("no item with id '", id, "'"));
  }
  return it->second;
}

absl::Status ExhaustiveBackend::Read(
    absl::FunctionRef<absl::Status(const BackendView&)> fn) const {
  ReaderMutexLock r(&engine_->mu_);
  return fn(View(*engine_));
}

BackendStats ExhaustiveBackend::Stats() const {
  ReaderMutexLock r(&engine_->mu_);
  const ExhaustiveEngine& e = *engine_;
  BackendStats s;
  s.prefilter = "exhaustive";
  s.prefilter_items = e.rows_.size();
  s.memory_bytes =
      (e.rows_.raw.capacity() + e.rows_.scaled.capacity()) * sizeof(float);
  s.store.kind = "exhaustive";
  s.store.count = e.records_.size();
  s.store.last_sequence = e.writes_;
  return s;
}

}  // namespace radish::index::testing
