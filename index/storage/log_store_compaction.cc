// LogStore's compaction (log_store.h, Compact()): a new log, a snapshot
// of every live item copied from the old files, then older generations
// deleted.
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "index/storage/log_format.h"
#include "index/storage/log_store.h"

namespace radish::index {
namespace lf = log_format;
namespace {

constexpr absl::string_view kTmpSuffix = ".tmp";
// Snapshot item records are cut at about this size.
constexpr size_t kSnapChunkBytes = 4 << 20;

}  // namespace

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

void LogStore::WaitForCompactionForTesting() {
  if (compaction_ != nullptr) compaction_->WaitForIdle();
}

}  // namespace radish::index
