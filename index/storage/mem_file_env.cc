#include "index/storage/mem_file_env.h"

#include <unistd.h>

#include <random>

#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"

namespace radish::index {
namespace {

std::string DirOf(const std::string& path) {
  size_t slash = path.rfind('/');
  return slash == std::string::npos ? std::string(".") : path.substr(0, slash);
}

}  // namespace

class MemFileEnv::File final : public WritableFile {
 public:
  File(MemFileEnv* env, std::shared_ptr<MemFile> f)
      : env_(env), f_(std::move(f)) {}
  absl::Status Append(absl::string_view data) override {
    return env_->AppendTo(f_.get(), data);
  }
  absl::Status Sync() override { return env_->SyncFile(f_.get()); }
  absl::Status Close() override { return absl::OkStatus(); }

 private:
  MemFileEnv* env_;
  std::shared_ptr<MemFile> f_;
};

class MemFileEnv::ReadFileHandle final : public RandomAccessFile {
 public:
  ReadFileHandle(MemFileEnv* env, std::shared_ptr<MemFile> f)
      : env_(env), f_(std::move(f)) {}
  absl::Status Read(uint64_t offset, size_t n,
                    std::string* out) const override {
    return env_->ReadAt(f_.get(), offset, n, out);
  }

 private:
  MemFileEnv* env_;
  std::shared_ptr<MemFile> f_;  // keeps a deleted file's bytes readable
};

class MemFileEnv::Lock final : public FileLock {
 public:
  Lock(MemFileEnv* env, std::string path) : env_(env), path_(std::move(path)) {}
  ~Lock() override {
    MutexLock l(&env_->mu_);
    int& holders = env_->locks_[path_];
    holders = holders > 0 ? holders - 1 : 0;
    if (holders == 0) env_->locks_.erase(path_);
  }

