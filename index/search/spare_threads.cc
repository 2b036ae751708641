#include "index/search/spare_threads.h"

#include <algorithm>

namespace radish::index {

thread_local int SpareThreads::keep_here_ = 0;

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
