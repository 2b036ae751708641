// A FileEnv that keeps files in memory and can fake a power cut, for tests
// (like leveldb's memenv plus its fault-injection env).
//
// Durability model: a file's bytes survive a crash up to its last Sync(); a
// creation, rename or deletion survives once SyncDir() ran on its directory.
// CrashForTesting() rolls the namespace back to the last SyncDir of each
// directory and cuts every file to its synced length plus a random part of
// the unsynced bytes (a torn write), optionally with garbage in that part.
// Thread-safe.
#ifndef RADISH_INDEX_STORAGE_MEM_FILE_ENV_H_
#define RADISH_INDEX_STORAGE_MEM_FILE_ENV_H_

#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "absl/base/thread_annotations.h"
#include "absl/strings/string_view.h"
#include "index/storage/file_env.h"
#include "index/sync.h"

namespace radish::index {

class MemFileEnv final : public FileEnv {
 public:
  struct MemFile {
    std::string data;
    size_t synced = 0;
  };

  absl::StatusOr<std::unique_ptr<WritableFile>> NewAppendableFile(
      const std::string& path) override;
  absl::StatusOr<std::unique_ptr<WritableFile>> NewWritableFile(
      const std::string& path) override;
  absl::StatusOr<std::string> ReadFile(const std::string& path) override;
  absl::StatusOr<std::unique_ptr<RandomAccessFile>> NewRandomAccessFile(
      const std::string& path) override;
  absl::Status RenameFile(const std::string& from,
                          const std::string& to) override;
  absl::Status DeleteFile(const std::string& path) override;
  absl::Status TruncateFile(const std::string& path, uint64_t size) override;
  absl::Status SyncDir(const std::string& dir) override;
  absl::Status CreateDirIfMissing(const std::string& dir) override;
  absl::StatusOr<std::vector<std::string>> ListDir(
      const std::string& dir) override;
  // Locks live in this env, not in the files (a crash releases them).
  absl::StatusOr<std::unique_ptr<FileLock>> LockFile(const std::string& path,
                                                     LockMode mode) override;

  // Simulates a power cut (see the file comment). Deterministic in `seed`.
  // Files still open must not be used afterwards.
  void CrashForTesting(uint64_t seed, bool garbage_in_torn_part);

  // Appends calls fail with IOError after `bytes` more bytes (0 = never).
  void FailAppendsAfterForTesting(uint64_t bytes);

  // A full disk: the live files may hold at most `bytes` in all (0 = no
  // limit). kAppend: an append that does not fit lands in part and fails
  // with ResourceExhausted, as write(2) with ENOSPC. kSync: appends land
  // (buffered) and Sync fails with ResourceExhausted while the files are
  // over the quota, as fsync on a delayed-allocation filesystem.
  enum class QuotaFailure { kAppend, kSync };
  void SetQuotaForTesting(uint64_t bytes,
                          QuotaFailure where = QuotaFailure::kAppend);
  // Bytes the live files hold.
  uint64_t UsedBytes();

 private:
  class File;
  friend class File;
  class ReadFileHandle;
  friend class ReadFileHandle;
  class Lock;
  friend class Lock;

  absl::Status AppendTo(MemFile* f, absl::string_view data);
  absl::Status SyncFile(MemFile* f);
  absl::Status ReadAt(const MemFile* f, uint64_t offset, size_t n,
                      std::string* out);

  Mutex mu_;
  std::map<std::string, std::shared_ptr<MemFile>> live_ ABSL_GUARDED_BY(mu_);
  std::map<std::string, std::shared_ptr<MemFile>> durable_ ABSL_GUARDED_BY(mu_);
  uint64_t UsedBytesLocked() const ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  // Per locked path: > 0 shared holders, -1 an exclusive one.
  std::map<std::string, int> locks_ ABSL_GUARDED_BY(mu_);

  uint64_t fail_after_ ABSL_GUARDED_BY(mu_) = 0;
  uint64_t quota_ ABSL_GUARDED_BY(mu_) = 0;
  QuotaFailure quota_failure_ ABSL_GUARDED_BY(mu_) = QuotaFailure::kAppend;
  bool failing_ ABSL_GUARDED_BY(mu_) = false;
};

}  // namespace radish::index

#endif  // RADISH_INDEX_STORAGE_MEM_FILE_ENV_H_
