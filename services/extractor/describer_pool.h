// A WorkerPool whose threads each own one Describer (and so one renderer
// context, created on that thread and kept for its lifetime).
//
// Thread-safe. Jobs run on a worker and receive its Describer; they must not
// block on other jobs.
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIBER_POOL_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIBER_POOL_H_

#include <atomic>
#include <functional>
#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "services/common/worker_pool.h"
#include "services/extractor/descriptor/describe.h"

namespace radish {

struct DescriberPoolOptions {
  int workers = 0;      // 0: one per core
  int queue_depth = 0;  // jobs waiting beyond the running ones; 0: 4 x workers
  RendererKind renderer = RendererKind::kAuto;
};

class DescriberPool {
 public:
  using Job = std::function<void(Describer&)>;

  // Starts the workers and waits until each has its Describer. Errors: the
  // first worker's failure to create its renderer.
  static absl::StatusOr<std::unique_ptr<DescriberPool>> Create(
      DescriberPoolOptions options);

  // Queues a job. ResourceExhaustedError when the queue is full (unless
  // `bypass_limit`, for streams that bound their own in-flight items: those
  // wait in a queue of their own, and the workers take from both in turn, so
  // streams cannot crowd unary calls out; WorkerPool::Submit), and
  // UnavailableError after Shutdown().
  absl::Status Submit(Job job, bool bypass_limit = false);

  // Runs every queued job, then joins the workers. Idempotent.
  void Shutdown() { pool_->Shutdown(); }

  int workers() const { return pool_->threads(); }
  int queue_depth() const { return pool_->queue_depth(); }
  // True while a unary call would find the queue full.
  bool full() const { return pool_->full(); }
  // Jobs submitted and not yet picked up by a worker, at this moment.
  int queued() const { return queued_.load(std::memory_order_relaxed); }
  const std::string& renderer_name() const { return renderer_name_; }

 private:
  DescriberPool() = default;

  std::string renderer_name_;
  std::atomic<int> queued_{0};
  std::unique_ptr<WorkerPool> pool_;
};

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIBER_POOL_H_
