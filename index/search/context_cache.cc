#include "index/search/context_cache.h"

#include <chrono>
#include <utility>

namespace radish::index {
namespace {

bool SameNormalisers(const Normalisers& a, const Normalisers& b) {
  return a.m_g == b.m_g && a.m_l == b.m_l;
}

}  // namespace

ContextCache::ContextCache(size_t sync_max_items, bool background, Hooks hooks)
    : sync_max_items_(sync_max_items),
      background_(background),
      hooks_(std::move(hooks)) {
  if (background_) thread_ = std::thread([this] { Loop(); });
}

ContextCache::~ContextCache() {
  {
    MutexLock l(&bg_mu_);
    stop_ = true;
    bg_cv_.notify_all();
  }
  if (thread_.joinable()) thread_.join();
}

void ContextCache::Publish(std::shared_ptr<ContextTable> table) {
  const uint64_t generation = table->generation;
  {
    MutexLock l(&mu_);
    // A slower computation never replaces a newer one.
    if (table_ && table_->key == table->key &&
        table_->generation > table->generation) {
      return;
    }
    table->serial = ++published_;
    table_ = std::move(table);
  }
  MutexLock b(&bg_mu_);
  // Writes up to the table's generation are in it.
  while (!pending_.empty() && pending_.front().generation <= generation) {
    pending_.pop_front();
  }
  if (noted_generation_ < generation) noted_generation_ = generation;
  bg_cv_.notify_all();
}

absl::Status ContextCache::Use(
    ContextKey key, uint64_t generation, size_t items, const Normalisers& m,
    absl::FunctionRef<absl::StatusOr<ContextTable>()> compute_now,
    absl::FunctionRef<void(const ContextTable&)> use) {
  auto fresh = [&](const ContextTable* t) {
    return t != nullptr && t->key == key && SameNormalisers(t->m, m) &&
           t->generation == generation;
  };
  {
    ReaderMutexLock r(&mu_);
    if (fresh(table_.get())) {
      use(*table_);
      return absl::OkStatus();
    }
  }
  if (items <= sync_max_items_ || !background_) {
    MutexLock c(&compute_mu_);
    bool computed = false;
    {
      ReaderMutexLock r(&mu_);
      computed = fresh(table_.get());  // another search may have done it
    }
    std::shared_ptr<ContextTable> mine;
    if (!computed) {
      const auto start = std::chrono::steady_clock::now();
      absl::StatusOr<ContextTable> table = compute_now();
      if (!table.ok()) return table.status();
      table->key = key;
      table->m = m;
      table->generation = generation;
      mine = std::make_shared<ContextTable>(*std::move(table));
      Publish(mine);
      CountRecomputation(start);
    }
    // Under the lock, so the background thread does not change it meanwhile.
    ReaderMutexLock r(&mu_);
    use(mine ? *mine : *table_);
    return absl::OkStatus();
  }
  ReaderMutexLock r(&mu_);
  const ContextTable* t = table_ && table_->key == key ? table_.get() : nullptr;
  {
    MutexLock b(&bg_mu_);
    normalisers_differ_ = t != nullptr && !SameNormalisers(t->m, m);
    // Whole: nothing for this key, other normalisers, or writes that were
    // never noted (a bulk load); unless one for this key is running (its
    // result is checked again by the next search).
    if ((t == nullptr || normalisers_differ_ ||
         noted_generation_ < generation) &&
        recomputing_ != key) {
      requested_ = key;
      bg_cv_.notify_all();
    }
  }
  if (t != nullptr) {
    use(*t);
  } else {
    ContextTable empty;
    empty.key = key;
    use(empty);
  }
  return absl::OkStatus();
}

bool ContextCache::tracking() const {
  {
    ReaderMutexLock r(&mu_);
    if (table_) return true;
  }
  MutexLock b(&bg_mu_);
  return recomputing_.has_value() || requested_.has_value();
}

void ContextCache::NoteWrites(std::vector<ContextWrite> writes,
                              uint64_t generation) {
  MutexLock b(&bg_mu_);
  if (noted_generation_ + 1 == generation || noted_generation_ == generation) {
    noted_generation_ = generation;
  }
  if (!background_) return;  // Use recomputes whole
  for (ContextWrite& w : writes) {
    pending_.push_back({generation, std::move(w)});
  }
  bg_cv_.notify_all();
}

void ContextCache::Loop() {
  MutexLock l(&bg_mu_);
  for (;;) {
    bg_cv_.wait(bg_mu_, [this]() ABSL_NO_THREAD_SAFETY_ANALYSIS {
      return stop_.load() || requested_.has_value() || !pending_.empty();
    });
    if (stop_) return;
    std::optional<ContextKey> recompute = requested_;
    requested_.reset();
    busy_ = true;
    recomputing_ = recompute;
    bg_mu_.Unlock();
    Step(recompute);
    bg_mu_.Lock();
    busy_ = false;
    recomputing_.reset();
    bg_cv_.notify_all();
  }
}

void ContextCache::Step(std::optional<ContextKey> recompute) {
  if (recompute) {
    const auto start = std::chrono::steady_clock::now();
    absl::StatusOr<ContextTable> table = hooks_.compute_all(*recompute, stop_);
    if (!table.ok()) return;
    auto computed = std::make_shared<ContextTable>(*std::move(table));
    Publish(computed);
    CountRecomputation(start);
    // Only this thread changes a published table, so it reads it unlocked.
    if (hooks_.published && computed->serial != 0) hooks_.published(*computed);
    return;
  }
  std::shared_ptr<ContextTable> table;
  {
    ReaderMutexLock r(&mu_);
    table = table_;
  }
  // One committed batch: its writes share a generation.
  std::vector<ContextWrite> batch;
  uint64_t generation = 0;
  {
    MutexLock b(&bg_mu_);
    if (pending_.empty()) return;
    generation = pending_.front().generation;
    while (!pending_.empty() && pending_.front().generation == generation) {
      batch.push_back(std::move(pending_.front().write));
      pending_.pop_front();
    }
    // Writes with nothing to update, or already in the table, are done.
    if (!table || generation <= table->generation) return;
    // More writes than items: one whole recomputation costs less.
    if (batch.size() + pending_.size() > table->by_id.size()) {
      requested_ = table->key;
      return;
    }
  }
  for (const ContextWrite& write : batch) {
    if (stop_.load()) return;
    // Only this thread changes a published table, so it reads it unlocked.
    absl::StatusOr<ContextChanges> changes = hooks_.apply(*table, write);
    if (!changes.ok()) {
      MutexLock b(&bg_mu_);
      requested_ = table->key;  // start again from the set as it is
      return;
    }
    MutexLock l(&mu_);
    if (table_ != table) return;  // replaced meanwhile
    for (const std::string& id : changes->erase) table->by_id.erase(id);
    for (auto& [id, n] : changes->set) table->by_id[id] = std::move(n);
  }
  MutexLock l(&mu_);
  if (table_ == table) {
    table->generation = std::max(table->generation, generation);
  }
}

void ContextCache::CountRecomputation(
    std::chrono::steady_clock::time_point start) {
  MutexLock b(&bg_mu_);
  ++recomputations_;
  last_recompute_seconds_ =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
}

ContextCacheStats ContextCache::Stats() const {
  ContextCacheStats s;
  {
    ReaderMutexLock r(&mu_);
    s.radii = table_ ? table_->by_id.size() : 0;
  }
  MutexLock b(&bg_mu_);
  s.pending = pending_.size();
  s.recomputing = recomputing_.has_value() || requested_.has_value();
  s.normalisers_differ = normalisers_differ_;
  s.recomputations = recomputations_;
  s.last_recompute_seconds = last_recompute_seconds_;
  return s;
}

bool ContextCache::Idle() const {
  return stop_.load() ||
         (!requested_.has_value() && pending_.empty() && !busy_);
}

void ContextCache::WaitForIdleForTesting() {
  MutexLock l(&bg_mu_);
  bg_cv_.wait(bg_mu_,
              [this]() ABSL_NO_THREAD_SAFETY_ANALYSIS { return Idle(); });
}

}  // namespace radish::index
