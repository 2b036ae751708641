// IdleWatch: one thread that finds streaming calls whose client has gone
// quiet. Each watched call touches its entry whenever a message is read or
// written; an entry untouched for the timeout has its callback run (on the
// watch's thread), which decides whether the call is really waiting on its
// client and, if so, ends it. The callback runs again one timeout later if
// the call goes on untouched.
//
// Thread-safe. A call must Remove() its entry before it is destroyed (in
// OnDone); once Remove returns the callback no longer runs, and Remove may be
// called from within a callback (its own entry or another's).
#ifndef RADISH_SERVICES_COMMON_IDLE_WATCH_H_
#define RADISH_SERVICES_COMMON_IDLE_WATCH_H_

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <thread>

#include "absl/base/thread_annotations.h"
#include "absl/container/flat_hash_set.h"
#include "absl/status/status.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"

namespace radish {

class IdleWatch {
 public:
  class Entry {
   public:
    // Marks the call as active now.
    void Touch();

   private:
    friend class IdleWatch;
    std::atomic<int64_t> last_ns_{0};
    std::function<void()> on_idle_;
  };

  // `timeout` > 0. Starts the thread, which checks every quarter timeout
  // (at most every second, at least every 5 ms).
  explicit IdleWatch(absl::Duration timeout);
  ~IdleWatch();  // joins; every entry must have been removed

  absl::Duration timeout() const { return timeout_; }

  // Watches a new call, touched now. `on_idle` must not block for long.
  std::shared_ptr<Entry> Add(std::function<void()> on_idle)
      ABSL_LOCKS_EXCLUDED(mu_);
  // Null is fine (a call that was never watched).
  void Remove(const std::shared_ptr<Entry>& entry) ABSL_LOCKS_EXCLUDED(mu_);

  size_t watched() const ABSL_LOCKS_EXCLUDED(mu_);

 private:
  void Loop() ABSL_LOCKS_EXCLUDED(mu_);

  const absl::Duration timeout_;
  const int64_t timeout_ns_;
  mutable absl::Mutex mu_;
  bool stop_ ABSL_GUARDED_BY(mu_) = false;
  absl::flat_hash_set<std::shared_ptr<Entry>> entries_ ABSL_GUARDED_BY(mu_);
  // The entry whose callback runs now (on thread_), without mu_ held: a
  // Remove from another thread waits until it is no longer this.
  const Entry* running_ ABSL_GUARDED_BY(mu_) = nullptr;
  std::thread thread_;
};

// How a stream that sent nothing for `timeout` ends: DEADLINE_EXCEEDED
// naming --stream_idle_timeout.
absl::Status StreamIdleError(absl::Duration timeout);

}  // namespace radish

#endif  // RADISH_SERVICES_COMMON_IDLE_WATCH_H_
