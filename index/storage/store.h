// DescriptorStore: where the index's records live durably (style §5 seams).
// Nothing above this header knows which implementation it has: LogStore
// (log_store.h, the default) or MemoryStore (memory_store.h, for tests).
//
// Contract, for every implementation:
// - Write() applies a WriteBatch atomically: after a crash either all of it
//   or none of it is there, and it is durable once Write returns OK (one
//   fsync covers the whole batch: group commit).
// - A batch that fails validation changes nothing.
// - Identity lock (style L6): the first put records its descriptor version,
//   parameter key and vector sizes; a later put with another identity fails
//   with FailedPrecondition naming both. The lock survives deleting every
//   record.
// - Every method is thread-safe. Scan's callback runs under the store's read
//   lock: it must not call back into the store's writers.
#ifndef RADISH_INDEX_STORAGE_STORE_H_
#define RADISH_INDEX_STORAGE_STORE_H_

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/functional/function_ref.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "index/descriptor_record.h"

namespace radish::index {

// One atomic change. A put of an existing id replaces it. An id may not
// appear twice (puts and deletes together); deleting an unknown id is
// NotFound. `meta` entries are small values owned by the layer above (the
// index keeps its normaliser state there), replaced by key.
struct WriteBatch {
  std::vector<DescriptorRecord> puts;
  std::vector<std::string> deletes;
  std::vector<std::pair<std::string, std::string>> meta;
};

// What opening a store found in its files.
struct RecoveryReport {
  uint64_t batches_replayed = 0;
  bool snapshot_loaded = false;
  // A torn or corrupt tail of the last log: detected by checksum, dropped.
  bool tail_dropped = false;
  std::string tail_file;
  uint64_t tail_offset = 0;
  uint64_t tail_dropped_bytes = 0;
  std::string tail_reason;
};

struct StoreStats {
  std::string kind;  // "log" or "memory"
  uint64_t count = 0;
  uint64_t last_sequence = 0;
  uint64_t generation = 0;      // log store: current log generation
  uint64_t log_bytes = 0;       // bytes in the current log
  uint64_t snapshot_bytes = 0;  // bytes in the newest snapshot
  uint64_t compactions = 0;     // completed since open
  // Bytes of descriptor floats the store itself holds in memory (the log
  // store keeps only locations in its files: 0).
  uint64_t cached_descriptor_bytes = 0;
  RecoveryReport recovery;
};

class DescriptorStore {
 public:
  virtual ~DescriptorStore() = default;

  // Atomic and durable on OK; see the file comment.
  virtual absl::Status Write(WriteBatch batch) = 0;

  absl::Status Put(std::vector<DescriptorRecord> records) {
    WriteBatch b;
    b.puts = std::move(records);
    return Write(std::move(b));
  }
  absl::Status Delete(std::vector<std::string> ids) {
    WriteBatch b;
    b.deletes = std::move(ids);
    return Write(std::move(b));
  }

  // NotFound for an unknown id. The record carries the store's identity.
  virtual absl::StatusOr<DescriptorRecord> Get(absl::string_view id) const = 0;
  // Visits, in id order, every record whose id sorts after `after` (all of
  // them for ""); stops at the first non-OK status and returns it.
  virtual absl::Status ScanAfter(
      absl::string_view after,
      absl::FunctionRef<absl::Status(const DescriptorRecord&)> fn) const = 0;
  absl::Status Scan(
      absl::FunctionRef<absl::Status(const DescriptorRecord&)> fn) const {
    return ScanAfter("", fn);
  }
  virtual uint64_t Count() const = 0;
  virtual std::optional<DescriptorIdentity> Identity() const = 0;
  virtual std::optional<std::string> GetMeta(absl::string_view key) const = 0;
  virtual StoreStats Stats() const = 0;
  // Rewrites the live set so that files stop growing with overwritten and
  // deleted records. A no-op where there are no files.
  virtual absl::Status Compact() = 0;
};

}  // namespace radish::index

#endif  // RADISH_INDEX_STORAGE_STORE_H_
