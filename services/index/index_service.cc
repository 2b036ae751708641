#include "services/index/index_service.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <deque>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/container/flat_hash_map.h"
#include "absl/strings/str_cat.h"
#include "services/common/rejected_reactor.h"
#include "services/common/status_to_grpc.h"
#include "services/index/convert.h"

namespace radish {
namespace {

// OK while the client still waits for this call; `what` says where we are.
absl::Status CheckCallAlive(grpc::CallbackServerContext* context,
                            absl::string_view what) {
  if (context->IsCancelled()) {
    return absl::CancelledError(
        absl::StrCat("the client cancelled the call ", what));
  }
  if (context->deadline() < std::chrono::system_clock::now()) {
    return absl::DeadlineExceededError(
        absl::StrCat("the call's deadline passed ", what));
  }
  return absl::OkStatus();
}

void SetItemError(const absl::Status& s, v1::InsertResponse* response) {
  response->mutable_error()->set_code(static_cast<int>(s.code()));
  response->mutable_error()->set_message(std::string(s.message()));
}

// One Insert call. Reads a request, checks what it can alone (id, vector
// lengths, finiteness, an id repeated on this stream), hands it to the
// committer, and reads the next while fewer than `max_in_flight` items are
// unanswered. Responses go out in request order, one write at a time, each
// once its item is durable or refused. Finishes when the client has stopped
// sending and every item has been answered. Past `max_items` requests it
// stops reading and, once the rest are answered, finishes with
// RESOURCE_EXHAUSTED.
class InsertReactor final
    : public grpc::ServerBidiReactor<v1::InsertRequest, v1::InsertResponse> {
 public:
  InsertReactor(grpc::CallbackServerContext* context,
                InsertCommitter* committer, int max_in_flight,
                int64_t max_items, CallGate::Ticket ticket,
                IdleWatch* idle_watch)
      : context_(context),
        committer_(committer),
        max_in_flight_(static_cast<size_t>(std::max(max_in_flight, 1))),
        max_items_(max_items),
        ticket_(std::move(ticket)),
        idle_watch_(idle_watch) {
    if (idle_watch_) idle_ = idle_watch_->Add([this] { OnIdle(); });
    StartRead(&request_);
  }

  void OnReadDone(bool ok) override {
    if (idle_) idle_->Touch();
    std::unique_lock<std::mutex> lock(mu_);
    read_outstanding_ = false;
    if (!ok) {
      reads_done_ = true;
      MaybeFinish(lock);
      return;
    }
    if (broken_ || finished_) return;
    if (max_items_ > 0 && next_seq_ >= static_cast<uint64_t>(max_items_)) {
      over_limit_ = true;  // drop this one and read no more
      reads_done_ = true;
      MaybeFinish(lock);
      return;
    }
    const uint64_t seq = next_seq_++;
    slots_.emplace_back();
    slots_.back().response.set_id(request_.id());
    std::optional<InsertCommitter::Item> item;
    if (absl::Status s = Prepare(seq, &item); !s.ok()) {
      SetItemError(s, &slots_.back().response);
      slots_.back().ready = true;
      Flush();
    } else {
      ++in_committer_;
    }
    ReadMoreIfRoom();
    lock.unlock();
    // Outside the lock: after Shutdown, `done` runs inside Submit.
    if (item) committer_->Submit(*std::move(item));
  }

  void OnWriteDone(bool ok) override {
    if (idle_) idle_->Touch();
    std::unique_lock<std::mutex> lock(mu_);
    slots_.pop_front();
    ++first_seq_;
    writing_ = false;
    if (!ok) broken_ = true;  // the client is gone
    Flush();
    ReadMoreIfRoom();
    MaybeFinish(lock);
  }

  void OnCancel() override {
    std::unique_lock<std::mutex> lock(mu_);
    broken_ = true;
    MaybeFinish(lock);
  }

  void OnDone() override {
    if (idle_watch_) idle_watch_->Remove(idle_);
    delete this;
  }

 private:
  struct Slot {
    v1::InsertResponse response;
    bool ready = false;
  };

  // Nothing read or written for the idle timeout (IdleWatch's thread).
  void OnIdle() {
    std::unique_lock<std::mutex> lock(mu_);
    if (finished_ || broken_) return;
    if (writing_) {
      // The client reads nothing: a status could not reach it either.
      lock.unlock();
      context_->TryCancel();
      return;
    }
    // Items in the committer: the wait is the server's (an fsync).
    if (in_committer_ > 0 || !slots_.empty() || !read_outstanding_) return;
    finished_ = true;
    lock.unlock();
    Finish(ToGrpcStatus(StreamIdleError(idle_watch_->timeout())));
  }

  // Converts request_ into a committer item answered by ItemDone(seq).
  absl::Status Prepare(uint64_t seq, std::optional<InsertCommitter::Item>* out)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    const std::string& id = request_.id();
    if (absl::Status s = index::ValidateId(
            id, absl::StrCat("the id of request ", seq + 1, " of this stream"));
        !s.ok()) {
      return s;
    }
    if (auto it = ids_.find(id); it != ids_.end()) {
      return absl::InvalidArgumentError(absl::StrCat(
          "id ", index::QuoteId(id), " was already sent on this stream (request ",
          it->second + 1, "); send each id once per stream"));
    }
    const std::string what = absl::StrCat("item ", index::QuoteId(id));
    absl::StatusOr<index::DescriptorRecord> record =
        RecordFromInsert(request_, what);
    if (!record.ok()) return record.status();
    if (absl::Status s = index::ValidateDescriptor(record->descriptor, what);
        !s.ok()) {
      return s;
    }
    ids_.emplace(id, seq);
    InsertCommitter::Item item;
    item.record = *std::move(record);
    item.upsert = request_.upsert();
    item.done = [this, seq](absl::Status s) { ItemDone(seq, std::move(s)); };
    *out = std::move(item);
    return absl::OkStatus();
  }

