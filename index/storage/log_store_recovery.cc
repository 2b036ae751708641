// LogStore's recovery (log_store.h, Open()): the newest snapshot, then
// every live log replayed, a torn tail of the newest dropped.
#include <algorithm>

#include "absl/strings/str_cat.h"
#include "index/storage/crc32c.h"
#include "index/storage/log_format.h"
#include "index/storage/log_reader.h"
#include "index/storage/log_store.h"

namespace radish::index {
namespace lf = log_format;

absl::Status LogStore::Recover() {
  if (absl::Status s = env_->CreateDirIfMissing(dir_); !s.ok()) return s;
  // First: a second server must not change a byte of a directory in use.
  absl::StatusOr<std::unique_ptr<FileLock>> lock =
      env_->LockFile(absl::StrCat(dir_, "/", lf::kLockFileName),
                     FileEnv::LockMode::kExclusive);
  if (!lock.ok()) {
    if (lock.status().code() != absl::StatusCode::kFailedPrecondition) {
      return lock.status();
    }
    return absl::FailedPreconditionError(
        absl::StrCat("data directory ", dir_, " is ", lock.status().message(),
                     "; is another radish-index running?"));
  }
  lock_ = *std::move(lock);
  absl::StatusOr<std::vector<std::string>> names = env_->ListDir(dir_);
  if (!names.ok()) return names.status();
  // Nothing is changed until every file has been read and found whole.
  const LogDirPlan plan = PlanLogDir(dir_, *names);
  if (absl::Status s = CheckLogDirPlan(plan); !s.ok()) return s;
  if (plan.snapshot > 0) {
    if (absl::Status s = LoadSnapshot(plan.snapshot); !s.ok()) return s;
  }
  std::optional<TornTail> tail;
  for (size_t i = 0; i < plan.logs.size(); ++i) {
    const bool newest = i + 1 == plan.logs.size();
    absl::StatusOr<std::optional<TornTail>> t = ReplayLog(plan.logs[i], newest);
    if (!t.ok()) return t.status();
    if (newest) tail = std::move(*t);
  }
  for (const std::string& name : plan.temporary) {
    // An unfinished snapshot: the files it was to replace are all there.
    env_->DeleteFile(absl::StrCat(dir_, "/", name)).IgnoreError();
  }
  DeleteGenerationsBelow(plan.snapshot);

  MutexLock w(&write_mu_);
  gen_ = std::max<uint64_t>(
      {uint64_t{1}, plan.snapshot, plan.logs.empty() ? 0 : plan.logs.back()});
  if (tail) {
    MutexLock l(&mu_);
    RecoveryReport& rep = stats_.recovery;
    rep.tail_dropped = true;
    rep.tail_file = LogPath(gen_);
    rep.tail_offset = tail->offset;
    rep.tail_dropped_bytes = tail->bytes;
    rep.tail_reason = tail->reason;
  }
  const bool fresh_log =
      plan.logs.empty() || (tail && tail->offset < lf::kLogMagic.size());
  if (fresh_log) {
    if (absl::Status s = StartLog(gen_); !s.ok()) return s;
  } else {
    if (tail) {
      if (absl::Status s = env_->TruncateFile(LogPath(gen_), tail->offset);
          !s.ok()) {
        return s;
      }
    }
    absl::StatusOr<std::unique_ptr<WritableFile>> f =
        env_->NewAppendableFile(LogPath(gen_));
    if (!f.ok()) return f.status();
    log_ = *std::move(f);
    // A truncation not yet on disk could come back after a power cut, in a
    // log that a compaction has made older than the newest: damage then.
    if (tail) {
      if (absl::Status s = log_->Sync(); !s.ok()) return s;
    }
    absl::StatusOr<std::string> data = env_->ReadFile(LogPath(gen_));
    if (!data.ok()) return data.status();
    log_bytes_ = data->size();
  }
  MutexLock l(&mu_);
  last_seq_ = stats_.last_sequence;
  snapshot_bytes_ = stats_.snapshot_bytes;
  stats_.generation = gen_;
  stats_.log_bytes = log_bytes_;
  return absl::OkStatus();
}

absl::Status LogStore::LoadSnapshot(uint64_t gen) {
  const std::string path = SnapPath(gen);
  absl::StatusOr<std::string> data = env_->ReadFile(path);
  if (!data.ok()) return data.status();
  if (absl::Status s = OpenForReads(SnapKey(gen), path); !s.ok()) return s;
  MutexLock l(&mu_);
  absl::Status s = ReadSnapshot(
      path, *data,
      [&](SnapshotHeader& h) ABSL_NO_THREAD_SAFETY_ANALYSIS {
        if (h.identity) identity_ = *h.identity;
        Apply({}, {}, std::move(h.meta));
        stats_.last_sequence = h.last_seq;
        return absl::OkStatus();
      },
      [&](const SnapshotItems& items) ABSL_NO_THREAD_SAFETY_ANALYSIS {
        std::vector<std::pair<std::string, Location>> puts(items.spans.size());
        for (size_t i = 0; i < puts.size(); ++i) {
          const lf::ItemSpan& span = items.spans[i];
          absl::string_view bytes =
              items.payload.substr(span.offset, span.length);
          // The id is the item's first field: a length and its bytes.
          lf::Decoder(bytes).String(&puts[i].first);
          Location& loc = puts[i].second;
          loc.file = SnapKey(gen);
          loc.offset = items.payload_offset + span.offset;
          loc.length = static_cast<uint32_t>(span.length);
          loc.crc = crc32c::Value(bytes);
        }
        Apply(std::move(puts), {}, {});
        return absl::OkStatus();
      });
  if (!s.ok()) return s;
  stats_.recovery.snapshot_loaded = true;
  stats_.snapshot_bytes = data->size();
  return absl::OkStatus();
}

absl::StatusOr<std::optional<TornTail>> LogStore::ReplayLog(uint64_t gen,
                                                            bool newest) {
  const std::string path = LogPath(gen);
  absl::StatusOr<std::string> data = env_->ReadFile(path);
  if (!data.ok()) return data.status();
  if (absl::Status s = OpenForReads(LogKey(gen), path); !s.ok()) return s;
  MutexLock l(&mu_);
  uint64_t last_seq = stats_.last_sequence;
  absl::StatusOr<std::optional<TornTail>> tail = ReadLog(
      path, *data, newest, &last_seq,
      [&](LogBatch& b) ABSL_NO_THREAD_SAFETY_ANALYSIS {
        if (b.batch.identity && !identity_) identity_ = *b.batch.identity;
        std::vector<std::pair<std::string, Location>> puts(b.batch.puts.size());
        for (size_t i = 0; i < puts.size(); ++i) {
          puts[i].first = std::move(b.batch.puts[i].id);
          const lf::ItemSpan& span = b.spans[i];
          Location& loc = puts[i].second;
          loc.file = LogKey(gen);
          loc.offset = b.payload_offset + span.offset;
          loc.length = static_cast<uint32_t>(span.length);
          loc.crc = crc32c::Value(b.payload.substr(span.offset, span.length));
        }
        Apply(std::move(puts), b.batch.deletes, std::move(b.batch.meta));
        stats_.last_sequence = b.batch.seq;
        ++stats_.recovery.batches_replayed;
        return absl::OkStatus();
      });
  return tail;
}

}  // namespace radish::index
