#include "services/extractor/extractor_service.h"

#include <chrono>
#include <deque>
#include <memory>
#include <mutex>
#include <utility>

#include "absl/base/thread_annotations.h"
#include "absl/strings/str_cat.h"
#include "services/common/rejected_reactor.h"
#include "services/common/status_to_grpc.h"
#include "services/extractor/describe_request.h"

namespace radish {
namespace {

using StreamRequest = v1::DescribeStreamRequest;
using StreamResponse = v1::DescribeStreamResponse;

// Runs `work` on a pool worker and finishes the unary call with its status;
// a full queue finishes it at once with RESOURCE_EXHAUSTED.
grpc::ServerUnaryReactor* RunUnary(
    grpc::CallbackServerContext* context, DescriberPool* pool, CallGate* gate,
    std::function<absl::Status(Describer&)> work) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  absl::StatusOr<CallGate::Ticket> ticket = AdmitCall(gate, *context);
  if (!ticket.ok()) {
    reactor->Finish(ToGrpcStatus(ticket.status()));
    return reactor;
  }
  // The task holds the ticket until it has finished the call.
  absl::Status queued =
      pool->Submit([context, reactor, work = std::move(work),
                    ticket = *std::move(ticket)](Describer& describer) {
        absl::Status s = CheckCallAlive(context);
        if (s.ok()) s = work(describer);
        reactor->Finish(ToGrpcStatus(s));
      });
  if (!queued.ok()) reactor->Finish(ToGrpcStatus(queued));
  return reactor;
}

// One DescribeStream call. Reads requests while fewer than `max_in_flight`
// items are being described, writes one response at a time in completion
// order, and finishes once the client has stopped sending and every item has
// been answered. A failed item becomes an ItemError response. Past
// max_stream_items requests it stops reading and, once the rest are
// answered, finishes with RESOURCE_EXHAUSTED.
class DescribeStreamReactor final
    : public grpc::ServerBidiReactor<StreamRequest, StreamResponse> {
 public:
  DescribeStreamReactor(grpc::CallbackServerContext* context,
                        DescriberPool* pool,
                        const ExtractorServiceOptions& options,
                        int max_in_flight, CallGate::Ticket ticket,
                        IdleWatch* idle_watch)
      : context_(context),
        pool_(pool),
        options_(options),
        max_in_flight_(max_in_flight),
        ticket_(std::move(ticket)),
        idle_watch_(idle_watch) {
    if (idle_watch_) idle_ = idle_watch_->Add([this] { OnIdle(); });
    StartRead(&request_);
  }

  void OnReadDone(bool ok) override {
    if (idle_) idle_->Touch();
    std::unique_lock<std::mutex> lock(mu_);
    read_outstanding_ = false;
    if (!ok || finished_) {  // finished_: ended as idle while this arrived
      reads_done_ = true;
      MaybeFinish(lock);
      return;
    }
    if (options_.max_stream_items > 0 &&
        ++items_read_ > options_.max_stream_items) {
      over_limit_ = true;  // drop this one and read no more
      reads_done_ = true;
      MaybeFinish(lock);
      return;
    }
    auto request = std::make_shared<StreamRequest>(std::move(request_));
    ++in_flight_;
    absl::Status queued = pool_->Submit(
        [this, request](Describer& describer) {
          StreamResponse response = Work(describer, *request);
          ItemDone(std::move(response));
        },
        /*bypass_limit=*/true);  // bounded by max_in_flight_ instead
    if (!queued.ok()) {
      StreamResponse response;
      response.set_tag(request->tag());
      SetError(queued, &response);
      --in_flight_;
      Enqueue(std::move(response));
    }
    ReadMoreIfRoom();
  }

  void OnWriteDone(bool ok) override {
    if (idle_) idle_->Touch();
    std::unique_lock<std::mutex> lock(mu_);
    pending_.pop_front();
    if (!ok) {
      broken_ = true;  // the client is gone; drop what is left
      pending_.clear();
    }
    if (!pending_.empty()) {
      StartWrite(&pending_.front());
    } else {
      writing_ = false;
    }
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
    // Items being described: the wait is the server's, not the client's.
    if (in_flight_ > 0 || !read_outstanding_) return;
    finished_ = true;
    lock.unlock();
    Finish(ToGrpcStatus(StreamIdleError(idle_watch_->timeout())));
  }

  StreamResponse Work(Describer& describer, const StreamRequest& request) {
    const auto start = std::chrono::steady_clock::now();
    StreamResponse response;
    response.set_tag(request.tag());
    absl::Status s = CheckCallAlive(context_);
    if (s.ok()) {
      s = DescribeInto(describer, request.mesh(), request.params(),
                       request.poses(), request.descriptor_kind(),
                       options_.defaults, options_.mesh_limits,
                       response.mutable_record(), response.mutable_poses(),
                       options_.metrics);
    }
    if (!s.ok()) SetError(s, &response);
    response.set_elapsed_ms(std::chrono::duration<double, std::milli>(
                                std::chrono::steady_clock::now() - start)
                                .count());
    return response;
  }

  static void SetError(const absl::Status& s, StreamResponse* response) {
    response->clear_record();
    response->clear_poses();
    response->mutable_error()->set_code(static_cast<int>(s.code()));
    response->mutable_error()->set_message(std::string(s.message()));
  }

  void ItemDone(StreamResponse response) {
    std::unique_lock<std::mutex> lock(mu_);
    --in_flight_;
    Enqueue(std::move(response));
    ReadMoreIfRoom();
    MaybeFinish(lock);
  }

  void Enqueue(StreamResponse response) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    if (broken_) return;
    pending_.push_back(std::move(response));
    if (!writing_) {
      writing_ = true;
      StartWrite(&pending_.front());
    }
  }

