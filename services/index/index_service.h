// radish.v1.Index over the callback API: a thin adapter over the index
// library (index/index.h). Insert hands items to an InsertCommitter (group
// commit, one fsync per group); Import is an ImportReactor over a BulkLoad;
// Search and Delete run on a small WorkerPool, never on a gRPC reaction thread;
// Get and Stats only read memory and run inline.
#ifndef RADISH_SERVICES_INDEX_INDEX_SERVICE_H_
#define RADISH_SERVICES_INDEX_INDEX_SERVICE_H_

#include <cstdint>
#include <memory>
#include <string>

#include "absl/time/time.h"
#include "index/index.h"
#include "radish/v1/index.grpc.pb.h"
#include "services/common/bounded_stream_reactor.h"
#include "services/common/call_gate.h"
#include "services/common/idle_watch.h"
#include "services/common/worker_pool.h"
#include "services/index/insert_committer.h"
#include "services/index/tag_index.h"

namespace radish {

struct IndexServiceOptions {
  // Shown by Stats.
  std::string data_dir;
  // Must equal the index's IndexOptions::max_k (both come from --max_k).
  int max_k = 10000;
  // Search results per streamed message.
  int results_per_message = 256;
  // Unanswered items one Insert stream may have before the server stops
  // reading it (backpressure).
  int stream_in_flight = 1024;
  // Items one group commit may hold.
  size_t max_group = 4096;
  // Items one durable batch of an Import holds.
  size_t import_batch = 4096;
  // Search / delete workers (0: one per core) and calls that may wait.
  int workers = 0;
  int queue_depth = 256;
  // Requests one Insert stream may send (--max_stream_items); past it the
  // stream ends with RESOURCE_EXHAUSTED once the earlier ones are answered.
  // 0: no limit.
  int64_t max_stream_items = 0;
  // Token check and --max_concurrent_calls for every call; null: open.
  // Must outlive the service.
  CallGate* gate = nullptr;
  // An Insert that sends nothing for this long while none of its items is
  // being committed ends with DEADLINE_EXCEEDED; an Insert or Search whose
  // client reads nothing for this long is cancelled (--stream_idle_timeout).
  // Zero: never.
  absl::Duration stream_idle_timeout = absl::ZeroDuration();
  // The stored items' tags, filled while the index loaded (main.cc sets
  // LocalBackendOptions::on_load to TagIndex::Put); null: the service reads
  // them from the index itself, a second pass over the store.
  std::shared_ptr<TagIndex> tags;
};

class IndexService final : public v1::Index::CallbackService {
 public:
  // `index` must outlive the service.
  IndexService(index::Index* index, IndexServiceOptions options);
  ~IndexService() override;

  // Answers what is queued, then stops the committer and the workers. Call
  // after the server has shut down (RunServer's on_shutdown).
  void Shutdown();

  grpc::ServerBidiReactor<v1::InsertRequest, v1::InsertResponse>* Insert(
      grpc::CallbackServerContext* context) override;
  grpc::ServerReadReactor<v1::ImportRequest>* Import(
      grpc::CallbackServerContext* context,
      v1::ImportResponse* response) override;
  grpc::ServerUnaryReactor* Get(grpc::CallbackServerContext* context,
                                const v1::GetRequest* request,
                                v1::GetResponse* response) override;
  grpc::ServerUnaryReactor* List(grpc::CallbackServerContext* context,
                                 const v1::ListRequest* request,
                                 v1::ListResponse* response) override;
  grpc::ServerUnaryReactor* Delete(grpc::CallbackServerContext* context,
                                   const v1::DeleteRequest* request,
                                   v1::DeleteResponse* response) override;
  grpc::ServerUnaryReactor* Stats(grpc::CallbackServerContext* context,
                                  const v1::StatsRequest* request,
                                  v1::StatsResponse* response) override;
  grpc::ServerWriteReactor<v1::SearchResponse>* Search(
      grpc::CallbackServerContext* context,
      const v1::SearchRequest* request) override;
  grpc::ServerBidiReactor<v1::SearchStreamRequest, v1::SearchStreamResponse>*
  SearchStream(grpc::CallbackServerContext* context) override;

  const InsertCommitter& committer() const { return committer_; }
  // True while a search or delete would find the work queue full.
  bool queue_full() const { return pool_->full(); }

 private:
  index::Index* const index_;
  const IndexServiceOptions options_;
  // The stored items' metadata, for filters; declared before committer_,
  // which updates it.
  const std::shared_ptr<TagIndex> tags_;
  InsertCommitter committer_;
  std::unique_ptr<WorkerPool> pool_;
  std::unique_ptr<IdleWatch> idle_watch_;  // null: no idle timeout
  BoundedStreamOptions insert_options_;    // Insert's
  BoundedStreamOptions search_stream_options_;
};

}  // namespace radish

#endif  // RADISH_SERVICES_INDEX_INDEX_SERVICE_H_
