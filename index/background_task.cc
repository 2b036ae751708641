#include "index/background_task.h"

#include <utility>

namespace radish::index {

BackgroundTask::BackgroundTask(std::function<bool()> run)
    : run_(std::move(run)), thread_([this] { Loop(); }) {}

BackgroundTask::~BackgroundTask() {
  {
    MutexLock l(&mu_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void BackgroundTask::Request() {
  {
    MutexLock l(&mu_);
    requested_ = true;
  }
  cv_.notify_all();
}

void BackgroundTask::WaitForIdle() {
  MutexLock l(&mu_);
  cv_.wait(mu_, [this]() ABSL_NO_THREAD_SAFETY_ANALYSIS {
    return stop_ || (!requested_ && !running_);
  });
}

void BackgroundTask::Loop() {
  MutexLock l(&mu_);
  for (;;) {
    cv_.wait(mu_, [this]() ABSL_NO_THREAD_SAFETY_ANALYSIS {
      return stop_ || requested_;
    });
    if (stop_) return;
    requested_ = false;
    running_ = true;
    mu_.Unlock();
    const bool again = run_();
    mu_.Lock();
    running_ = false;
    if (again) requested_ = true;
    cv_.notify_all();
  }
}

}  // namespace radish::index
