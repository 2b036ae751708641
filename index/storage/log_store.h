// LogStore: the default DescriptorStore. Records live in memory and durably
// in a data directory holding a checksummed write-ahead log and snapshots.
//
// Files (NNN = a 20-digit generation number):
//   wal-NNN.log    "RDWAL\0\0\1", then kBatch records, one per Write().
//   snap-NNN.snap  "RDSNP\0\0\1", kSnapHeader, kSnapItems..., kSnapEnd: the
//                  whole content as of the start of wal-NNN.log.
//   *.tmp          a snapshot being written; deleted on open.
// Record framing and payloads are in log_format.h: length:u32,
// masked CRC-32C:u32 over type and payload, type:u8, payload. All integers
// little-endian, floats IEEE-754 binary32.
//
// Write(): the batch (puts, deletes, meta, and the identity on the first put)
// becomes one kBatch record, appended and fdatasync'ed before Write returns:
// one fsync per batch (group commit), and a batch is atomic because its
// single checksum covers all of it.
//
// Open(): loads the newest snapshot snap-S (a damaged snapshot is DataLoss:
// snapshots are only ever renamed into place whole), then replays every
// wal-G.log with G >= S in order. In the last log, the first record that is
// incomplete or fails its checksum ends the replay: that torn tail is dropped
// (the file truncated to its valid prefix) and reported in Stats().recovery.
// The same in an earlier log is DataLoss, since later batches depend on it.
// Files of generations below S are leftovers of a finished compaction and
// are deleted.
//
// Compact(): under the writer lock, creates wal-(G+1).log (fsync, fsync dir),
// copies the content (shared record pointers, no floats) and switches writes
// to the new log; then, without blocking writers, writes snap-(G+1).snap.tmp,
// fsyncs it, renames it into place, fsyncs the directory, and deletes older
// generations. A crash at any point leaves either the old snapshot with both
// logs or the new snapshot with the new log. Runs on a background thread
// when the log outgrows both `compact_log_bytes` and the last snapshot.
//
// Thread-safe. Writers serialise on one lock; Get, Scan and Stats only wait
// for the in-memory apply step, never for an fsync.
#ifndef RADISH_INDEX_STORAGE_LOG_STORE_H_
#define RADISH_INDEX_STORAGE_LOG_STORE_H_

#include <memory>
#include <string>
#include <thread>

#include "absl/base/thread_annotations.h"
#include "absl/strings/string_view.h"
#include "index/storage/file_env.h"
#include "index/storage/store.h"
#include "index/storage/store_content.h"
#include "index/sync.h"

namespace radish::index {

struct LogStoreOptions {
  // File access; nullptr means FileEnv::Posix(). Not owned.
  FileEnv* env = nullptr;
  // Background compaction once the log exceeds this many bytes and the last
  // snapshot; 0 = only on explicit Compact().
  uint64_t compact_log_bytes = uint64_t{256} << 20;
};

class LogStore final : public DescriptorStore {
 public:
  static absl::StatusOr<std::unique_ptr<LogStore>> Open(
      const std::string& dir, const LogStoreOptions& options = {});
  ~LogStore() override;

  absl::Status Write(WriteBatch batch) override;
  absl::StatusOr<DescriptorRecord> Get(absl::string_view id) const override;
  absl::Status Scan(absl::FunctionRef<absl::Status(const DescriptorRecord&)> fn)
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
  absl::Status ReplayLog(uint64_t gen, bool is_last);
  absl::Status StartLog(uint64_t gen) ABSL_EXCLUSIVE_LOCKS_REQUIRED(write_mu_);
  absl::Status WriteSnapshot(
      uint64_t gen, const StoreContent::RecordMap& records,
      const std::optional<DescriptorIdentity>& identity,
      const absl::btree_map<std::string, std::string, std::less<>>& meta,
      uint64_t last_seq, uint64_t* bytes);
  void DeleteGenerationsBelow(uint64_t gen);
  void BackgroundLoop();
  std::string LogPath(uint64_t gen) const;
  std::string SnapPath(uint64_t gen) const;

  const std::string dir_;
  FileEnv* const env_;
  const uint64_t compact_log_bytes_;

  // Lock order: compact_mu_, then write_mu_, then mu_; bg_mu_ is a leaf.
  Mutex compact_mu_ ABSL_ACQUIRED_BEFORE(write_mu_);
  Mutex write_mu_ ABSL_ACQUIRED_BEFORE(mu_);
  std::unique_ptr<WritableFile> log_ ABSL_GUARDED_BY(write_mu_);
  uint64_t gen_ ABSL_GUARDED_BY(write_mu_) = 0;
  uint64_t last_seq_ ABSL_GUARDED_BY(write_mu_) = 0;
  uint64_t log_bytes_ ABSL_GUARDED_BY(write_mu_) = 0;
  uint64_t snapshot_bytes_ ABSL_GUARDED_BY(write_mu_) = 0;
  // After a failed append the log's tail is unknown: writes stop until reopen.
  absl::Status write_error_ ABSL_GUARDED_BY(write_mu_);

  mutable Mutex mu_;
  StoreContent content_ ABSL_GUARDED_BY(mu_);
  StoreStats stats_ ABSL_GUARDED_BY(mu_);

  Mutex bg_mu_;
  CondVar bg_cv_;
  bool stop_ ABSL_GUARDED_BY(bg_mu_) = false;
  bool compact_requested_ ABSL_GUARDED_BY(bg_mu_) = false;
  bool compacting_ ABSL_GUARDED_BY(bg_mu_) = false;
  std::thread background_;
};

}  // namespace radish::index

#endif  // RADISH_INDEX_STORAGE_LOG_STORE_H_
