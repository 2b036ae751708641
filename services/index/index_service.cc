#include "services/index/index_service.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <memory>
#include <optional>
#include <thread>
#include <utility>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/container/flat_hash_map.h"
#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "index/error_reason.h"
#include "services/common/rejected_reactor.h"
#include "services/common/status_to_grpc.h"
#include "services/index/convert.h"
#include "services/index/import_reactor.h"
#include "services/index/search_query.h"
#include "spdlog/spdlog.h"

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

using InsertStreamReactor =
    BoundedStreamReactor<v1::InsertRequest, v1::InsertResponse>;
using SearchStreamReactor =
    BoundedStreamReactor<v1::SearchStreamRequest, v1::SearchStreamResponse>;

// What one Insert stream checks of its items alone (id, vector lengths,
// finiteness, an id repeated on this stream) before it hands them to the
// committer, whose verdict answers each once it is durable or refused.
class InsertItems {
 public:
  explicit InsertItems(InsertCommitter* committer) : committer_(committer) {}

  // The stream's request number `seq` (from 0); answers through `reply`,
  // now (refused) or once the committer has decided.
  void Take(uint64_t seq, v1::InsertRequest request,
            InsertStreamReactor::Reply reply) ABSL_LOCKS_EXCLUDED(mu_) {
    v1::InsertResponse response;
    response.set_id(request.id());
    absl::StatusOr<InsertCommitter::Item> item = Prepare(seq, request);
    if (!item.ok()) {
      ToItemError(item.status(), response.mutable_error());
      reply(std::move(response));
      return;
    }
    // `this` outlives the callback: the stream that owns it lives until
    // every item is answered.
    item->done = [this, seq, response = std::move(response),
                  reply = std::move(reply)](absl::Status s) mutable {
      if (!s.ok()) {
        ToItemError(s, response.mutable_error());
        Forget(response.id(), seq);
      }
      reply(std::move(response));
    };
    // After Shutdown, `done` runs inside Submit.
    committer_->Submit(*std::move(item));
  }

 private:
  absl::StatusOr<InsertCommitter::Item> Prepare(
      uint64_t seq, const v1::InsertRequest& request) ABSL_LOCKS_EXCLUDED(mu_) {
    const std::string& id = request.id();
    if (absl::Status s = index::ValidateId(
            id, absl::StrCat("the id of request ", seq + 1, " of this stream"));
        !s.ok()) {
      return s;
    }
    if (absl::Status s = CheckNotSent(id); !s.ok()) return s;
    const std::string what = absl::StrCat("item ", index::QuoteId(id));
    absl::StatusOr<index::DescriptorRecord> record =
        RecordFromInsert(request, what);
    if (!record.ok()) return record.status();
    if (absl::Status s = index::ValidateDescriptor(record->descriptor, what);
        !s.ok()) {
      return s;
    }
    {
      // Take is never called twice at once, so the id is still new here.
      absl::MutexLock lock(&mu_);
      ids_.emplace(id, seq);
    }
    InsertCommitter::Item item;
    item.record = *std::move(record);
    item.upsert = request.upsert();
    return item;
  }

  absl::Status CheckNotSent(const std::string& id) ABSL_LOCKS_EXCLUDED(mu_) {
    absl::MutexLock lock(&mu_);
    if (auto it = ids_.find(id); it != ids_.end()) {
      return index::WithErrorReason(
          index::ErrorReason::kDuplicateId,
          absl::InvalidArgumentError(
              absl::StrCat("id ", index::QuoteId(id),
                           " was already sent on this stream (request ",
                           it->second + 1, "); send each id once per stream")));
    }
    return absl::OkStatus();
  }

  // A refused id may be sent again (e.g. with upsert after ALREADY_EXISTS).
  void Forget(const std::string& id, uint64_t seq) ABSL_LOCKS_EXCLUDED(mu_) {
    absl::MutexLock lock(&mu_);
    if (auto it = ids_.find(id); it != ids_.end() && it->second == seq) {
      ids_.erase(it);
    }
  }

