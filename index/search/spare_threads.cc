#include "index/search/spare_threads.h"

#include <algorithm>
#include <chrono>
#include <utility>

namespace radish::index {
namespace {

// A lease's states. The lent thread moves kWaiting to kIdle (arrived),
// kTask to kDone, and kIdle to kLeft (given back); the leasing thread
// kIdle to kTask, kDone to kIdle, and kWaiting or kIdle to kEnd.
enum LeaseState : int { kWaiting, kIdle, kTask, kDone, kLeft, kEnd };

void Pause() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

}  // namespace

thread_local int SpareThreads::keep_here_ = 0;
thread_local SpareThreads::Lease* SpareThreads::lease_ = nullptr;
std::atomic<int> SpareThreads::busy_{0};
std::atomic<size_t> SpareThreads::split_handed_{0};
std::atomic<bool> SpareThreads::lending_{true};

struct SpareThreads::Lease::Slot {
  std::atomic<int> state{kWaiting};
  // The half handed over (valid in kTask).
  const absl::FunctionRef<void(size_t, size_t)>* part = nullptr;
  size_t begin = 0, end = 0;
  SpareThreads* pool = nullptr;
  struct ServeFn {
    Slot* slot;
    void operator()() const { slot->Serve(); }
  } serve{this};
  Half half{serve};

