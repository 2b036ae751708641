// LogStore's write path (log_store.h, Write()): one kBatch record per
// batch, appended and synced, then applied in memory.
#include "absl/strings/str_cat.h"
#include "index/storage/crc32c.h"
#include "index/storage/log_format.h"
#include "index/storage/log_store.h"
#include "index/storage/store_content.h"

namespace radish::index {
namespace lf = log_format;

absl::Status LogStore::Validate(const WriteBatch& batch) const {
  // ValidateWriteBatch calls `stored` before it returns, so with mu_ held
  // as this function requires; annotated, the analysis checks its reads.
  auto stored = [this](absl::string_view id) ABSL_SHARED_LOCKS_REQUIRED(mu_) {
    return records_.find(id) != records_.end();
  };
  return ValidateWriteBatch(batch, identity_, stored);
}

absl::Status LogStore::Write(WriteBatch batch) {
  MutexLock w(&write_mu_);
  if (!write_error_.ok()) return write_error_;
  lf::Batch b;
  {
    ReaderMutexLock r(&mu_);
    if (absl::Status s = Validate(batch); !s.ok()) return s;
    // Every batch of puts names the identity (some 80 bytes), so that its
    // items decode alone: salvage keeps them when the rest is damaged.
    if (!batch.puts.empty()) {
      b.identity =
          identity_ ? *identity_ : batch.puts.front().descriptor.identity();
    }
  }
  b.seq = last_seq_ + 1;
  b.puts = std::move(batch.puts);
  b.deletes = std::move(batch.deletes);
  b.meta = std::move(batch.meta);
  std::string record;
  std::vector<std::pair<std::string, Location>> puts(b.puts.size());
  {
    std::vector<lf::ItemSpan> spans;
    std::string payload = lf::EncodeBatch(b, &spans);
    if (payload.size() > lf::kMaxRecordBytes) {
      return absl::InvalidArgumentError(absl::StrCat(
          "a batch of ", payload.size(), " bytes exceeds the limit of ",
          lf::kMaxRecordBytes, "; split it"));
    }
    const uint64_t base = log_bytes_ + lf::kHeaderSize;
    for (size_t i = 0; i < puts.size(); ++i) {
      puts[i].first = std::move(b.puts[i].id);
      Location& loc = puts[i].second;
      loc.file = LogKey(gen_);
      loc.offset = base + spans[i].offset;
      loc.length = static_cast<uint32_t>(spans[i].length);
      loc.crc = crc32c::Value(
          absl::string_view(payload).substr(spans[i].offset, spans[i].length));
    }
    b.puts.clear();
    lf::AppendRecord(lf::RecordType::kBatch, payload, &record);
  }
  absl::Status s = log_->Append(record);
  if (s.ok()) s = log_->Sync();
  if (!s.ok() && s.code() == absl::StatusCode::kResourceExhausted) {
    // A full disk is transient: cut the partial record off so that the next
    // batch follows the last good one, and keep accepting writes.
    if (absl::Status cut = DropUnfinishedAppend(); cut.ok()) {
      return absl::ResourceExhaustedError(
          absl::StrCat("writing ", LogPath(gen_), " failed (", s.message(),
                       "); the batch was not stored"));
    }
  }
  if (!s.ok()) {
    write_error_ = absl::Status(
        s.code(),
        absl::StrCat("writing ", LogPath(gen_), " failed (", s.message(),
                     "); the store accepts no writes until reopened"));
    return write_error_;
  }
  last_seq_ = b.seq;
  log_bytes_ += record.size();
  {
    MutexLock l(&mu_);
    if (b.identity && !identity_) identity_ = *b.identity;
    Apply(std::move(puts), b.deletes, std::move(b.meta));
    stats_.last_sequence = last_seq_;
    stats_.log_bytes = log_bytes_;
  }
  if (compaction_ != nullptr && log_bytes_ > compact_log_bytes_ &&
      log_bytes_ > snapshot_bytes_) {
    compaction_->Request();
  }
  return absl::OkStatus();
}

absl::Status LogStore::DropUnfinishedAppend() {
  const std::string path = LogPath(gen_);
  if (absl::Status s = env_->TruncateFile(path, log_bytes_); !s.ok()) return s;
  // StartLog's handle is not in append mode: its offset would leave a hole.
  absl::StatusOr<std::unique_ptr<WritableFile>> f =
      env_->NewAppendableFile(path);
  if (!f.ok()) return f.status();
  if (absl::Status s = (*f)->Sync(); !s.ok()) return s;
  log_->Close().IgnoreError();
  log_ = *std::move(f);
  return absl::OkStatus();
}

absl::Status LogStore::StartLog(uint64_t gen) {
  const std::string path = LogPath(gen);
  absl::StatusOr<std::unique_ptr<WritableFile>> f = env_->NewWritableFile(path);
  if (!f.ok()) return f.status();
  absl::Status s = (*f)->Append(lf::kLogMagic);
  if (s.ok()) s = (*f)->Sync();
  if (s.ok()) s = env_->SyncDir(dir_);
  if (!s.ok()) {
    // A stray newer log would make a torn tail of the current one look like
    // damage in an earlier log (DataLoss) on the next open.
    (*f)->Close().IgnoreError();
    env_->DeleteFile(path).IgnoreError();
    return s;
  }
  if (absl::Status s = OpenForReads(LogKey(gen), LogPath(gen)); !s.ok()) {
    return s;
  }
  if (log_ != nullptr) log_->Close().IgnoreError();
  log_ = *std::move(f);
  log_bytes_ = lf::kLogMagic.size();
  return absl::OkStatus();
}

}  // namespace radish::index
