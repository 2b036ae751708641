// An offline check of a LogStore data directory (`radish-index --verify`):
// reads every live snapshot and log without changing a byte, through the
// same rules as LogStore::Open (log_reader.h), so it fails exactly where
// Open refuses: damage anywhere, a sequence gap, a missing snapshot or log.
// Beyond Open it decodes every item in full and checks it against the
// store's identity and validation, and replays the deletes; what that finds,
// Open would only meet on a Get.
//
// A torn tail of the newest log is what a crash leaves and is reported, not
// a problem. It takes the directory's lock shared (never waiting, creating
// nothing); a directory a running server holds is still checked, and the
// summary says so.
#ifndef RADISH_INDEX_STORAGE_LOG_VERIFY_H_
#define RADISH_INDEX_STORAGE_LOG_VERIFY_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "index/storage/file_env.h"

namespace radish::index {

struct LogVerifyReport {
  uint64_t snapshot_generation = 0;  // 0: no snapshot
  uint64_t snapshot_items = 0;
  uint64_t logs = 0;     // live logs read
  uint64_t batches = 0;  // kBatch records that verified
  uint64_t puts = 0;     // items decoded in batches
  uint64_t deletes = 0;
  uint64_t last_sequence = 0;
  uint64_t items = 0;  // ids stored after the last good batch
  uint64_t bytes = 0;  // bytes read
  // The newest log's torn tail, which the next open truncates.
  bool torn_tail = false;
  std::string tail_file;
  uint64_t tail_offset = 0;
  uint64_t tail_bytes = 0;
  std::string tail_reason;
  // Set when a server holds the directory ("locked by pid N").
  std::string in_use;
  // Files the next open deletes (*.tmp, generations below the snapshot).
  std::vector<std::string> leftovers;
  // Empty when the directory verified.
  std::vector<std::string> problems;

  bool ok() const { return problems.empty(); }
  // A few lines for people, ending in "OK" or "FAILED".
  std::string Summary() const;
};

// Verifies `dir`; nullptr `env` means FileEnv::Posix(). An error only when
// the directory cannot be listed or a file cannot be read; damage is in the
// report.
absl::StatusOr<LogVerifyReport> VerifyLogStore(const std::string& dir,
                                               FileEnv* env = nullptr);

}  // namespace radish::index

#endif  // RADISH_INDEX_STORAGE_LOG_VERIFY_H_
