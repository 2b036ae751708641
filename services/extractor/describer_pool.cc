#include "services/extractor/describer_pool.h"

#include <thread>
#include <utility>

#include "absl/synchronization/mutex.h"

namespace radish {
namespace {

// The Describer of the worker thread running this code. A thread_local owner
// destroys it on its own thread at exit, where its EGL context is current.
thread_local std::unique_ptr<Describer> worker_describer;

}  // namespace

absl::StatusOr<std::unique_ptr<DescriberPool>> DescriberPool::Create(
    DescriberPoolOptions options) {
  const int workers =
      options.workers > 0
          ? options.workers
          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::unique_ptr<DescriberPool> pool(new DescriberPool());
  absl::Mutex name_mu;
  absl::StatusOr<std::unique_ptr<WorkerPool>> workers_pool = WorkerPool::Create(
      {.threads = workers,
       .queue_depth =
           options.queue_depth > 0 ? options.queue_depth : 4 * workers,
       .queue_name = "render queue (--queue_depth)",
       .thread_init = [&](int) -> absl::Status {
         absl::StatusOr<std::unique_ptr<Describer>> d =
             Describer::Create(options.renderer);
         if (!d.ok()) return d.status();
         worker_describer = *std::move(d);
         absl::MutexLock lock(&name_mu);
         pool->renderer_name_ = worker_describer->renderer_name();
         return absl::OkStatus();
       }});
  if (!workers_pool.ok()) return workers_pool.status();
  pool->pool_ = *std::move(workers_pool);
  return pool;
}

absl::Status DescriberPool::Submit(Job job, bool bypass_limit) {
  // Counted before it is queued, so a worker's decrement never comes first.
  queued_.fetch_add(1, std::memory_order_relaxed);
  absl::Status s = pool_->Submit(
      [this, job = std::move(job)] {
        queued_.fetch_sub(1, std::memory_order_relaxed);
        job(*worker_describer);
      },
      bypass_limit);
  if (!s.ok()) queued_.fetch_sub(1, std::memory_order_relaxed);
  return s;
}

}  // namespace radish