 private:
  MemFileEnv* env_;
  std::string path_;
};

absl::StatusOr<std::unique_ptr<FileLock>> MemFileEnv::LockFile(
    const std::string& path, LockMode mode) {
  MutexLock l(&mu_);
  const bool exclusive = mode == LockMode::kExclusive;
  if (!exclusive && !live_.contains(path)) return nullptr;
  int& holders = locks_[path];
  if (holders < 0 || (exclusive && holders > 0)) {
    return absl::FailedPreconditionError(
        absl::StrCat("locked by pid ", ::getpid()));
  }
  if (exclusive) {
    auto& f = live_[path];
    if (f == nullptr) f = std::make_shared<MemFile>();
    f->data = absl::StrCat(::getpid(), "\n");
    holders = -1;
  } else {
    ++holders;
  }
  return std::make_unique<Lock>(this, path);
}

absl::Status MemFileEnv::ReadAt(const MemFile* f, uint64_t offset, size_t n,
                                std::string* out) {
  MutexLock l(&mu_);
  if (offset > f->data.size() || f->data.size() - offset < n) {
    return absl::DataLossError(absl::StrCat(n, " bytes at ", offset,
                                            " run past the end of a ",
                                            f->data.size(), "-byte file"));
  }
  out->assign(f->data, offset, n);
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<RandomAccessFile>>
MemFileEnv::NewRandomAccessFile(const std::string& path) {
  MutexLock l(&mu_);
  auto it = live_.find(path);
  if (it == live_.end())
    return absl::NotFoundError(absl::StrCat(path, ": no such file"));
  return std::make_unique<ReadFileHandle>(this, it->second);
}

absl::Status MemFileEnv::AppendTo(MemFile* f, absl::string_view data) {
  MutexLock l(&mu_);
  if (failing_) return absl::InternalError("injected append failure");
  if (fail_after_ > 0) {
    if (data.size() >= fail_after_) {
      // Part of the write lands, as on a full disk or a dying process.
      f->data.append(data.data(), fail_after_ - 1);
      failing_ = true;
      return absl::InternalError("injected append failure");
    }
    fail_after_ -= data.size();
  }
  if (quota_ > 0 && quota_failure_ == QuotaFailure::kAppend) {
    const uint64_t used = UsedBytesLocked();
    const uint64_t room = used >= quota_ ? 0 : quota_ - used;
    if (data.size() > room) {
      f->data.append(data.data(), room);
      return absl::ResourceExhaustedError(
          "injected ENOSPC: no space left on device");
    }
  }
  f->data.append(data.data(), data.size());
  return absl::OkStatus();
}

absl::Status MemFileEnv::SyncFile(MemFile* f) {
  MutexLock l(&mu_);
  if (failing_) return absl::InternalError("injected sync failure");
  if (quota_ > 0 && quota_failure_ == QuotaFailure::kSync &&
      f->synced < f->data.size() && UsedBytesLocked() > quota_) {
    return absl::ResourceExhaustedError(
        "injected ENOSPC in fsync: no space left on device");
  }
  f->synced = f->data.size();
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<WritableFile>> MemFileEnv::NewAppendableFile(
    const std::string& path) {
  MutexLock l(&mu_);
  auto& f = live_[path];
  if (f == nullptr) f = std::make_shared<MemFile>();
  return std::make_unique<File>(this, f);
}

absl::StatusOr<std::unique_ptr<WritableFile>> MemFileEnv::NewWritableFile(
    const std::string& path) {
  MutexLock l(&mu_);
  auto& f = live_[path];
  // A new inode: the durable namespace keeps the old one until SyncDir.
  f = std::make_shared<MemFile>();
  return std::make_unique<File>(this, f);
}

absl::StatusOr<std::string> MemFileEnv::ReadFile(const std::string& path) {
  MutexLock l(&mu_);
  auto it = live_.find(path);
  if (it == live_.end())
    return absl::NotFoundError(absl::StrCat(path, ": no such file"));
  return it->second->data;
}

absl::Status MemFileEnv::RenameFile(const std::string& from,
                                    const std::string& to) {
  MutexLock l(&mu_);
  auto it = live_.find(from);
  if (it == live_.end())
    return absl::NotFoundError(absl::StrCat(from, ": no such file"));
  live_[to] = it->second;
  live_.erase(from);
  return absl::OkStatus();
}

absl::Status MemFileEnv::DeleteFile(const std::string& path) {
  MutexLock l(&mu_);
  if (live_.erase(path) == 0)
    return absl::NotFoundError(absl::StrCat(path, ": no such file"));
  return absl::OkStatus();
}

absl::Status MemFileEnv::TruncateFile(const std::string& path, uint64_t size) {
  MutexLock l(&mu_);
  auto it = live_.find(path);
  if (it == live_.end())
    return absl::NotFoundError(absl::StrCat(path, ": no such file"));
  MemFile& f = *it->second;
  if (size < f.data.size()) f.data.resize(size);
  if (f.synced > f.data.size()) f.synced = f.data.size();
  return absl::OkStatus();
}

absl::Status MemFileEnv::SyncDir(const std::string& dir) {
  MutexLock l(&mu_);
  for (auto it = durable_.begin(); it != durable_.end();) {
    it = DirOf(it->first) == dir ? durable_.erase(it) : std::next(it);
  }
  for (const auto& [path, f] : live_) {
    if (DirOf(path) == dir) durable_[path] = f;
  }
  return absl::OkStatus();
}

absl::Status MemFileEnv::CreateDirIfMissing(const std::string&) {
  return absl::OkStatus();
}

absl::StatusOr<std::vector<std::string>> MemFileEnv::ListDir(
    const std::string& dir) {
  MutexLock l(&mu_);
  std::vector<std::string> names;
  for (const auto& [path, f] : live_) {
    if (DirOf(path) == dir) names.push_back(path.substr(dir.size() + 1));
  }
  return names;
}

void MemFileEnv::CrashForTesting(uint64_t seed, bool garbage_in_torn_part) {
  MutexLock l(&mu_);
  std::mt19937_64 rng(seed);
  std::map<std::string, std::shared_ptr<MemFile>> next;
  for (const auto& [path, f] : durable_) {
    auto copy = std::make_shared<MemFile>();
    size_t unsynced = f->data.size() - f->synced;
    size_t kept = unsynced == 0 ? 0 : rng() % (unsynced + 1);
    copy->data = f->data.substr(0, f->synced + kept);
    if (garbage_in_torn_part) {
      for (size_t i = f->synced; i < copy->data.size(); ++i) {
        if (rng() % 4 == 0) copy->data[i] = static_cast<char>(rng());
      }
    }
    copy->synced = copy->data.size();
    next[path] = copy;
  }
  live_ = next;
  durable_ = std::move(next);
  fail_after_ = 0;
  failing_ = false;
}

void MemFileEnv::SetQuotaForTesting(uint64_t bytes, QuotaFailure where) {
  MutexLock l(&mu_);
  quota_ = bytes;
  quota_failure_ = where;
}

uint64_t MemFileEnv::UsedBytes() {
  MutexLock l(&mu_);
  return UsedBytesLocked();
}

uint64_t MemFileEnv::UsedBytesLocked() const {
  uint64_t used = 0;
  for (const auto& [path, f] : live_) used += f->data.size();
  return used;
}

void MemFileEnv::FailAppendsAfterForTesting(uint64_t bytes) {
  MutexLock l(&mu_);
  fail_after_ = bytes;
  failing_ = false;
}

}  // namespace radish::index