  void ItemDone(uint64_t seq, absl::Status s) {
    std::unique_lock<std::mutex> lock(mu_);
    --in_committer_;
    Slot& slot = slots_[seq - first_seq_];
    if (!s.ok()) {
      SetItemError(s, &slot.response);
      // A refused id may be sent again (e.g. with upsert after
      // ALREADY_EXISTS).
      if (auto it = ids_.find(slot.response.id());
          it != ids_.end() && it->second == seq) {
        ids_.erase(it);
      }
    }
    slot.ready = true;
    Flush();
    ReadMoreIfRoom();
    MaybeFinish(lock);
  }

  // Writes the oldest response if it is ready and no write is in flight.
  void Flush() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    if (broken_ || writing_ || slots_.empty() || !slots_.front().ready) return;
    writing_ = true;
    StartWrite(&slots_.front().response);
  }

  // Backpressure: stop reading while max_in_flight_ items are unanswered.
  void ReadMoreIfRoom() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    if (reads_done_ || broken_ || read_outstanding_) return;
    if (slots_.size() >= max_in_flight_) return;
    read_outstanding_ = true;
    StartRead(&request_);
  }

  // Finish runs without the lock, and nothing touches `this` after it:
  // OnDone may delete it at once.
  void MaybeFinish(std::unique_lock<std::mutex>& lock)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    if (finished_ || in_committer_ > 0 || writing_) return;
    if (!broken_ && !(reads_done_ && slots_.empty())) return;
    finished_ = true;
    const bool cancelled = broken_;
    const bool over_limit = over_limit_;
    lock.unlock();
    Finish(StreamEndStatus(cancelled, over_limit, max_items_));
  }

  grpc::CallbackServerContext* const context_;
  InsertCommitter* const committer_;
  const size_t max_in_flight_;
  const int64_t max_items_;        // 0: no limit
  const CallGate::Ticket ticket_;  // held until OnDone deletes the reactor
  IdleWatch* const idle_watch_;    // null: no idle timeout
  std::shared_ptr<IdleWatch::Entry> idle_;

  v1::InsertRequest request_;  // the read buffer; one read at a time
  std::mutex mu_;
  // Unanswered and unwritten responses, request order; front: seq first_seq_.
  std::deque<Slot> slots_ ABSL_GUARDED_BY(mu_);
  uint64_t first_seq_ ABSL_GUARDED_BY(mu_) = 0;
  uint64_t next_seq_ ABSL_GUARDED_BY(mu_) = 0;
  // Ids sent on this stream and not refused, with their request number.
  absl::flat_hash_map<std::string, uint64_t> ids_ ABSL_GUARDED_BY(mu_);
  int in_committer_ ABSL_GUARDED_BY(mu_) = 0;
  bool read_outstanding_ ABSL_GUARDED_BY(mu_) = true;  // the constructor's
  bool reads_done_ ABSL_GUARDED_BY(mu_) = false;
  bool writing_ ABSL_GUARDED_BY(mu_) = false;
  bool broken_ ABSL_GUARDED_BY(mu_) = false;
  bool finished_ ABSL_GUARDED_BY(mu_) = false;
  bool over_limit_ ABSL_GUARDED_BY(mu_) = false;
};

