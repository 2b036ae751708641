// SpareThreads: threads that take the second half of a search while they
// are idle, so that one search uses two cores when the machine has them
// free. When every spare thread is busy the caller runs both halves itself:
// what a search finds never depends on the load, only how soon.
//
// Thread-safe.
#ifndef RADISH_INDEX_SEARCH_SPARE_THREADS_H_
#define RADISH_INDEX_SEARCH_SPARE_THREADS_H_

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <mutex>
#include <thread>
#include <vector>

#include "absl/functional/function_ref.h"

namespace radish::index {

class SpareThreads {
 public:
  // `threads` spare threads (0: none, RunPair runs both on the caller).
  explicit SpareThreads(size_t threads);
  ~SpareThreads();  // waits for the halves in hand, then joins

  SpareThreads(const SpareThreads&) = delete;
  SpareThreads& operator=(const SpareThreads&) = delete;

  // Runs first() on this thread, and second() on an idle spare thread if
  // there is one now, else on this thread after first(); returns when both
  // are done. The two must not depend on each other's progress.
  void RunPair(absl::FunctionRef<void()> first,
               absl::FunctionRef<void()> second);

  // How many halves went to a spare thread so far (for tests and benches).
  size_t handed() const;

  // While one lives, RunPair on this thread keeps both halves here: for
  // work that already keeps every core busy (the context radii), where a
  // spare thread would only compete with it. Nestable.
  class KeepHalvesHere {
   public:
    KeepHalvesHere() { ++keep_here_; }
    ~KeepHalvesHere() { --keep_here_; }
    KeepHalvesHere(const KeepHalvesHere&) = delete;
    KeepHalvesHere& operator=(const KeepHalvesHere&) = delete;
  };

  // The process's searches': one spare thread fewer than the cores, made
  // on first use and kept until the process ends.
  static SpareThreads& ForSearches();

 private:
  struct Half {
    absl::FunctionRef<void()> run;
    bool done = false;
  };

  void Work();

  static thread_local int keep_here_;

  mutable std::mutex mu_;
  std::condition_variable work_;  // a half waits, or stop_
  std::condition_variable done_;  // a half is done
  std::deque<Half*> pending_;     // guarded by mu_
  size_t idle_ = 0;               // guarded by mu_
  size_t handed_ = 0;             // guarded by mu_
  bool stop_ = false;             // guarded by mu_
  std::vector<std::thread> threads_;
};

}  // namespace radish::index

#endif  // RADISH_INDEX_SEARCH_SPARE_THREADS_H_
