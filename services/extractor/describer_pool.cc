#include "services/extractor/describer_pool.h"

#include <utility>

#include "absl/strings/str_cat.h"

namespace radish {

absl::StatusOr<std::unique_ptr<DescriberPool>> DescriberPool::Create(
    DescriberPoolOptions options) {
  int workers = options.workers > 0
                    ? options.workers
                    : std::max(1u, std::thread::hardware_concurrency());
  int depth = options.queue_depth > 0 ? options.queue_depth : 4 * workers;
  std::unique_ptr<DescriberPool> pool(new DescriberPool(depth));

  // Each worker creates its Describer on its own thread (an EGL context is
  // bound to the thread that makes it current) and reports back.
  std::mutex start_mu;
  std::condition_variable start_cv;
  int started = 0;
  absl::Status first_error;
  for (int i = 0; i < workers; ++i) {
    pool->threads_.emplace_back([&, p = pool.get()] {
      absl::StatusOr<std::unique_ptr<Describer>> d =
          Describer::Create(options.renderer);
      {
        std::lock_guard<std::mutex> lock(start_mu);
        if (d.ok()) {
          if (p->renderer_name_.empty())
            p->renderer_name_ = (*d)->renderer_name();
        } else if (first_error.ok()) {
          first_error = d.status();
        }
        ++started;
      }
      start_cv.notify_all();
      if (d.ok()) p->WorkerLoop(*std::move(d));
    });
  }
  std::unique_lock<std::mutex> lock(start_mu);
  start_cv.wait(lock, [&] { return started == workers; });
  if (!first_error.ok()) {
    lock.unlock();
    pool->Shutdown();
    return first_error;
  }
  return pool;
}

DescriberPool::~DescriberPool() { Shutdown(); }

absl::Status DescriberPool::Submit(Job job, bool bypass_limit) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (stopping_) {
      return absl::UnavailableError("the extractor is shutting down");
    }
    if (!bypass_limit && static_cast<int>(queue_.size()) >= queue_depth_) {
      return absl::ResourceExhaustedError(absl::StrCat(
          "render queue full (", queue_depth_,
          " meshes waiting, --queue_depth); retry later or use more workers"));
    }
    queue_.push_back(std::move(job));
  }
  cv_.notify_one();
  return absl::OkStatus();
}

void DescriberPool::Shutdown() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
  }
  cv_.notify_all();
  for (std::thread& t : threads_)
    if (t.joinable()) t.join();
}

void DescriberPool::WorkerLoop(std::unique_ptr<Describer> describer) {
  for (;;) {
    Job job;
    {
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping, and drained
      job = std::move(queue_.front());
      queue_.pop_front();
    }
    job(*describer);
  }
}

}  // namespace radish
