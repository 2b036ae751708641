// A fixed pool of worker threads, each owning one Describer (and so one
// renderer context, created on that thread and kept for its lifetime), with a
// bounded job queue.
//
// Thread-safe. Jobs run on a worker and receive its Describer; they must not
// block on other jobs.
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIBER_POOL_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIBER_POOL_H_

#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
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

  ~DescriberPool();  // Shutdown()

  // Queues a job. ResourceExhaustedError when the queue is full (unless
  // `bypass_limit`, for streams that bound their own in-flight items),
  // UnavailableError after Shutdown().
  absl::Status Submit(Job job, bool bypass_limit = false);

  // Runs every queued job, then joins the workers. Idempotent.
  void Shutdown();

  int workers() const { return static_cast<int>(threads_.size()); }
  int queue_depth() const { return queue_depth_; }
  const std::string& renderer_name() const { return renderer_name_; }

 private:
  explicit DescriberPool(int queue_depth) : queue_depth_(queue_depth) {}
  void WorkerLoop(std::unique_ptr<Describer> describer);

  const int queue_depth_;
  std::string renderer_name_;
  std::vector<std::thread> threads_;

  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<Job> queue_ ABSL_GUARDED_BY(mu_);
  bool stopping_ ABSL_GUARDED_BY(mu_) = false;
};

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIBER_POOL_H_
