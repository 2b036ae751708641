#include "index/search/context_cache.h"

#include <utility>

namespace radish::index {

ContextCache::ContextCache(size_t sync_max_items, bool background,
                           Compute compute)
    : sync_max_items_(sync_max_items),
      background_(background),
      compute_(std::move(compute)) {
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

void ContextCache::Store(std::shared_ptr<const ContextRadii> radii) {
  MutexLock l(&mu_);
  // A slower computation never replaces a newer one.
  if (radii_ && radii_->key == radii->key &&
      radii_->generation > radii->generation) {
    return;
  }
  radii_ = std::move(radii);
}

absl::StatusOr<std::shared_ptr<const ContextRadii>> ContextCache::Get(
    ContextKey key, uint64_t generation, size_t items,
    absl::FunctionRef<absl::StatusOr<ContextRadii>()> compute_now) {
  auto current = [&]() -> std::shared_ptr<const ContextRadii> {
    MutexLock l(&mu_);
    if (radii_ && radii_->key == key) return radii_;
    return nullptr;
  };
  std::shared_ptr<const ContextRadii> cached = current();
  if (cached && cached->generation == generation) return cached;
  if (items <= sync_max_items_ || !background_) {
    MutexLock c(&compute_mu_);
    cached = current();  // another search may have computed them meanwhile
    if (cached && cached->generation == generation) return cached;
    absl::StatusOr<ContextRadii> radii = compute_now();
    if (!radii.ok()) return radii.status();
    radii->generation = generation;
    auto fresh = std::make_shared<const ContextRadii>(*std::move(radii));
    Store(fresh);
    return fresh;
  }
  {
    MutexLock l(&bg_mu_);
    requested_ = key;
    bg_cv_.notify_all();
  }
  if (cached) return cached;
  auto empty = std::make_shared<ContextRadii>();
  empty->key = key;
  return std::shared_ptr<const ContextRadii>(std::move(empty));
}

void ContextCache::Loop() {
  MutexLock l(&bg_mu_);
  for (;;) {
    bg_cv_.wait(bg_mu_, [this]() ABSL_NO_THREAD_SAFETY_ANALYSIS {
      return stop_.load() || requested_.has_value();
    });
    if (stop_) return;
    const ContextKey key = *requested_;
    requested_.reset();
    refreshing_ = true;
    bg_mu_.Unlock();
    absl::StatusOr<ContextRadii> radii = compute_(key, stop_);
    if (radii.ok())
      Store(std::make_shared<const ContextRadii>(*std::move(radii)));
    bg_mu_.Lock();
    refreshing_ = false;
    bg_cv_.notify_all();
  }
}

size_t ContextCache::size() const {
  MutexLock l(&mu_);
  return radii_ ? radii_->by_id.size() : 0;
}

void ContextCache::WaitForIdleForTesting() {
  MutexLock l(&bg_mu_);
  bg_cv_.wait(bg_mu_, [this]() ABSL_NO_THREAD_SAFETY_ANALYSIS {
    return stop_.load() || (!requested_.has_value() && !refreshing_);
  });
}

}  // namespace radish::index
