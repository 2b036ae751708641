// LogStore: the default DescriptorStore. Records live durably in a data
// directory holding a checksummed write-ahead log and snapshots; memory holds
// only, per id, where its item's bytes lie (file, offset, length, CRC-32C of
// the item), never its floats: Get, Scan and compaction pread them from the
// files (Stats().cached_descriptor_bytes is 0).
//
// Files (NNN = a 20-digit generation number), created 0600 in a directory
// created 0700 by FileEnv::Posix():
//   wal-NNN.log    "RDWAL\0\0\1", then kBatch records, one per Write().
//   snap-NNN.snap  "RDSNP\0\0\1", kSnapHeader, kSnapItems..., kSnapEnd: the
//                  whole content as of the start of wal-NNN.log.
//   *.tmp          a snapshot being written; deleted on open.
//   LOCK           held while a store has the directory open.
// Record framing and payloads are in log_format.h: length:u32,
// masked CRC-32C:u32 over type and payload, type:u8, payload. All integers
// little-endian, floats IEEE-754 binary32.
//
// Write(): the batch (puts, deletes, meta, and the identity when it has
// puts) becomes one kBatch record, appended and fdatasync'ed before Write
// returns: one fsync per batch (group commit), and a batch is atomic because
// its single checksum covers all of it.
//
// Open(): takes the directory's lock (LOCK, flock'ed for the store's
// lifetime and naming its pid; a second open fails with FailedPrecondition
// and changes nothing), then reads every live file through log_reader.h,
// whose rules --verify shares: the newest snapshot snap-S, then every
// wal-G.log with G >= S in order. A torn tail of the newest log (an append a
// crash interrupted, with no intact batch after it) is dropped (the file
// truncated to its valid prefix and synced) and reported in
// Stats().recovery. Anything else that is wrong is DataLoss naming the file
// and byte offset, and nothing is changed: a damaged snapshot, damage in an
// older log or with an intact batch after it, a bad magic, a sequence gap, a
// missing snapshot or log the live files need. Only after every file read
// whole are *.tmp files and generations below S (leftovers of a finished
// compaction) deleted. `radish-index --salvage` copies what is intact out of
// a directory that refuses to open (log_salvage.h).
//
// Compact(): under the writer lock, creates wal-(G+1).log (fsync, fsync dir),
// copies the per-id locations (no floats) and switches writes to the new
// log; then, without blocking writers, copies each item's bytes from the old
// files (checking each item's CRC) into snap-(G+1).snap.tmp, fsyncs it,
// renames it into place, fsyncs the directory, repoints every id not
// overwritten meanwhile at the new snapshot, and deletes older generations.
// Files are read through open handles shared by readers (shared_ptr), so a
// reader that looked a location up before the repoint still preads a
// deleted file safely. A crash at any point leaves either the old snapshot with
// both logs or the new snapshot with the new log. Runs on a background thread
// when the log outgrows both `compact_log_bytes` and the last snapshot.
//
// Thread-safe. Writers serialise on one lock; Get, Scan and Stats only wait
// for the in-memory apply step, never for an fsync. Get preads outside the
// store's locks.
//
// Sources: log_store.cc (opening, the map, reads), log_store_write.cc,
// log_store_recovery.cc and log_store_compaction.cc.
#ifndef RADISH_INDEX_STORAGE_LOG_STORE_H_
#define RADISH_INDEX_STORAGE_LOG_STORE_H_

#include <map>
#include <memory>
#include <string>

#include "absl/base/thread_annotations.h"
#include "absl/container/btree_map.h"
#include "absl/strings/string_view.h"
#include "index/background_task.h"
#include "index/storage/file_env.h"
#include "index/storage/log_reader.h"
#include "index/storage/log_store_options.h"
#include "index/storage/store.h"
#include "index/sync.h"

namespace radish::index {

// Where a LogStore item's bytes lie: the file with key `file` (LogKey or
// SnapKey of a generation), `length` bytes at `offset`, whose CRC-32C is
// `crc`. 24 bytes per id.
struct LogItemLocation {
  uint64_t file = 0;
  uint64_t offset = 0;
  uint32_t length = 0;
  uint32_t crc = 0;
  bool operator==(const LogItemLocation&) const = default;
};

class LogStore final : public DescriptorStore {
 public:
  static absl::StatusOr<std::unique_ptr<LogStore>> Open(
      const std::string& dir, const LogStoreOptions& options = {});
  ~LogStore() override;