// One Search call. The request is checked inline; the search runs on a pool
// worker, which then streams the results in rank order, a chunk per message
// and one write in flight, checking cancellation and the deadline before
// the search and before each chunk. Each step hands over to the next (worker,
// then write completions), so no lock is needed.
class SearchReactor final
    : public grpc::ServerWriteReactor<v1::SearchResponse> {
 public:
  SearchReactor(grpc::CallbackServerContext* context, const index::Index* index,
                WorkerPool* pool, const v1::SearchRequest& request, int max_k,
                int per_message, CallGate::Ticket ticket, IdleWatch* idle_watch)
      : context_(context),
        index_(index),
        per_message_(static_cast<size_t>(std::max(per_message, 1))),
        ticket_(std::move(ticket)),
        idle_watch_(idle_watch) {
    if (absl::Status s = Prepare(request, max_k); !s.ok()) {
      Finish(ToGrpcStatus(s));
      return;
    }
    // A client that stops reading would hold its slot for good.
    if (idle_watch_) {
      idle_ = idle_watch_->Add([this] {
        if (writing_.load()) context_->TryCancel();
      });
    }
    if (absl::Status s = pool->Submit([this] { Run(); }); !s.ok()) {
      Finish(ToGrpcStatus(s));
    }
  }

  void OnWriteDone(bool ok) override {
    writing_.store(false);
    if (idle_) idle_->Touch();
    if (!ok) {
      Finish(grpc::Status(grpc::StatusCode::CANCELLED,
                          "the client left before the results were sent"));
      return;
    }
    WriteNext();
  }

  void OnDone() override {
    if (idle_watch_) idle_watch_->Remove(idle_);
    delete this;
  }

 private:
  absl::Status Prepare(const v1::SearchRequest& request, int max_k) {
    absl::StatusOr<index::SearchOptions> options =
        SearchOptionsFromProto(request, max_k);
    if (!options.ok()) return options.status();
    options_ = *options;
    switch (request.query_case()) {
      case v1::SearchRequest::kRecord: {
        absl::StatusOr<index::Descriptor> q =
            IndexDescriptorFromProto(request.record(), "the query");
        if (!q.ok()) return q.status();
        poses_.push_back(*std::move(q));
        return AddPoses(request);
      }
      case v1::SearchRequest::kId:
        if (request.id().empty()) {
          return absl::InvalidArgumentError("the query id is empty");
        }
        if (request.poses_size() > 0) {
          return absl::InvalidArgumentError(
              "poses need a descriptor query; they cannot go with id");
        }
        query_id_ = request.id();
        return absl::OkStatus();
      case v1::SearchRequest::QUERY_NOT_SET:
        if (request.poses_size() > 0) return AddPoses(request);
        break;
    }
    return absl::InvalidArgumentError(
        "the request has no query; set record (a descriptor), poses, or id "
        "(a stored item)");
  }

  // Appends request.poses after any record (pose 0), named as the library
  // names them ("query pose i", counting the record).
  absl::Status AddPoses(const v1::SearchRequest& request) {
    const size_t first = poses_.size();
    for (int i = 0; i < request.poses_size(); ++i) {
      absl::StatusOr<index::Descriptor> p = IndexDescriptorFromProto(
          request.poses(i), absl::StrCat("query pose ", first + i));
      if (!p.ok()) return p.status();
      poses_.push_back(*std::move(p));
    }
    return absl::OkStatus();
  }

  void Run() {
    absl::Status s = CheckCallAlive(context_, "before the search started");
    if (s.ok()) {
      absl::StatusOr<std::vector<index::SearchResult>> r =
          poses_.empty() ? index_->SearchById(query_id_, options_)
                         : index_->Search(poses_, options_);
      if (r.ok()) {
        results_ = *std::move(r);
      } else {
        s = r.status();
      }
    }
    if (!s.ok()) {
      Finish(ToGrpcStatus(s));
      return;
    }
    WriteNext();
  }

  void WriteNext() {
    if (next_ == results_.size()) {
      Finish(grpc::Status::OK);
      return;
    }
    if (absl::Status s = CheckCallAlive(
            context_, absl::StrCat("after ", next_, " of ", results_.size(),
                                   " results were sent"));
        !s.ok()) {
      Finish(ToGrpcStatus(s));
      return;
    }
    chunk_.Clear();
    const size_t end = std::min(results_.size(), next_ + per_message_);
    for (; next_ < end; ++next_) {
      ResultToProto(results_[next_], static_cast<uint32_t>(next_ + 1),
                    chunk_.add_results());
    }
    if (idle_) idle_->Touch();
    writing_.store(true);
    StartWrite(&chunk_);
  }

  grpc::CallbackServerContext* const context_;
  const index::Index* const index_;
  const size_t per_message_;
  const CallGate::Ticket ticket_;  // held until OnDone deletes the reactor
  IdleWatch* const idle_watch_;    // null: no idle timeout
  std::shared_ptr<IdleWatch::Entry> idle_;
  std::atomic<bool> writing_{false};  // a write waits on the client
  index::SearchOptions options_;
  std::vector<index::Descriptor> poses_;  // the query's poses, or query_id_
  std::string query_id_;
  std::vector<index::SearchResult> results_;
  size_t next_ = 0;           // results already written
  v1::SearchResponse chunk_;  // the write in flight
};

}  // namespace

