// BackgroundTask: one kind of background work (a log compaction, a
// pre-filter rebuild) run on a thread of its own whenever it is requested.
// Requests made before a run starts are served by that one run; a request
// made during a run runs it once more afterwards. Destruction drops a
// pending request, lets a run in progress finish, and joins the thread.
//
// Thread-safe.
#ifndef RADISH_INDEX_BACKGROUND_TASK_H_
#define RADISH_INDEX_BACKGROUND_TASK_H_

#include <functional>
#include <thread>

#include "absl/base/thread_annotations.h"
#include "index/sync.h"

namespace radish::index {

class BackgroundTask {
 public:
  // `run` does the work and returns whether to run again at once (the work
  // it found calls for more). It runs without the task's lock held.
  explicit BackgroundTask(std::function<bool()> run);
  ~BackgroundTask();
  BackgroundTask(const BackgroundTask&) = delete;
  BackgroundTask& operator=(const BackgroundTask&) = delete;

  void Request() ABSL_LOCKS_EXCLUDED(mu_);
  // Blocks until no run is requested or in progress.
  void WaitForIdle() ABSL_LOCKS_EXCLUDED(mu_);

 private:
  void Loop() ABSL_LOCKS_EXCLUDED(mu_);

  const std::function<bool()> run_;
  Mutex mu_;
  CondVar cv_;
  bool stop_ ABSL_GUARDED_BY(mu_) = false;
  bool requested_ ABSL_GUARDED_BY(mu_) = false;
  bool running_ ABSL_GUARDED_BY(mu_) = false;
  // Last: started once the members it reads are.
  std::thread thread_;
};

}  // namespace radish::index

#endif  // RADISH_INDEX_BACKGROUND_TASK_H_
