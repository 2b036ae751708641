#include "services/index/insert_committer.h"

#include <algorithm>
#include <optional>
#include <string>
#include <utility>

#include "absl/container/flat_hash_set.h"
#include "absl/strings/str_cat.h"
#include "absl/types/span.h"

namespace radish {

InsertCommitter::InsertCommitter(
    index::Index* index, size_t max_group,
    std::function<void(const index::DescriptorRecord&)> on_stored)
    : index_(index),
      max_group_(max_group > 0 ? max_group : 1),
      on_stored_(std::move(on_stored)) {
  thread_ = std::thread([this] { Loop(); });
}

InsertCommitter::~InsertCommitter() { Shutdown(); }

void InsertCommitter::Submit(Item item) {
  {
    absl::MutexLock lock(&mu_);
    if (!stop_) {
      queue_.push_back(std::move(item));
      return;
    }
  }
  item.done(absl::UnavailableError(
      "the server is shutting down; the item was not stored"));
}

void InsertCommitter::Shutdown() {
  {
    absl::MutexLock lock(&mu_);
    stop_ = true;
  }
  if (thread_.joinable()) thread_.join();
}

uint64_t InsertCommitter::groups_committed() const {
  absl::MutexLock lock(&mu_);
  return groups_;
}

void InsertCommitter::Loop() {
  std::vector<Item> deferred;
  for (;;) {
    std::vector<Item> group;
    {
      absl::MutexLock lock(&mu_);
      for (Item& item : deferred) queue_.push_front(std::move(item));
      deferred.clear();
      mu_.Await(absl::Condition(this, &InsertCommitter::HasItemOrStop));
      // Drain before stopping: every submitted item gets its answer.
      if (queue_.empty()) return;
      while (!queue_.empty() && group.size() < max_group_) {
        group.push_back(std::move(queue_.front()));
        queue_.pop_front();
      }
    }
    Commit(std::move(group), &deferred);
    std::reverse(deferred.begin(), deferred.end());  // push_front reverses
  }
}

void InsertCommitter::Commit(std::vector<Item> group,
                             std::vector<Item>* deferred) {
  // Only this thread inserts, so the identity and the existence checks below
  // cannot be overtaken by another insert before the Upsert.
  std::optional<index::DescriptorIdentity> locked = index_->Stats().identity;
  // Before the first records, the profile says which ones the index takes.
  const std::optional<index::IndexProfile> profile =
      locked ? std::nullopt : index_->Profile();
  absl::flat_hash_set<std::string> ids;
  std::vector<Item> accepted;
  accepted.reserve(group.size());
  for (Item& item : group) {
    absl::Status s = index::ValidateBatch(absl::MakeConstSpan(&item.record, 1),
                                          locked ? &*locked : nullptr);
    if (s.ok() && !locked && profile) {
      s = index::CheckProfileTakes(*profile, item.record);
    }
    if (!s.ok()) {
      item.done(s);
      continue;
    }
    if (ids.contains(item.record.id)) {
      // Another stream sent the same id: the next group decides it against
      // this one's result.
      deferred->push_back(std::move(item));
      continue;
    }
    if (!item.upsert && index_->Get(item.record.id).ok()) {
      item.done(absl::AlreadyExistsError(
          absl::StrCat("id ", index::QuoteId(item.record.id),
                       " is already stored; send it with upsert = true to "
                       "replace it")));
      continue;
    }
    // The first item of an empty index locks the identity for the rest.
    if (!locked) locked = item.record.descriptor.identity();
    ids.insert(item.record.id);
    accepted.push_back(std::move(item));
  }
  if (accepted.empty()) return;

  std::vector<index::DescriptorRecord> batch;
  batch.reserve(accepted.size());
  for (const Item& item : accepted) batch.push_back(item.record);
  absl::Status s = index_->Upsert(std::move(batch));
  {
    absl::MutexLock lock(&mu_);
    ++groups_;
  }
  if (s.ok() || accepted.size() == 1) {
    for (Item& item : accepted) {
      if (s.ok() && on_stored_) on_stored_(item.record);
      item.done(s);
    }
    return;
  }
  // Something the checks above did not foresee: find out which item.
  for (Item& item : accepted) {
    std::vector<index::DescriptorRecord> one;
    one.push_back(item.record);
    absl::Status alone = index_->Upsert(std::move(one));
    if (alone.ok() && on_stored_) on_stored_(item.record);
    item.done(alone);
  }
}

}  // namespace radish