IndexService::IndexService(index::Index* index, IndexServiceOptions options)
    : index_(index),
      options_(std::move(options)),
      committer_(index, options_.max_group),
      // Without a thread_init, Create cannot fail.
      pool_(*WorkerPool::Create(
          {.threads = options_.workers > 0
                          ? options_.workers
                          : static_cast<int>(std::max(
                                1u, std::thread::hardware_concurrency())),
           .queue_depth = options_.queue_depth,
           .queue_name = "index work queue (--queue_depth)"})) {
  if (options_.stream_idle_timeout > absl::ZeroDuration()) {
    idle_watch_ = std::make_unique<IdleWatch>(options_.stream_idle_timeout);
  }
}

IndexService::~IndexService() { Shutdown(); }

void IndexService::Shutdown() {
  committer_.Shutdown();
  pool_->Shutdown();
}

grpc::ServerBidiReactor<v1::InsertRequest, v1::InsertResponse>*
IndexService::Insert(grpc::CallbackServerContext* context) {
  absl::StatusOr<CallGate::Ticket> ticket =
      AdmitCall(options_.gate, *context, CallKind::kStream);
  if (!ticket.ok()) {
    return new RejectedBidiReactor<v1::InsertRequest, v1::InsertResponse>(
        ticket.status());
  }
  return new InsertReactor(context, &committer_, options_.stream_in_flight,
                           options_.max_stream_items, *std::move(ticket),
                           idle_watch_.get());
}

grpc::ServerUnaryReactor* IndexService::Get(
    grpc::CallbackServerContext* context, const v1::GetRequest* request,
    v1::GetResponse* response) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  absl::StatusOr<CallGate::Ticket> ticket = AdmitCall(options_.gate, *context);
  if (!ticket.ok()) {
    reactor->Finish(ToGrpcStatus(ticket.status()));
    return reactor;
  }
  // Reads memory only: no need to leave the reaction thread.
  absl::StatusOr<index::DescriptorRecord> record = index_->Get(request->id());
  absl::Status s = record.status();
  if (s.ok()) s = RecordToGetResponse(*record, response);
  reactor->Finish(ToGrpcStatus(s));
  return reactor;
}

grpc::ServerUnaryReactor* IndexService::Delete(
    grpc::CallbackServerContext* context, const v1::DeleteRequest* request,
    v1::DeleteResponse* response) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  absl::StatusOr<CallGate::Ticket> ticket = AdmitCall(options_.gate, *context);
  if (!ticket.ok()) {
    reactor->Finish(ToGrpcStatus(ticket.status()));
    return reactor;
  }
  if (request->ids().empty()) {
    reactor->Finish(ToGrpcStatus(
        absl::InvalidArgumentError("the request names no ids to delete")));
    return reactor;
  }
  // A delete waits for an fsync: run it on a worker.
  absl::Status queued = pool_->Submit(
      [this, context, reactor, request, response, ticket = *ticket] {
        absl::Status s = CheckCallAlive(context, "before the delete started");
        if (s.ok()) {
          s = index_->Delete(std::vector<std::string>(request->ids().begin(),
                                                      request->ids().end()));
        }
        if (s.ok()) response->set_deleted(request->ids().size());
        reactor->Finish(ToGrpcStatus(s));
      });
  if (!queued.ok()) reactor->Finish(ToGrpcStatus(queued));
  return reactor;
}

grpc::ServerUnaryReactor* IndexService::Stats(
    grpc::CallbackServerContext* context, const v1::StatsRequest* /*request*/,
    v1::StatsResponse* response) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  absl::StatusOr<CallGate::Ticket> ticket = AdmitCall(options_.gate, *context);
  if (!ticket.ok()) {
    reactor->Finish(ToGrpcStatus(ticket.status()));
    return reactor;
  }
  StatsToProto(index_->Stats(), options_.data_dir, options_.max_k, response);
  reactor->Finish(grpc::Status::OK);
  return reactor;
}

grpc::ServerWriteReactor<v1::SearchResponse>* IndexService::Search(
    grpc::CallbackServerContext* context, const v1::SearchRequest* request) {
  absl::StatusOr<CallGate::Ticket> ticket = AdmitCall(options_.gate, *context);
  if (!ticket.ok()) {
    return new RejectedWriteReactor<v1::SearchResponse>(ticket.status());
  }
  return new SearchReactor(context, index_, pool_.get(), *request,
                           options_.max_k, options_.results_per_message,
                           *std::move(ticket), idle_watch_.get());
}

}  // namespace radish
