// How a LogStore data directory is read back: which files are live, what a
// crash can leave (a torn tail, dropped) and what it cannot (damage, refused
// with DATA_LOSS naming the file and byte offset). LogStore::Open,
// VerifyLogStore (`radish-index --verify`) and SalvageLogStore
// (`radish-index --salvage`) all read through these functions, so they
// cannot disagree about what is damage.
//
// What a crash can leave: each batch is appended and fdatasync'ed before the
// next is written, and a log is created, its magic written and synced (file
// and directory) before any batch goes to it. So only the one append in
// flight, the end of the newest log, can be short or hold bytes that never
// reached the disk. Hence:
// - Torn tail: in the newest log, the first record that is cut short by the
//   end of the file or fails its checksum, when no intact batch (a record
//   with a good checksum and a later sequence number) starts anywhere after
//   it; or a newest log that is only part of its magic (or zeros). Dropped.
// - Damage, everything else: such a record with an intact batch after it,
//   the same in an older log, a bad magic, a record whose checksum holds but
//   that is not a batch or does not decode, a batch whose sequence number
//   does not follow the one before, any flaw in a snapshot (snapshots are
//   renamed into place only when whole), and a missing file the live set
//   needs (PlanLogDir).
// Damage confined to the last record of the newest log looks exactly like
// an interrupted append and is dropped as one.
#ifndef RADISH_INDEX_STORAGE_LOG_READER_H_
#define RADISH_INDEX_STORAGE_LOG_READER_H_

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/functional/function_ref.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "index/descriptor_record.h"
#include "index/storage/log_format.h"

namespace radish::index {

// The files of a data directory, as recovery uses them.
struct LogDirPlan {
  uint64_t snapshot = 0;                // newest snapshot's generation; 0: none
  std::vector<uint64_t> logs;           // generations >= snapshot, ascending
  std::vector<std::string> temporary;   // *.tmp: unfinished snapshots
  std::vector<std::string> superseded;  // files of older generations
  // Why the live files are not a whole chain, naming the missing file;
  // empty when they are.
  std::string missing;
};

// From the file names in `dir`. The live set is whole when the oldest live
// log is wal-S for the newest snapshot snap-S (wal-1 without a snapshot: a
// log of a later generation is only made by a compaction, which writes its
// snapshot before deleting anything) and no generation is skipped.
LogDirPlan PlanLogDir(const std::string& dir,
                      const std::vector<std::string>& names);
// DataLoss with plan.missing, or OK.
absl::Status CheckLogDirPlan(const LogDirPlan& plan);

// One damaged stretch of a file: `bytes` from `offset` (to the next intact
// record or the end of the file), or `batches` missing before the intact
// batch at `offset` (a sequence gap; `bytes` 0).
struct LogDamage {
  std::string path;
  uint64_t offset = 0;
  uint64_t bytes = 0;
  uint64_t batches = 0;
  std::string why;
  // "PATH is damaged at byte OFFSET: WHY"; the DATA_LOSS message.
  std::string Message() const;
};
// Where damage goes. Empty (Open, --verify): reading stops with DATA_LOSS.
// Set (--salvage): the damage is reported and reading resumes at the next
// intact record.
using LogDamageSink = std::function<void(const LogDamage&)>;

// The newest log's end that recovery drops (an interrupted append).
struct TornTail {
  uint64_t offset = 0;  // below the magic's size: the header is incomplete
  uint64_t bytes = 0;
  std::string reason;
};

// An intact batch of a log, with the positions a store needs.
struct LogBatch {
  uint64_t offset = 0;                      // of the record in the file
  uint64_t payload_offset = 0;              // of its payload in the file
  absl::string_view payload;                // points into the file's bytes
  log_format::Batch batch;                  // puts carry their ids only
  std::vector<log_format::ItemSpan> spans;  // each put's bytes in payload
};

// Reads the log at `path`, whose bytes are `data`. `newest`: the newest live
// log, the only one that may end in a torn tail. `*last_seq`: on entry the
// sequence number the first batch must follow, on return the last batch's.
// Calls `on_batch` for each intact batch in order; an error from it ends the
// read and is returned with the file and offset prepended. Returns the torn
// tail, if any.
absl::StatusOr<std::optional<TornTail>> ReadLog(
    const std::string& path, absl::string_view data, bool newest,
    uint64_t* last_seq, absl::FunctionRef<absl::Status(LogBatch&)> on_batch,
    const LogDamageSink& on_damage = nullptr);

struct SnapshotHeader {
  uint64_t last_seq = 0;
  std::optional<DescriptorIdentity> identity;
  std::vector<std::pair<std::string, std::string>> meta;
  uint64_t count = 0;  // items the snapshot holds
};
// One kSnapItems record.
struct SnapshotItems {
  uint64_t offset = 0;
  uint64_t payload_offset = 0;
  absl::string_view payload;
  std::vector<log_format::ItemSpan> spans;  // each item's bytes in payload
};

// Reads the snapshot at `path`, whose bytes are `data`: its header, then its
// item records, then its end record whose count must match. Callback errors
// are returned with the file and offset prepended.
absl::Status ReadSnapshot(
    const std::string& path, absl::string_view data,
    absl::FunctionRef<absl::Status(SnapshotHeader&)> on_header,
    absl::FunctionRef<absl::Status(const SnapshotItems&)> on_items,
    const LogDamageSink& on_damage = nullptr);

}  // namespace radish::index

#endif  // RADISH_INDEX_STORAGE_LOG_READER_H_
