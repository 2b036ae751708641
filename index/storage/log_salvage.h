// Recovery of a data directory that LogStore::Open refuses
// (`radish-index --salvage --data DIR --salvage_to NEW`): copies every
// intact item and meta entry of DIR into a fresh LogStore at NEW and reports
// what it could not read, by file and byte offset. DIR is never changed: it
// is read with its lock held shared (a running server is refused, and none
// can start meanwhile), and NEW must be new or empty.
//
// Reading goes through log_reader.h with a damage sink: damage is reported
// and reading resumes at the next intact record. The newest snapshot's
// intact item records come first, then every intact batch of the live logs
// in order, puts replacing and deletes removing (a delete of an id not there
// is skipped); batches missing between intact ones are counted as lost. NEW
// is then checked with VerifyLogStore. Files of superseded generations are
// not read.
#ifndef RADISH_INDEX_STORAGE_LOG_SALVAGE_H_
#define RADISH_INDEX_STORAGE_LOG_SALVAGE_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "index/storage/file_env.h"
#include "index/storage/log_reader.h"

namespace radish::index {

struct SalvageReport {
  std::string from, to;
  uint64_t snapshot_generation = 0;      // 0: none read
  uint64_t snapshot_items = 0;           // items read from the snapshot
  uint64_t snapshot_items_expected = 0;  // its header's count, when read
  uint64_t logs = 0;
  uint64_t batches = 0;  // intact batches applied
  uint64_t puts = 0;
  uint64_t deletes = 0;  // applied
  uint64_t bytes_read = 0;
  // Written to `to`.
  uint64_t items = 0;
  uint64_t meta = 0;
  // Lost.
  std::vector<LogDamage> damage;  // in reading order
  uint64_t bytes_lost = 0;        // in damaged stretches
  uint64_t batches_lost = 0;      // sequence numbers missing between batches
  uint64_t items_lost = 0;  // a snapshot's missing count, undecodable items
  uint64_t files_lost = 0;  // missing from the live set, or unreadable
  // The newest log's torn tail: an append a crash interrupted, never
  // acknowledged, so not counted as lost.
  bool torn_tail = false;
  std::string tail_file;
  TornTail tail;
  std::vector<std::string> notes;  // missing files, what was not written
  bool verified = false;           // `to` passed VerifyLogStore

  // Whether everything DIR held was copied.
  bool lossless() const;
  // A few lines for people: what was recovered, then each loss by file and
  // offset, ending in "nothing lost" or a count of what was.
  std::string Summary() const;
};

// nullptr `env` means FileEnv::Posix(). Errors: `from` unreadable or locked
// by a running server, `to` not empty, or `to` not writable.
absl::StatusOr<SalvageReport> SalvageLogStore(const std::string& from,
                                              const std::string& to,
                                              FileEnv* env = nullptr);

}  // namespace radish::index

#endif  // RADISH_INDEX_STORAGE_LOG_SALVAGE_H_
