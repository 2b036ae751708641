// The I/O seam of the log store (style L4): every file access goes through a
// FileEnv so tests can keep files in memory and fake crashes (MemFileEnv)
// while production uses POSIX (FileEnv::Posix()).
//
// Paths are plain strings; directories are joined with '/'. Every method is
// thread-safe; one WritableFile is used by one thread at a time.
#ifndef RADISH_INDEX_STORAGE_FILE_ENV_H_
#define RADISH_INDEX_STORAGE_FILE_ENV_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace radish::index {

class WritableFile {
 public:
  virtual ~WritableFile() = default;
  // Appends bytes; they are durable only after Sync() returns OK.
  virtual absl::Status Append(absl::string_view data) = 0;
  // fsync (fdatasync) of the file's contents.
  virtual absl::Status Sync() = 0;
  virtual absl::Status Close() = 0;
};

// Positional reads of a file that may still be growing (the log being
// appended) or that may already be unlinked (a log compaction deleted): an
// open handle keeps the bytes readable, as an open POSIX fd does. Thread-safe.
class RandomAccessFile {
 public:
  virtual ~RandomAccessFile() = default;
  // Reads exactly `n` bytes at `offset` into *out; fewer is DataLoss.
  virtual absl::Status Read(uint64_t offset, size_t n,
                            std::string* out) const = 0;
};

// A lock on a file, held until the object is destroyed.
class FileLock {
 public:
  virtual ~FileLock() = default;
};

class FileEnv {
 public:
  virtual ~FileEnv() = default;

  // The process-wide POSIX env; never deleted.
  static FileEnv* Posix();

  // Opens for appending, creating the file if it is missing.
  virtual absl::StatusOr<std::unique_ptr<WritableFile>> NewAppendableFile(
      const std::string& path) = 0;
  // Creates or truncates.
  virtual absl::StatusOr<std::unique_ptr<WritableFile>> NewWritableFile(
      const std::string& path) = 0;
  virtual absl::StatusOr<std::string> ReadFile(const std::string& path) = 0;
  // Opens for positional reads.
  virtual absl::StatusOr<std::unique_ptr<RandomAccessFile>> NewRandomAccessFile(
      const std::string& path) = 0;
  // Atomic replace; durable after SyncDir of the directory.
  virtual absl::Status RenameFile(const std::string& from,
                                  const std::string& to) = 0;
  virtual absl::Status DeleteFile(const std::string& path) = 0;
  virtual absl::Status TruncateFile(const std::string& path, uint64_t size) = 0;
  // Makes creations, renames and deletions in `dir` durable.
  virtual absl::Status SyncDir(const std::string& dir) = 0;
  virtual absl::Status CreateDirIfMissing(const std::string& dir) = 0;
  // Names (not paths) of the plain files in `dir`.
  virtual absl::StatusOr<std::vector<std::string>> ListDir(
      const std::string& dir) = 0;

  // kExclusive: one holder at a time (POSIX: flock LOCK_EX|LOCK_NB on `path`,
  // created if missing, which then names this process's pid). kShared: for
  // readers that change nothing: any number at a time but not while an
  // exclusive holder has it; a missing file is nothing to lock (OK, null).
  // FailedPrecondition("locked by pid N") when the other kind is held, also
  // by another lock in this process.
  enum class LockMode { kExclusive, kShared };
  virtual absl::StatusOr<std::unique_ptr<FileLock>> LockFile(
      const std::string& path, LockMode mode) = 0;
};

}  // namespace radish::index

#endif  // RADISH_INDEX_STORAGE_FILE_ENV_H_
