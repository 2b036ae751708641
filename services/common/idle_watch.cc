#include "services/common/idle_watch.h"

#include <algorithm>
#include <chrono>
#include <utility>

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
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

std::shared_ptr<IdleWatch::Entry> IdleWatch::Add(
    std::function<void()> on_idle) {
  auto entry = std::make_shared<Entry>();
  entry->on_idle_ = std::move(on_idle);
  entry->Touch();
  std::lock_guard<std::mutex> lock(mu_);
  entries_.insert(entry);
  return entry;
}

void IdleWatch::Remove(const std::shared_ptr<Entry>& entry) {
  if (entry == nullptr) return;
  {
    // Waits for a callback running on the watch's thread to return; being
    // recursive, it lets the callback itself remove its entry. The function
    // stays alive (the entry is shared) in case it is the one running.
    std::lock_guard<std::recursive_mutex> lock(entry->mu_);
    entry->removed_ = true;
  }
  std::lock_guard<std::mutex> lock(mu_);
  entries_.erase(entry);
}

size_t IdleWatch::watched() const {
  std::lock_guard<std::mutex> lock(mu_);
  return entries_.size();
}

void IdleWatch::Loop() {
  const auto tick = std::chrono::nanoseconds(
      std::clamp<int64_t>(timeout_ns_ / 4, 5'000'000, 1'000'000'000));
  std::vector<std::shared_ptr<Entry>> idle;
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mu_);
      if (cv_.wait_for(lock, tick, [this]() ABSL_NO_THREAD_SAFETY_ANALYSIS {
            return stop_;
          })) {
        return;
      }
      const int64_t now = NowNs();
      for (const std::shared_ptr<Entry>& e : entries_) {
        if (now - e->last_ns_.load(std::memory_order_relaxed) >= timeout_ns_) {
          idle.push_back(e);
        }
      }
    }
    // Outside mu_: the callbacks end calls, whose OnDone calls Remove.
    for (const std::shared_ptr<Entry>& e : idle) {
      std::lock_guard<std::recursive_mutex> lock(e->mu_);
      if (e->removed_) continue;
      e->Touch();  // next look one timeout from now
      e->on_idle_();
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