  InsertCommitter* const committer_;
  absl::Mutex mu_;
  // Ids sent on this stream and not refused, with their request number.
  absl::flat_hash_map<std::string, uint64_t> ids_ ABSL_GUARDED_BY(mu_);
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
                WorkerPool* pool, const TagIndex* tags,
                const v1::SearchRequest& request, int max_k, int per_message,
                CallGate::Ticket ticket, IdleWatch* idle_watch)
      : context_(context),
        index_(index),
        per_message_(static_cast<size_t>(std::max(per_message, 1))),
        ticket_(std::move(ticket)),
        idle_watch_(idle_watch) {
    absl::StatusOr<SearchQuery> query =
        SearchQuery::From(request, max_k, *index_, *tags);
    if (!query.ok()) {
      Finish(ToGrpcStatus(query.status()));
      return;
    }
    query_ = *std::move(query);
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
  void Run() {
    absl::Status s = CheckCallAlive(context_, "before the search started");
    if (s.ok()) {
      absl::StatusOr<std::vector<index::SearchResult>> r = query_->Run(*index_);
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

  // The first message carries the ranking, and goes even with no results.
  void WriteNext() {
    if (next_ == results_.size() && ranking_sent_) {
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
    if (!ranking_sent_) {
      RankingToProto(query_->options(), chunk_.mutable_ranking());
      ranking_sent_ = true;
    }
    const size_t end = std::min(results_.size(), next_ + per_message_);
    for (; next_ < end; ++next_) {
      query_->FillResult(*index_, results_[next_],
                         static_cast<uint32_t>(next_ + 1),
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
  std::optional<SearchQuery> query_;  // set unless the request was refused
  std::vector<index::SearchResult> results_;
  size_t next_ = 0;  // results already written
  bool ranking_sent_ = false;
  v1::SearchResponse chunk_;  // the write in flight
};

}  // namespace

IndexService::IndexService(index::Index* index, IndexServiceOptions options)
    : index_(index),
      options_(std::move(options)),
      tags_(options_.tags != nullptr ? options_.tags
                                     : std::make_shared<TagIndex>()),
      committer_(index, options_.max_group,
                 [this](const index::DescriptorRecord& record) {
                   // Decodes what RecordFromInsert encoded.
                   tags_->Put(record).IgnoreError();
                 }),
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
  // Stored extras that do not decode are refused by Get too; a filter then
  // misses that item rather than the service failing to start.
  if (options_.tags == nullptr) {
    if (absl::Status s = tags_->Load(*index_); !s.ok()) {
      spdlog::warn("the filters' tag index is incomplete: {}",
                   std::string(s.message()));
    }
  }
  insert_options_ = {.max_in_flight = options_.stream_in_flight,
                     .max_items = options_.max_stream_items,
                     .order = StreamOrder::kRequest,
                     .idle_watch = idle_watch_.get()};
  // Enough queries in flight to keep every worker busy, few enough that one
  // stream does not fill the work queue for everyone else.
  search_stream_options_ = {.max_in_flight = 2 * pool_->threads(),
                            .max_items = options_.max_stream_items,
                            .order = StreamOrder::kRequest,
                            .idle_watch = idle_watch_.get()};
}

IndexService::~IndexService() { Shutdown(); }

void IndexService::Shutdown() {
  committer_.Shutdown();
  pool_->Shutdown();
}

grpc::ServerBidiReactor<v1::InsertRequest, v1::InsertResponse>*
IndexService::Insert(grpc::CallbackServerContext* context) {
  // Acknowledgements go out in request order, each once its item is
  // durable or refused.
  return InsertStreamReactor::Start(
      context, options_.gate, insert_options_,
      [items = std::make_shared<InsertItems>(&committer_)](
          uint64_t seq, v1::InsertRequest request,
          InsertStreamReactor::Reply reply) {
        items->Take(seq, std::move(request), std::move(reply));
        return absl::OkStatus();
      });
}

grpc::ServerReadReactor<v1::ImportRequest>* IndexService::Import(
    grpc::CallbackServerContext* context, v1::ImportResponse* response) {
  return new ImportReactor(context, index_, pool_.get(), tags_.get(), response,
                           {.batch_items = options_.import_batch},
                           AdmitCall(options_.gate, *context));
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

namespace {

// The page's items, as Get answers them, until `limit` or about
// kListPageBytes; next_after set unless the scroll is at its end.
absl::Status ListPage(const index::Index& index, const v1::ListRequest& request,
                      v1::ListResponse* response) {
  // Well below the default 4 MiB message limit of both sides.
  constexpr size_t kListPageBytes = 2 << 20;
  constexpr uint32_t kMaxLimit = 10000;
  const uint32_t limit = request.limit() == 0 ? 1000 : request.limit();
  if (limit > kMaxLimit) {
    return absl::InvalidArgumentError(absl::StrCat(
        "limit = ", limit, " is out of range; a page holds 1..", kMaxLimit));
  }
  absl::StatusOr<std::vector<index::DescriptorRecord>> page =
      index.List(request.after(), limit);
  if (!page.ok()) return page.status();
  size_t bytes = 0;
  for (const index::DescriptorRecord& record : *page) {
    v1::GetResponse* item = response->add_items();
    if (absl::Status s = RecordToGetResponse(record, item); !s.ok()) return s;
    if (!request.with_descriptors()) {
      item->mutable_record()->clear_global();
      item->mutable_record()->clear_local();
    }
    bytes += item->ByteSizeLong();
    if (bytes >= kListPageBytes) break;
  }
  const bool more = response->items_size() < static_cast<int>(page->size()) ||
                    page->size() == limit;
  if (more && response->items_size() > 0) {
    response->set_next_after(response->items(response->items_size() - 1).id());
  }
  return absl::OkStatus();
}

}  // namespace

grpc::ServerUnaryReactor* IndexService::List(
    grpc::CallbackServerContext* context, const v1::ListRequest* request,
    v1::ListResponse* response) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  absl::StatusOr<CallGate::Ticket> ticket = AdmitCall(options_.gate, *context);
  if (!ticket.ok()) {
    reactor->Finish(ToGrpcStatus(ticket.status()));
    return reactor;
  }
  // A page reads its records from the data files: run it on a worker.
  absl::Status queued = pool_->Submit(
      [this, context, reactor, request, response, ticket = *ticket] {
        absl::Status s = CheckCallAlive(context, "before the page was read");
        if (s.ok()) s = ListPage(*index_, *request, response);
        reactor->Finish(ToGrpcStatus(s));
      });
  if (!queued.ok()) reactor->Finish(ToGrpcStatus(queued));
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
        if (s.ok()) {
          for (const std::string& id : request->ids()) tags_->Remove(id);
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
  return new SearchReactor(context, index_, pool_.get(), tags_.get(), *request,
                           options_.max_k, options_.results_per_message,
                           *std::move(ticket), idle_watch_.get());
}

grpc::ServerBidiReactor<v1::SearchStreamRequest, v1::SearchStreamResponse>*
IndexService::SearchStream(grpc::CallbackServerContext* context) {
  return SearchStreamReactor::Start(
      context, options_.gate, search_stream_options_,
      [this](uint64_t /*item*/, v1::SearchStreamRequest request,
             SearchStreamReactor::Reply reply) {
        v1::SearchStreamResponse response;
        response.set_tag(request.tag());
        absl::StatusOr<SearchQuery> query =
            SearchQuery::From(request.query(), options_.max_k, *index_, *tags_);
        if (!query.ok()) {
          ToItemError(query.status(), response.mutable_error());
          reply(std::move(response));
          return absl::OkStatus();
        }
        auto run = [this, query = *std::move(query), response,
                    reply]() mutable {
          absl::StatusOr<std::vector<index::SearchResult>> results =
              query.Run(*index_);
          if (!results.ok()) {
            ToItemError(results.status(), response.mutable_error());
          } else {
            RankingToProto(query.options(), response.mutable_ranking());
            for (size_t i = 0; i < results->size(); ++i) {
              query.FillResult(*index_, (*results)[i],
                               static_cast<uint32_t>(i + 1),
                               response.add_results());
            }
          }
          reply(std::move(response));
        };
        if (absl::Status queued = pool_->Submit(run); !queued.ok()) {
          ToItemError(queued, response.mutable_error());
          reply(std::move(response));
        }
        return absl::OkStatus();
      });
}

}  // namespace radish