  // The lent thread's loop: take halves until the lease ends or the
  // machine gets crowded. Spins, with a yield now and then so that a
  // thread the scheduler puts beside it still runs.
  void Serve() {
    int expected = kWaiting;
    if (state.compare_exchange_strong(expected, kIdle)) {
      for (unsigned spins = 1;; ++spins) {
        const int now = state.load(std::memory_order_acquire);
        if (now == kEnd) break;
        if (now == kTask) {
          (*part)(begin, end);
          split_handed_.fetch_add(1, std::memory_order_relaxed);
          state.store(kDone, std::memory_order_release);
          continue;
        }
        if (now == kIdle && pool->Crowded()) {
          expected = kIdle;
          if (state.compare_exchange_strong(expected, kLeft)) {
            pool->lent_.fetch_sub(1);  // given back: the lease is not lent
            break;
          }
          continue;
        }
        Pause();
        if (spins % 1024 == 0) std::this_thread::yield();
      }
    }
    // Ended (kEnd): the lease counted its thread back itself.
  }
};

SpareThreads::Lease::Lease(SpareThreads& pool)
    : outer_(lease_), counted_(outer_ == nullptr && keep_here_ == 0) {
  lease_ = this;
  // An inner lease shares the outer one's thread; one under KeepHalvesHere
  // has none. Either way this thread counts already.
  if (!counted_) {
    if (outer_ != nullptr) slot_ = outer_->slot_;
    return;
  }
  busy_.fetch_add(1);
  if (!lending_.load(std::memory_order_relaxed) || !pool.CoreFree()) return;
  auto slot = std::make_shared<Slot>();
  slot->pool = &pool;
  {
    // A thread still on its way back from the last lease counts as free:
    // it takes this one as soon as it is back, without sleeping.
    std::lock_guard<std::mutex> l(pool.mu_);
    if (pool.stop_ ||
        pool.lent_.load() + pool.pending_.size() >= pool.threads_.size()) {
      return;
    }
    pool.lent_.fetch_add(1);
    slot->half.self = slot;
    pool.pending_.push_back(&slot->half);
    pool.pushed_.fetch_add(1);
  }
  pool.work_.notify_one();
  slot_ = std::move(slot);
}

SpareThreads::Lease::~Lease() {
  if (counted_ && slot_ != nullptr) {
    int now = slot_->state.load();
    while (now == kWaiting || now == kIdle) {
      if (slot_->state.compare_exchange_weak(now, kEnd)) {
        slot_->pool->lent_.fetch_sub(1);  // its thread is free again
        break;
      }
    }
  }
  lease_ = outer_;
  if (counted_) busy_.fetch_sub(1);
}

void SpareThreads::Linger(size_t seen) const {
  const auto until = std::chrono::steady_clock::now() + kLinger;
  for (unsigned spins = 1;; ++spins) {
    if (pushed_.load(std::memory_order_relaxed) != seen) return;
    if (spins % 64 == 0 &&
        (!CoreFree() || std::chrono::steady_clock::now() >= until)) {
      return;
    }
    Pause();
  }
}

int SpareThreads::BusyCores() const {
  return busy_.load(std::memory_order_relaxed) +
         lent_.load(std::memory_order_relaxed);
}

int SpareThreads::Cores() const {
  return static_cast<int>(threads_.size()) + 1;
}

void SpareThreads::Split(size_t n,
                         absl::FunctionRef<void(size_t, size_t)> part) {
  Lease::Slot* slot =
      lease_ != nullptr && keep_here_ == 0 ? lease_->slot_.get() : nullptr;
  if (slot == nullptr || n < 2 ||
      slot->state.load(std::memory_order_acquire) != kIdle) {
    part(0, n);
    return;
  }
  const size_t mid = n / 2;
  slot->part = &part;
  slot->begin = mid;
  slot->end = n;
  int expected = kIdle;
  if (!slot->state.compare_exchange_strong(expected, kTask,
                                           std::memory_order_acq_rel)) {
    part(0, n);  // given back meanwhile
    return;
  }
  part(0, mid);
  while (slot->state.load(std::memory_order_acquire) != kDone) Pause();
  slot->state.store(kIdle, std::memory_order_release);
}

void SpareThreads::SetLending(bool lend) { lending_ = lend; }

size_t SpareThreads::split_handed() {
  return split_handed_.load(std::memory_order_relaxed);
}

SpareThreads::SpareThreads(size_t threads) {
  threads_.reserve(threads);
  for (size_t t = 0; t < threads; ++t)
    threads_.emplace_back([this] { Work(); });
}

SpareThreads::~SpareThreads() {
  {
    std::lock_guard<std::mutex> l(mu_);
    stop_ = true;
  }
  work_.notify_all();
  for (std::thread& t : threads_) t.join();
}

void SpareThreads::RunPair(absl::FunctionRef<void()> first,
                           absl::FunctionRef<void()> second) {
  if (keep_here_ == 0 && lease_ != nullptr && lease_->slot_ != nullptr) {
    // This thread has a spare thread lent already (spinning, or gone back):
    // the pair goes to it as two halves, and stays here if it cannot.
    Split(2, [&](size_t begin, size_t end) {
      if (begin == 0) first();
      if (end == 2) second();
    });
    return;
  }
  Half half{second};
  bool handed = false;
  if (keep_here_ == 0) {
    std::lock_guard<std::mutex> l(mu_);
    if (idle_ > pending_.size() && !stop_) {
      pending_.push_back(&half);
      ++handed_;
      handed = true;
    }
  }
  if (handed) work_.notify_one();
  first();
  if (!handed) {
    second();
    return;
  }
  std::unique_lock<std::mutex> l(mu_);
  done_.wait(l, [&] { return half.done; });
}

size_t SpareThreads::handed() const {
  std::lock_guard<std::mutex> l(mu_);
  return handed_;
}

void SpareThreads::Work() {
  std::unique_lock<std::mutex> l(mu_);
  ++idle_;
  while (true) {
    work_.wait(l, [this] { return stop_ || !pending_.empty(); });
    if (pending_.empty()) break;  // stopping, nothing in hand
    Half* half = pending_.front();
    pending_.pop_front();
    --idle_;
    l.unlock();
    half->run();
    if (half->self != nullptr) {
      // A lease's loop: release it here, outside the lock (it may be the
      // last owner); nobody waits for it.
      std::shared_ptr<void> self = std::move(half->self);
      self.reset();
      l.lock();
      ++idle_;
      const size_t seen = pushed_;
      l.unlock();
      Linger(seen);
      l.lock();
      continue;
    }
    l.lock();
    half->done = true;
    ++idle_;
    done_.notify_all();
  }
  --idle_;
}

SpareThreads& SpareThreads::ForSearches() {
  // Never destroyed: searches may run while the process exits.
  static SpareThreads* const spare =
      new SpareThreads(std::max(1u, std::thread::hardware_concurrency()) - 1);
  return *spare;
}

}  // namespace radish::index
