// ImportReactor: one Import call (index.proto), a client stream over an
// index::BulkLoad (index/bulk_load.h). Each message is handled on a pool
// worker, never on a reaction thread: its items are checked alone (id,
// vectors; the load checks the rest) and gathered into batches of
// `batch_items`; a full batch is stored (one durable write) before the next
// message is read, so gRPC flow control holds the
// client back meanwhile and at most one batch waits in memory. When the
// client ends its stream the load commits (normalisers, pre-filter) and the
// call answers with the counts and the first refused items. A call the
// client cancels, or one the pool refuses, commits what was stored.
//
// The stored items' metadata goes into the TagIndex as each batch is
// stored; searches are refused until the commit anyway.
#ifndef RADISH_SERVICES_INDEX_IMPORT_REACTOR_H_
#define RADISH_SERVICES_INDEX_IMPORT_REACTOR_H_

#include <grpcpp/grpcpp.h>

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "index/bulk_load.h"
#include "index/index.h"
#include "radish/v1/index.pb.h"
#include "services/common/call_gate.h"
#include "services/common/worker_pool.h"
#include "services/index/tag_index.h"

namespace radish {

class ImportReactor final : public grpc::ServerReadReactor<v1::ImportRequest> {
 public:
  struct Options {
    size_t batch_items = 4096;  // items a durable batch holds at most
    size_t max_errors = 1000;   // refused items named in the response
  };

  // Starts reading, or finishes at once with `admitted`'s error. Deletes
  // itself when done.
  ImportReactor(grpc::CallbackServerContext* context, index::Index* index,
                WorkerPool* pool, TagIndex* tags, v1::ImportResponse* response,
                Options options, absl::StatusOr<CallGate::Ticket> admitted);

  void OnReadDone(bool ok) override;
  void OnDone() override { delete this; }

 private:
  // Checks and keeps the message's items; starts the load on the first.
  absl::Status Take(v1::ImportRequest& request);
  void Refuse(const std::string& id, const absl::Status& status);
  // On a worker, after each read: takes the message (`ok`) or ends the
  // stream, stores a full batch, then reads on or commits and finishes.
  void Continue(bool ok);
  // Stores batch_ through load_.
  absl::Status StoreBatch();
  void Commit(absl::Status status);

  grpc::CallbackServerContext* const context_;
  index::Index* const index_;
  WorkerPool* const pool_;
  TagIndex* const tags_;
  v1::ImportResponse* const response_;
  const Options options_;
  std::optional<CallGate::Ticket> ticket_;  // held until OnDone

  // Each step hands over to the next (read, worker, read), so one runs at
  // a time and nothing here needs a lock.
  v1::ImportRequest request_;
  bool first_ = true;
  std::unique_ptr<index::BulkLoad> load_;
  std::vector<index::DescriptorRecord> batch_;
};

}  // namespace radish

#endif  // RADISH_SERVICES_INDEX_IMPORT_REACTOR_H_
