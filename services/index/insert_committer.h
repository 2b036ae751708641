// InsertCommitter: the group commit behind Insert. Every Insert stream
// submits its items here; one thread takes everything that queued up while
// the previous group was being written and makes it one Index::Upsert (one
// fsync), so the reactors never wait on the disk and many small items cost
// few fsyncs.
//
// Index::Upsert is all or nothing, so each item is checked on its own first
// (id, values, identity, ALREADY_EXISTS without upsert); only items that
// pass go into the group, and if the group still fails, its items are
// retried one by one, so one bad item never fails its neighbours.
//
// Thread-safe. The `done` callbacks run on the committer thread, without its
// lock held, once the item is durable (OK) or refused.
#ifndef RADISH_SERVICES_INDEX_INSERT_COMMITTER_H_
#define RADISH_SERVICES_INDEX_INSERT_COMMITTER_H_

#include <cstdint>
#include <deque>
#include <functional>
#include <thread>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/synchronization/mutex.h"
#include "index/descriptor_record.h"
#include "index/index.h"

namespace radish {

class InsertCommitter {
 public:
  struct Item {
    index::DescriptorRecord record;
    // false: an id already stored is ALREADY_EXISTS and left as it is.
    bool upsert = false;
    std::function<void(absl::Status)> done;
  };

  // `index` must outlive the committer. A group holds at most `max_group`
  // items. `on_stored`, when set, sees every record once it is durable
  // (the service's TagIndex), on the committer's thread.
  InsertCommitter(
      index::Index* index, size_t max_group,
      std::function<void(const index::DescriptorRecord&)> on_stored = nullptr);
  ~InsertCommitter();  // Shutdown()

  // Queues the item; never blocks on I/O. After Shutdown, `done` runs at
  // once with UNAVAILABLE.
  void Submit(Item item) ABSL_LOCKS_EXCLUDED(mu_);
  // Commits what is queued, then stops the thread.
  void Shutdown() ABSL_LOCKS_EXCLUDED(mu_);

  // Groups written and items stored since start, for tests and logs.
  uint64_t groups_committed() const ABSL_LOCKS_EXCLUDED(mu_);

 private:
  void Loop() ABSL_LOCKS_EXCLUDED(mu_);
  // What the thread waits for: an item, or the stop.
  bool HasItemOrStop() const ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    return stop_ || !queue_.empty();
  }
  // Commits `group`; items it must hold back (an id already in this group)
  // go to *deferred, to be the next group's first.
  void Commit(std::vector<Item> group, std::vector<Item>* deferred)
      ABSL_LOCKS_EXCLUDED(mu_);

  index::Index* const index_;
  const size_t max_group_;
  const std::function<void(const index::DescriptorRecord&)> on_stored_;
  mutable absl::Mutex mu_;
  std::deque<Item> queue_ ABSL_GUARDED_BY(mu_);
  bool stop_ ABSL_GUARDED_BY(mu_) = false;
  uint64_t groups_ ABSL_GUARDED_BY(mu_) = 0;
  std::thread thread_;
};

}  // namespace radish

#endif  // RADISH_SERVICES_INDEX_INSERT_COMMITTER_H_
