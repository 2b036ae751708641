#include "index/storage/log_store.h"

#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <map>

#include "absl/container/flat_hash_set.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/string_view.h"
#include "index/storage/crc32c.h"
#include "index/storage/log_format.h"
#include "index/storage/log_reader.h"
#include "index/storage/store_content.h"

namespace radish::index {
namespace lf = log_format;
namespace {

constexpr absl::string_view kTmpSuffix = ".tmp";
// Snapshot item records are cut at about this size.
constexpr size_t kSnapChunkBytes = 4 << 20;

}  // namespace

LogStore::LogStore(std::string dir, const LogStoreOptions& options)
    : dir_(std::move(dir)),
      env_(options.env != nullptr ? options.env : FileEnv::Posix()),
      compact_log_bytes_(options.compact_log_bytes) {}

LogStore::~LogStore() {
  {
    MutexLock l(&bg_mu_);
    stop_ = true;
  }
  bg_cv_.notify_all();
  if (background_.joinable()) background_.join();
  MutexLock w(&write_mu_);
  if (log_ != nullptr) log_->Close().IgnoreError();
}

std::string LogStore::LogPath(uint64_t gen) const {
  return absl::StrCat(dir_, "/", lf::FileName(lf::FileKind::kLog, gen));
}
std::string LogStore::SnapPath(uint64_t gen) const {
  return absl::StrCat(dir_, "/", lf::FileName(lf::FileKind::kSnapshot, gen));
}

absl::StatusOr<std::unique_ptr<LogStore>> LogStore::Open(
    const std::string& dir, const LogStoreOptions& options) {
  std::unique_ptr<LogStore> store(new LogStore(dir, options));
  if (absl::Status s = store->Recover(); !s.ok()) return s;
  if (store->compact_log_bytes_ > 0) {
    store->background_ =
        std::thread([s = store.get()] { s->BackgroundLoop(); });
  }
  return store;
}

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

absl::Status LogStore::OpenForReads(uint64_t key, const std::string& path) {
  absl::StatusOr<std::unique_ptr<RandomAccessFile>> f =
      env_->NewRandomAccessFile(path);
  if (!f.ok()) return f.status();
  std::shared_ptr<const RandomAccessFile> shared = *std::move(f);
  MutexLock l(&mu_);
  files_[key] = std::move(shared);
  return absl::OkStatus();
}

absl::Status LogStore::Validate(const WriteBatch& batch) const {
  return ValidateWriteBatch(batch, identity_, [this](absl::string_view id) {
    return records_.find(id) != records_.end();
  });
}

void LogStore::Apply(std::vector<std::pair<std::string, Location>> puts,
                     const std::vector<std::string>& deletes,
                     std::vector<std::pair<std::string, std::string>> meta) {
  for (auto& [id, loc] : puts) records_.insert_or_assign(std::move(id), loc);
  for (const auto& id : deletes) {
    auto it = records_.find(id);
    if (it != records_.end()) records_.erase(it);
  }
  for (auto& [k, v] : meta) meta_.insert_or_assign(std::move(k), std::move(v));
}

absl::Status LogStore::ReadItem(const FileMap& files, const Location& loc,
                                std::string* bytes) {
  auto it = files.find(loc.file);
  if (it == files.end()) {
    return absl::InternalError(
        absl::StrCat("no open file for location key ", loc.file));
  }
  if (absl::Status s = it->second->Read(loc.offset, loc.length, bytes);
      !s.ok()) {
    return s;
  }
  if (crc32c::Value(*bytes) != loc.crc) {
    return absl::DataLossError(
        absl::StrCat("an item at byte ", loc.offset,
                     " fails its checksum: the file changed under the store"));
  }
  return absl::OkStatus();
}

absl::StatusOr<DescriptorRecord> LogStore::ReadRecord(
    const RandomAccessFile& file, const Location& loc,
    const std::optional<DescriptorIdentity>& identity, std::string* buf) {
  if (absl::Status s = file.Read(loc.offset, loc.length, buf); !s.ok()) {
    return s;
  }
  if (crc32c::Value(*buf) != loc.crc) {
    return absl::DataLossError(
        absl::StrCat("an item at byte ", loc.offset,
                     " fails its checksum: the file changed under the store"));
  }
  absl::StatusOr<DescriptorRecord> r = lf::DecodeItem(*buf);
  if (!r.ok()) return r.status();
  if (identity) {
    r->descriptor.version = identity->version;
    r->descriptor.params = identity->params;
    r->descriptor.metric = identity->metric;
  }
  return r;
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
  if (compact_log_bytes_ > 0 && log_bytes_ > compact_log_bytes_ &&
      log_bytes_ > snapshot_bytes_) {
    {
      MutexLock l(&bg_mu_);
      compact_requested_ = true;
    }
    bg_cv_.notify_all();
  }
  return absl::OkStatus();
}

absl::StatusOr<DescriptorRecord> LogStore::Get(absl::string_view id) const {
  Location loc;
  std::shared_ptr<const RandomAccessFile> file;
  std::optional<DescriptorIdentity> identity;
  {
    ReaderMutexLock l(&mu_);
    auto it = records_.find(id);
    if (it == records_.end()) {
      return absl::NotFoundError(absl::StrCat("no item with id '", id, "'"));
    }
    loc = it->second;
    auto f = files_.find(loc.file);
    if (f == files_.end()) {
      return absl::InternalError(
          absl::StrCat("no open file for the location of '", id, "'"));
    }
    file = f->second;
    identity = identity_;
  }
  // The handle keeps the file readable even if a compaction deletes it now.
  std::string buf;
  return ReadRecord(*file, loc, identity, &buf);
}

absl::Status LogStore::Scan(
    absl::FunctionRef<absl::Status(const DescriptorRecord&)> fn) const {
  ReaderMutexLock l(&mu_);
  std::string buf;
  const RandomAccessFile* file = nullptr;
  uint64_t key = ~uint64_t{0};
  for (const auto& [id, loc] : records_) {
    if (loc.file != key) {
      auto f = files_.find(loc.file);
      if (f == files_.end()) {
        return absl::InternalError(
            absl::StrCat("no open file for the location of '", id, "'"));
      }
      file = f->second.get();
      key = loc.file;
    }
    absl::StatusOr<DescriptorRecord> r =
        ReadRecord(*file, loc, identity_, &buf);
    if (!r.ok()) return r.status();
    if (absl::Status s = fn(*r); !s.ok()) return s;
  }
  return absl::OkStatus();
}

uint64_t LogStore::Count() const {
  ReaderMutexLock l(&mu_);
  return records_.size();
}

std::optional<DescriptorIdentity> LogStore::Identity() const {
  ReaderMutexLock l(&mu_);
  return identity_;
}

std::optional<std::string> LogStore::GetMeta(absl::string_view key) const {
  ReaderMutexLock l(&mu_);
  auto it = meta_.find(key);
  if (it == meta_.end()) return std::nullopt;
  return it->second;
}

StoreStats LogStore::Stats() const {
  ReaderMutexLock l(&mu_);
  StoreStats s = stats_;
  s.kind = "log";
  s.count = records_.size();
  s.cached_descriptor_bytes = 0;  // locations only; floats stay in the files
  return s;
}

absl::Status LogStore::Compact() {
  MutexLock c(&compact_mu_);
  uint64_t new_gen, last_seq;
  LocationMap records;
  FileMap files;
  std::optional<DescriptorIdentity> identity;
  MetaMap meta;
  {
    MutexLock w(&write_mu_);
    if (!write_error_.ok()) return write_error_;
    new_gen = gen_ + 1;
    if (absl::Status s = StartLog(new_gen); !s.ok()) return s;
    gen_ = new_gen;
    last_seq = last_seq_;
    MutexLock l(&mu_);
    records = records_;
    files = files_;
    identity = identity_;
    meta = meta_;
    stats_.generation = gen_;
    stats_.log_bytes = log_bytes_;
  }
  uint64_t bytes = 0;
  std::vector<Location> placed;
  if (absl::Status s = WriteSnapshot(new_gen, records, files, identity, meta,
                                     last_seq, &bytes, &placed);
      !s.ok()) {
    // The old snapshot and both logs still describe everything; the partial
    // snapshot would only hold space a full disk needs back.
    env_->DeleteFile(absl::StrCat(SnapPath(new_gen), kTmpSuffix)).IgnoreError();
    return s;
  }
  // The snapshot is in place: opening it for reads must succeed before the
  // locations move to it; otherwise the old files stay (deleted on reopen).
  if (absl::Status s = OpenForReads(SnapKey(new_gen), SnapPath(new_gen));
      !s.ok()) {
    return s;
  }
  {
    MutexLock w(&write_mu_);
    snapshot_bytes_ = bytes;
    MutexLock l(&mu_);
    // Ids still where the copy found them move to the snapshot; ids written
    // since live in the new log. Both maps are in id order: one merge walk.
    auto live = records_.begin();
    size_t i = 0;
    for (const auto& [id, old] : records) {
      while (live != records_.end() && live->first < id) ++live;
      if (live != records_.end() && live->first == id && live->second == old) {
        live->second = placed[i];
      }
      ++i;
    }
    // Nothing names an older file now; readers that copied a handle before
    // this point keep theirs until they finish.
    files_.erase(files_.begin(), files_.lower_bound(LogKey(new_gen)));
    stats_.snapshot_bytes = bytes;
    ++stats_.compactions;
  }
  records.clear();
  files.clear();
  DeleteGenerationsBelow(new_gen);
  return absl::OkStatus();
}

absl::Status LogStore::WriteSnapshot(
    uint64_t gen, const LocationMap& records, const FileMap& files,
    const std::optional<DescriptorIdentity>& identity, const MetaMap& meta,
    uint64_t last_seq, uint64_t* bytes, std::vector<Location>* placed) {
  const std::string final_path = SnapPath(gen);
  const std::string tmp_path = absl::StrCat(final_path, kTmpSuffix);
  absl::StatusOr<std::unique_ptr<WritableFile>> f =
      env_->NewWritableFile(tmp_path);
  if (!f.ok()) return f.status();
  placed->clear();
  placed->reserve(records.size());
  std::string out(lf::kSnapMagic);
  std::string payload;
  lf::PutU64(&payload, last_seq);
  lf::PutIdentity(&payload, identity);
  lf::PutU32(&payload, static_cast<uint32_t>(meta.size()));
  for (const auto& [k, v] : meta) {
    lf::PutString(&payload, k);
    lf::PutString(&payload, v);
  }
  lf::PutU64(&payload, records.size());
  lf::AppendRecord(lf::RecordType::kSnapHeader, payload, &out);
  *bytes = 0;
  auto flush = [&]() -> absl::Status {
    *bytes += out.size();
    absl::Status s = (*f)->Append(out);
    out.clear();
    return s;
  };
  std::string items;
  uint32_t n = 0;
  size_t first = 0;  // index in *placed of the chunk's first item
  auto emit_items = [&]() -> absl::Status {
    // The chunk's items start after the unflushed bytes, the record header
    // and the item count.
    const uint64_t base = *bytes + out.size() + lf::kHeaderSize + 4;
    for (size_t i = first; i < placed->size(); ++i) {
      (*placed)[i].offset += base;
    }
    first = placed->size();
    payload.clear();
    lf::PutU32(&payload, n);
    payload.append(items);
    lf::AppendRecord(lf::RecordType::kSnapItems, payload, &out);
    items.clear();
    n = 0;
    return flush();
  };
  std::string item;
  for (const auto& [id, loc] : records) {
    // The item's bytes are the same in a log batch and a snapshot chunk.
    if (absl::Status s = ReadItem(files, loc, &item); !s.ok()) return s;
    Location to = loc;
    to.file = SnapKey(gen);
    to.offset = items.size();  // made absolute by emit_items
    placed->push_back(to);
    items.append(item);
    ++n;
    if (items.size() >= kSnapChunkBytes) {
      if (absl::Status s = emit_items(); !s.ok()) return s;
    }
  }
  if (n > 0) {
    if (absl::Status s = emit_items(); !s.ok()) return s;
  }
  payload.clear();
  lf::PutU64(&payload, records.size());
  lf::AppendRecord(lf::RecordType::kSnapEnd, payload, &out);
  if (absl::Status s = flush(); !s.ok()) return s;
  if (absl::Status s = (*f)->Sync(); !s.ok()) return s;
  if (absl::Status s = (*f)->Close(); !s.ok()) return s;
  if (absl::Status s = env_->RenameFile(tmp_path, final_path); !s.ok()) {
    return s;
  }
  return env_->SyncDir(dir_);
}

void LogStore::DeleteGenerationsBelow(uint64_t gen) {
  absl::StatusOr<std::vector<std::string>> names = env_->ListDir(dir_);
  if (!names.ok()) return;
  for (const std::string& name : *names) {
    std::optional<uint64_t> g = lf::ParseFileName(lf::FileKind::kLog, name);
    if (!g) g = lf::ParseFileName(lf::FileKind::kSnapshot, name);
    if (g && *g < gen) {
      // Best effort: a leftover is deleted on the next open.
      env_->DeleteFile(absl::StrCat(dir_, "/", name)).IgnoreError();
    }
  }
  env_->SyncDir(dir_).IgnoreError();
}

void LogStore::BackgroundLoop() {
  MutexLock l(&bg_mu_);
  for (;;) {
    bg_cv_.wait(bg_mu_, [this]() ABSL_NO_THREAD_SAFETY_ANALYSIS {
      return stop_ || compact_requested_;
    });
    if (stop_) return;
    compact_requested_ = false;
    compacting_ = true;
    bg_mu_.Unlock();
    // A failure leaves the old files valid; the next trigger retries.
    Compact().IgnoreError();
    bg_mu_.Lock();
    compacting_ = false;
    bg_cv_.notify_all();
  }
}

void LogStore::WaitForCompactionForTesting() {
  MutexLock l(&bg_mu_);
  bg_cv_.wait(bg_mu_, [this]() ABSL_NO_THREAD_SAFETY_ANALYSIS {
    return !compact_requested_ && !compacting_;
  });
}

}  // namespace radish::index
