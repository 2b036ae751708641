#include "services/common/idle_watch.h"

#include <algorithm>
#include <chrono>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"

namespace radish {
namespace {

int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

void IdleWatch::Entry::Touch() {
  last_ns_.store(NowNs(), std::memory_order_relaxed);
}

IdleWatch::IdleWatch(absl::Duration timeout)
    : timeout_(timeout), timeout_ns_(absl::ToInt64Nanoseconds(timeout)) {
  thread_ = std::thread([this] { Loop(); });
}

IdleWatch::~IdleWatch() {
  {
    absl::MutexLock lock(&mu_);
    stop_ = true;
  }
  thread_.join();
}

std::shared_ptr<IdleWatch::Entry> IdleWatch::Add(
    std::function<void()> on_idle) {
  auto entry = std::make_shared<Entry>();
  entry->on_idle_ = std::move(on_idle);
  entry->Touch();
  absl::MutexLock lock(&mu_);
  entries_.insert(entry);
  return entry;
}

void IdleWatch::Remove(const std::shared_ptr<Entry>& entry) {
  if (entry == nullptr) return;
  absl::MutexLock lock(&mu_);
  entries_.erase(entry);
  // A callback removing an entry (its own, as a call's OnDone may) must not
  // wait for itself. The function stays alive (the entry is shared) in case
  // it is the one running.
  if (std::this_thread::get_id() == thread_.get_id()) return;
  // Anyone else waits for a running callback to return: the call may be
  // deleted right after this.
  const Entry* e = entry.get();
  auto not_running = [this, e]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    return running_ != e;
  };
  mu_.Await(absl::Condition(&not_running));
}

size_t IdleWatch::watched() const {
  absl::MutexLock lock(&mu_);
  return entries_.size();
}

void IdleWatch::Loop() {
  const absl::Duration tick = absl::Nanoseconds(
      std::clamp<int64_t>(timeout_ns_ / 4, 5'000'000, 1'000'000'000));
  std::vector<std::shared_ptr<Entry>> idle;
  for (;;) {
    {
      absl::MutexLock lock(&mu_);
      if (mu_.AwaitWithTimeout(absl::Condition(&stop_), tick)) return;
      const int64_t now = NowNs();
      for (const std::shared_ptr<Entry>& e : entries_) {
        if (now - e->last_ns_.load(std::memory_order_relaxed) >= timeout_ns_) {
          idle.push_back(e);
        }
      }
    }
    // Outside mu_: the callbacks end calls, whose OnDone calls Remove.
    for (const std::shared_ptr<Entry>& e : idle) {
      {
        absl::MutexLock lock(&mu_);
        if (!entries_.contains(e)) continue;  // removed since
        running_ = e.get();
      }
      e->Touch();  // next look one timeout from now
      e->on_idle_();
      absl::MutexLock lock(&mu_);
      running_ = nullptr;
    }
    idle.clear();
  }
}

absl::Status StreamIdleError(absl::Duration timeout) {
  const std::string t = absl::FormatDuration(timeout);
  return absl::DeadlineExceededError(absl::StrCat(
      "no request on this stream for ", t, " (--stream_idle_timeout ", t,
      "), so the server ended it; open a new stream when there is more to "
      "send"));
}

}  // namespace radish