  absl::Status Write(WriteBatch batch) override;
  absl::StatusOr<DescriptorRecord> Get(absl::string_view id) const override;
  absl::Status ScanAfter(
      absl::string_view after,
      absl::FunctionRef<absl::Status(const DescriptorRecord&)> fn)
      const override;
  uint64_t Count() const override;
  std::optional<DescriptorIdentity> Identity() const override;
  std::optional<std::string> GetMeta(absl::string_view key) const override;
  StoreStats Stats() const override;
  absl::Status Compact() override;

  // Waits until no background compaction is queued or running.
  void WaitForCompactionForTesting();

 private:
  LogStore(std::string dir, const LogStoreOptions& options);
  absl::Status Recover();
  absl::Status LoadSnapshot(uint64_t gen);
  // Applies the log's intact batches; returns its torn tail (newest only).
  absl::StatusOr<std::optional<TornTail>> ReplayLog(uint64_t gen, bool newest);
  absl::Status StartLog(uint64_t gen) ABSL_EXCLUSIVE_LOCKS_REQUIRED(write_mu_);
  // Truncates the current log back to log_bytes_ after a failed append.
  absl::Status DropUnfinishedAppend() ABSL_EXCLUSIVE_LOCKS_REQUIRED(write_mu_);
  using Location = LogItemLocation;
  using LocationMap = absl::btree_map<std::string, Location, std::less<>>;
  using MetaMap = absl::btree_map<std::string, std::string, std::less<>>;
  using FileMap = std::map<uint64_t, std::shared_ptr<const RandomAccessFile>>;
  static uint64_t LogKey(uint64_t gen) { return 2 * gen; }
  static uint64_t SnapKey(uint64_t gen) { return 2 * gen + 1; }

  absl::Status Validate(const WriteBatch& batch) const
      ABSL_SHARED_LOCKS_REQUIRED(mu_);
  // Applies puts (by id and location), deletes and meta.
  void Apply(std::vector<std::pair<std::string, Location>> puts,
             const std::vector<std::string>& deletes,
             std::vector<std::pair<std::string, std::string>> meta)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  absl::Status OpenForReads(uint64_t key, const std::string& path)
      ABSL_LOCKS_EXCLUDED(mu_);
  // Reads and checks an item's bytes; ReadRecord also decodes them.
  static absl::Status ReadItem(const FileMap& files, const Location& loc,
                               std::string* bytes);
  static absl::StatusOr<DescriptorRecord> ReadRecord(
      const RandomAccessFile& file, const Location& loc,
      const std::optional<DescriptorIdentity>& identity, std::string* buf);
  absl::Status WriteSnapshot(uint64_t gen, const LocationMap& records,
                             const FileMap& files,
                             const std::optional<DescriptorIdentity>& identity,
                             const MetaMap& meta, uint64_t last_seq,
                             uint64_t* bytes, std::vector<Location>* placed);
  void DeleteGenerationsBelow(uint64_t gen);
  std::string LogPath(uint64_t gen) const;
  std::string SnapPath(uint64_t gen) const;

  const std::string dir_;
  FileEnv* const env_;
  const uint64_t compact_log_bytes_;
  // The directory's lock; released last, after the log is closed.
  std::unique_ptr<FileLock> lock_;

  // Lock order: compact_mu_, then write_mu_, then mu_.
  Mutex compact_mu_ ABSL_ACQUIRED_BEFORE(write_mu_);
  Mutex write_mu_ ABSL_ACQUIRED_BEFORE(mu_);
  std::unique_ptr<WritableFile> log_ ABSL_GUARDED_BY(write_mu_);
  uint64_t gen_ ABSL_GUARDED_BY(write_mu_) = 0;
  uint64_t last_seq_ ABSL_GUARDED_BY(write_mu_) = 0;
  uint64_t log_bytes_ ABSL_GUARDED_BY(write_mu_) = 0;
  uint64_t snapshot_bytes_ ABSL_GUARDED_BY(write_mu_) = 0;
  // After a failed append the log's tail is unknown: writes stop until
  // reopen. Not set for a full disk whose partial append was truncated away.
  absl::Status write_error_ ABSL_GUARDED_BY(write_mu_);

  mutable Mutex mu_;
  LocationMap records_ ABSL_GUARDED_BY(mu_);
  std::optional<DescriptorIdentity> identity_ ABSL_GUARDED_BY(mu_);
  MetaMap meta_ ABSL_GUARDED_BY(mu_);
  // Open read handles of every file a location names.
  FileMap files_ ABSL_GUARDED_BY(mu_);
  StoreStats stats_ ABSL_GUARDED_BY(mu_);

  // Compact() when a write finds the log outgrown; null when
  // compact_log_bytes is 0.
  std::unique_ptr<BackgroundTask> compaction_;
};

}  // namespace radish::index

#endif  // RADISH_INDEX_STORAGE_LOG_STORE_H_
