// BulkLoad: many records into an Index (index.h) at once, as `radish import`
// does, without the per-write work of Upsert: records arrive in large
// batches, each written durably as one store batch (one fsync), and the
// global normalisers are computed and the pre-filter built once, by Commit.
//
// While a load runs (Index::StartBulkLoad until Commit):
// - Searches are refused with Unavailable ("a bulk load is in progress"):
//   the rows are there but the normalisers are not computed yet, so a search
//   could only rank with the old ones. Upsert, Delete, SetProfile,
//   RecomputeNormalisers and a second StartBulkLoad are refused the same way.
// - Get, List, Stats and Compact go on; Get and List see each batch's
//   records once Add returns.
//
// Errors are per record: Add checks each record alone (id, values, the
// index's identity and profile, an id already sent in this load, an id
// already stored without `upsert`) and returns the refused ones, each with
// its id and why; the rest of the batch is written. An error writing the
// batch itself is Add's status, and none of that batch was stored.
//
// Crash: the first stored batch marks the index as loading (a store meta
// entry); Commit clears the mark. Batches already durable stay: a crash, or
// a BulkLoad destroyed without Commit (which commits), leaves every record
// of every batch Add returned for, and none of a batch it did not. Opening
// an index that still has the mark finishes the load: the normalisers are
// recomputed over what it holds and the mark cleared, so nothing is
// half-visible (no record ranks with normalisers that did not see it).
// Loading the same records again with `upsert` resumes an interrupted load.
//
// Not thread-safe: one thread (at a time) calls a BulkLoad. It must not
// outlive its Index.
#ifndef RADISH_INDEX_BULK_LOAD_H_
#define RADISH_INDEX_BULK_LOAD_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/container/flat_hash_set.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "index/descriptor_record.h"
#include "index/index.h"

namespace radish::index {

struct BulkLoadOptions {
  // false: an id already stored is refused (AlreadyExists) and kept as it
  // is; true: it is replaced.
  bool upsert = false;
};

// A record Add refused, and why.
struct RefusedRecord {
  std::string id;
  absl::Status status;
};

class BulkLoad {
 public:
  // Commits if Commit was not called (file comment).
  ~BulkLoad();
  BulkLoad(const BulkLoad&) = delete;
  BulkLoad& operator=(const BulkLoad&) = delete;

  // Writes the records that pass their checks as one durable batch and
  // returns the others (file comment). At most IndexOptions::max_batch.
  // FailedPrecondition after Commit.
  absl::StatusOr<std::vector<RefusedRecord>> Add(
      std::vector<DescriptorRecord> batch);
  // Computes the normalisers over the whole set, clears the loading mark
  // and builds the pre-filter (in the background with background_rebuild);
  // searches are served again once it returns. A second call is a no-op.
  absl::Status Commit();

  // Records stored by Add so far.
  uint64_t stored() const { return stored_; }

 private:
  friend class Index;
  BulkLoad(Index::Impl* impl, BulkLoadOptions options)
      : impl_(impl), options_(options) {}

  Index::Impl* const impl_;
  const BulkLoadOptions options_;
  // Ids this load stored: each may be stored once (a refused one may be
  // sent again).
  absl::flat_hash_set<std::string> seen_;
  uint64_t stored_ = 0;
  bool committed_ = false;
};

}  // namespace radish::index

#endif  // RADISH_INDEX_BULK_LOAD_H_
