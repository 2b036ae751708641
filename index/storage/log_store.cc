// LogStore (log_store.h): opening, the in-memory map and the read path.
#include "index/storage/log_store.h"

#include "absl/strings/str_cat.h"
#include "index/storage/crc32c.h"
#include "index/storage/log_format.h"

namespace radish::index {
namespace lf = log_format;

LogStore::LogStore(std::string dir, const LogStoreOptions& options)
    : dir_(std::move(dir)),
      env_(options.env != nullptr ? options.env : FileEnv::Posix()),
      compact_log_bytes_(options.compact_log_bytes) {}

LogStore::~LogStore() {
  compaction_.reset();  // a compaction in progress finishes first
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
    store->compaction_ = std::make_unique<BackgroundTask>([s = store.get()] {
      // A failure leaves the old files valid; the next trigger retries.
      s->Compact().IgnoreError();
      return false;
    });
  }
  return store;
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

absl::Status LogStore::ScanAfter(
    absl::string_view after,
    absl::FunctionRef<absl::Status(const DescriptorRecord&)> fn) const {
  ReaderMutexLock l(&mu_);
  std::string buf;
  const RandomAccessFile* file = nullptr;
  uint64_t key = ~uint64_t{0};
  for (auto it = records_.upper_bound(after); it != records_.end(); ++it) {
    const auto& [id, loc] = *it;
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

}  // namespace radish::index