  // Starts the next read unless one is outstanding or the stream already has
  // max_in_flight_ items being described, or as many answers the client has
  // not read yet (backpressure on the client: one that sends and never reads
  // would otherwise have every answer held in memory).
  void ReadMoreIfRoom() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    if (reads_done_ || broken_ || read_outstanding_) return;
    if (in_flight_ >= max_in_flight_) return;
    if (static_cast<int>(pending_.size()) >= max_in_flight_) return;
    read_outstanding_ = true;
    StartRead(&request_);
  }

  // Finishes once nothing is left to do. Finish is called without the lock
  // held, and nothing touches `this` after it: OnDone may run at once.
  void MaybeFinish(std::unique_lock<std::mutex>& lock)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    if (finished_ || in_flight_ > 0 || writing_) return;
    if (!reads_done_ && !broken_) return;
    finished_ = true;
    const bool cancelled = broken_;
    const bool over_limit = over_limit_;
    lock.unlock();
    Finish(StreamEndStatus(cancelled, over_limit, options_.max_stream_items));
  }

  grpc::CallbackServerContext* const context_;
  DescriberPool* const pool_;
  const ExtractorServiceOptions& options_;
  const int max_in_flight_;
  const CallGate::Ticket ticket_;  // held until OnDone deletes the reactor
  IdleWatch* const idle_watch_;    // null: no idle timeout
  std::shared_ptr<IdleWatch::Entry> idle_;

  StreamRequest request_;  // the read buffer; one read outstanding at most
  std::mutex mu_;
  std::deque<StreamResponse> pending_ ABSL_GUARDED_BY(mu_);  // front: writing
  int in_flight_ ABSL_GUARDED_BY(mu_) = 0;
  bool read_outstanding_ ABSL_GUARDED_BY(mu_) = true;  // the constructor's
  bool reads_done_ ABSL_GUARDED_BY(mu_) = false;
  bool writing_ ABSL_GUARDED_BY(mu_) = false;
  bool broken_ ABSL_GUARDED_BY(mu_) = false;
  bool finished_ ABSL_GUARDED_BY(mu_) = false;
  int64_t items_read_ ABSL_GUARDED_BY(mu_) = 0;
  bool over_limit_ ABSL_GUARDED_BY(mu_) = false;
};

}  // namespace

ExtractorService::ExtractorService(DescriberPool* pool,
                                   ExtractorServiceOptions options)
    : pool_(pool), options_(std::move(options)) {
  if (options_.stream_in_flight <= 0) {
    options_.stream_in_flight = 2 * pool_->workers();
  }
  if (options_.stream_idle_timeout > absl::ZeroDuration()) {
    idle_watch_ = std::make_unique<IdleWatch>(options_.stream_idle_timeout);
  }
}

grpc::ServerUnaryReactor* ExtractorService::Describe(
    grpc::CallbackServerContext* context, const v1::DescribeRequest* request,
    v1::DescribeResponse* response) {
  return RunUnary(
      context, pool_, options_.gate, [this, request, response](Describer& d) {
        return DescribeInto(d, request->mesh(), request->params(),
                            request->poses(), request->descriptor_kind(),
                            options_.defaults, options_.mesh_limits,
                            response->mutable_record(),
                            response->mutable_poses(), options_.metrics);
      });
}

grpc::ServerBidiReactor<v1::DescribeStreamRequest, v1::DescribeStreamResponse>*
ExtractorService::DescribeStream(grpc::CallbackServerContext* context) {
  absl::StatusOr<CallGate::Ticket> ticket =
      AdmitCall(options_.gate, *context, CallKind::kStream);
  if (!ticket.ok()) {
    return new RejectedBidiReactor<v1::DescribeStreamRequest,
                                   v1::DescribeStreamResponse>(ticket.status());
  }
  return new DescribeStreamReactor(context, pool_, options_,
                                   options_.stream_in_flight,
                                   *std::move(ticket), idle_watch_.get());
}

grpc::ServerUnaryReactor* ExtractorService::RenderViews(
    grpc::CallbackServerContext* context, const v1::RenderViewsRequest* request,
    v1::RenderViewsResponse* response) {
  return RunUnary(
      context, pool_, options_.gate, [this, request, response](Describer& d) {
        return RenderInto(d, *request, options_.defaults, options_.mesh_limits,
                          response, options_.metrics);
      });
}

}  // namespace radish
