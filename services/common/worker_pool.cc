#include "services/common/worker_pool.h"

#include <algorithm>
#include <utility>

#include "absl/strings/str_cat.h"

namespace radish {

WorkerPool::WorkerPool(const WorkerPoolOptions& options)
    : queue_depth_(static_cast<size_t>(std::max(options.queue_depth, 1))),
      queue_name_(options.queue_name) {}

absl::StatusOr<std::unique_ptr<WorkerPool>> WorkerPool::Create(
    WorkerPoolOptions options) {
  std::unique_ptr<WorkerPool> pool(new WorkerPool(options));
  const int threads = std::max(options.threads, 1);
  absl::Mutex start_mu;
  int started = 0;           // under start_mu
  absl::Status first_error;  // under start_mu
  pool->threads_.reserve(threads);
  for (int i = 0; i < threads; ++i) {
    pool->threads_.emplace_back([&, i, p = pool.get()] {
      absl::Status s =
          options.thread_init ? options.thread_init(i) : absl::OkStatus();
      {
        absl::MutexLock lock(&start_mu);
        if (!s.ok() && first_error.ok()) first_error = s;
        ++started;
      }
      // A thread whose init failed takes no tasks; Create shuts down.
      if (s.ok()) p->Loop();
    });
  }
  absl::Status error;
  {
    auto all_started = [&] { return started == threads; };
    absl::MutexLock lock(&start_mu, absl::Condition(&all_started));
    error = first_error;
  }
  if (!error.ok()) {
    pool->Shutdown();
    return error;
  }
  return pool;
}

WorkerPool::~WorkerPool() { Shutdown(); }

absl::Status WorkerPool::Submit(std::function<void()> task, bool bypass_limit) {
  absl::MutexLock lock(&mu_);
  if (stop_) return absl::UnavailableError("the server is shutting down");
  if (bypass_limit) {
    bypass_.push_back(std::move(task));
  } else if (queue_.size() >= queue_depth_) {
    return absl::ResourceExhaustedError(
        absl::StrCat(queue_name_, " full: ", queue_depth_,
                     " calls are already waiting for a worker; retry later "
                     "or with fewer concurrent calls"));
  } else {
    queue_.push_back(std::move(task));
  }
  return absl::OkStatus();
}

bool WorkerPool::full() const {
  absl::MutexLock lock(&mu_);
  return queue_.size() >= queue_depth_;
}

void WorkerPool::Shutdown() {
  {
    absl::MutexLock lock(&mu_);
    stop_ = true;
  }
  for (std::thread& t : threads_) {
    if (t.joinable()) t.join();
  }
}

void WorkerPool::Loop() {
  for (;;) {
    std::function<void()> task;
    {
      absl::MutexLock lock(&mu_,
                           absl::Condition(this, &WorkerPool::HasTaskOrStop));
      // Drain before stopping: every queued task finishes its call.
      if (queue_.empty() && bypass_.empty()) return;
      // Each queue in turn while both wait; otherwise whichever does.
      const bool from_bypass =
          queue_.empty() || (!bypass_.empty() && bypass_next_);
      std::deque<std::function<void()>>& q = from_bypass ? bypass_ : queue_;
      bypass_next_ = !from_bypass;
      task = std::move(q.front());
      q.pop_front();
    }
    task();
  }
}

}  // namespace radish
