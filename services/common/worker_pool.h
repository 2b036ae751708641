// WorkerPool: threads that run a service's blocking work (rendering, searches,
// fsyncs) off the gRPC reaction threads, behind a bounded queue, so that an
// overloaded server answers RESOURCE_EXHAUSTED instead of queueing forever.
//
// Thread-safe. Shutdown() runs what is queued, then joins; Submit after it is
// UNAVAILABLE.
#ifndef RADISH_SERVICES_COMMON_WORKER_POOL_H_
#define RADISH_SERVICES_COMMON_WORKER_POOL_H_

#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"

namespace radish {

struct WorkerPoolOptions {
  int threads = 1;      // >= 1
  int queue_depth = 1;  // tasks that may wait beyond the running ones
  // Names the queue and its flag in the RESOURCE_EXHAUSTED message, e.g.
  // "render queue (--queue_depth)".
  std::string queue_name = "work queue";
  // Runs on each worker thread, with its index, before the thread takes any
  // task: per-thread state (a renderer context) is made here.
  std::function<absl::Status(int)> thread_init;
};

class WorkerPool {
 public:
  // Starts the threads and waits for every thread_init. Errors: the first
  // thread_init failure (the pool is then shut down).
  static absl::StatusOr<std::unique_ptr<WorkerPool>> Create(
      WorkerPoolOptions options);
  ~WorkerPool();  // Shutdown()

  // Queues `task`. RESOURCE_EXHAUSTED when the queue is full, UNAVAILABLE
  // after Shutdown. With `bypass_limit` (for callers that bound their own
  // in-flight work: stream items) the task goes to a second queue of its
  // own, without a limit, and never counts against the first; while both
  // hold tasks the workers take from each in turn, so a burst of stream items
  // neither fills the queue for other calls nor keeps them waiting behind.
  absl::Status Submit(std::function<void()> task, bool bypass_limit = false)
      ABSL_LOCKS_EXCLUDED(mu_);
  void Shutdown() ABSL_LOCKS_EXCLUDED(mu_);  // idempotent

  int threads() const { return static_cast<int>(threads_.size()); }
  int queue_depth() const { return static_cast<int>(queue_depth_); }
  // True while the limited queue is full (a Submit would be refused).
  bool full() const ABSL_LOCKS_EXCLUDED(mu_);

 private:
  explicit WorkerPool(const WorkerPoolOptions& options);
  void Loop() ABSL_LOCKS_EXCLUDED(mu_);
  // What a worker waits for: a task, or the stop.
  bool HasTaskOrStop() const ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    return stop_ || !queue_.empty() || !bypass_.empty();
  }

  const size_t queue_depth_;
  const std::string queue_name_;
  mutable absl::Mutex mu_;
  std::deque<std::function<void()>> queue_ ABSL_GUARDED_BY(mu_);
  std::deque<std::function<void()>> bypass_ ABSL_GUARDED_BY(mu_);
  bool bypass_next_ ABSL_GUARDED_BY(mu_) = false;  // whose turn, when both
  bool stop_ ABSL_GUARDED_BY(mu_) = false;
  std::vector<std::thread> threads_;
};

}  // namespace radish

#endif  // RADISH_SERVICES_COMMON_WORKER_POOL_H_
