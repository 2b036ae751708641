// BoundedStreamReactor: the server side of a bidirectional stream that
// answers each request with one response (Insert, DescribeStream), written
// once for every service that has one.
//
// It reads one request at a time and hands it to the service's `process`
// callback, which must not block (it queues the work on a pool or a
// committer) and answers later, from any thread, through `reply`. Responses
// go out one write at a time, in request or completion order. The stream
// stops reading while max_in_flight items are unanswered or as many answers
// are unwritten: gRPC flow control then pushes back on a client that sends
// faster than the server works, or than it reads itself. It finishes once
// the client has stopped sending and every item is answered and written.
//
// A stream that waits on its client for the idle timeout ends with
// DEADLINE_EXCEEDED (StreamIdleError); one whose client reads nothing for
// that long is cancelled; one whose items are being worked on is left alone
// (the wait is the server's).
#ifndef RADISH_SERVICES_COMMON_BOUNDED_STREAM_REACTOR_H_
#define RADISH_SERVICES_COMMON_BOUNDED_STREAM_REACTOR_H_

#include <grpcpp/support/server_callback.h>

#include <algorithm>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <utility>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/synchronization/mutex.h"
#include "services/common/call_gate.h"
#include "services/common/idle_watch.h"
#include "services/common/rejected_reactor.h"
#include "services/common/status_to_grpc.h"

namespace radish {

// The order a stream's responses go out in.
enum class StreamOrder {
  kRequest,     // as the requests came (Insert's acknowledgements)
  kCompletion,  // as the items finish (DescribeStream: responses carry tags)
};

struct BoundedStreamOptions {
  // Unanswered items, and answers not yet written, each at most this many
  // before the stream stops reading; at least 1.
  int max_in_flight = 1;
  // Requests one stream may send (--max_stream_items); past it the stream
  // reads no more and, once the earlier ones are answered, ends with
  // RESOURCE_EXHAUSTED. 0: no limit.
  int64_t max_items = 0;
  StreamOrder order = StreamOrder::kRequest;
  // --stream_idle_timeout's watch; null: never idle. Must outlive the call.
  IdleWatch* idle_watch = nullptr;
};

template <typename Request, typename Response>
class BoundedStreamReactor final
    : public grpc::ServerBidiReactor<Request, Response> {
 public:
  // Answers one item. Call it exactly once per item process accepted, from
  // any thread; the stream lives until every item is answered.
  using Reply = std::function<void(Response)>;
  // Takes the stream's item number `item` (from 0) on a reaction thread,
  // never two at once. OK: `reply` will be called, now or later. An error:
  // `reply` is not called, the stream reads no more and, once the earlier
  // items are answered, ends with that status.
  using Process =
      std::function<absl::Status(uint64_t item, Request request, Reply reply)>;

  // Admits the call as a stream through `gate` (null: open) and starts the
  // reactor, or ends the call at once with the gate's refusal.
  static grpc::ServerBidiReactor<Request, Response>* Start(
      grpc::CallbackServerContext* context, CallGate* gate,
      const BoundedStreamOptions& options, Process process) {
    absl::StatusOr<CallGate::Ticket> ticket =
        AdmitCall(gate, *context, CallKind::kStream);
    if (!ticket.ok()) {
      return new RejectedBidiReactor<Request, Response>(ticket.status());
    }
    return new BoundedStreamReactor(context, options, std::move(process),
                                    *std::move(ticket));
  }

  void OnReadDone(bool ok) override {
    Touch();
    std::optional<Taken> taken;
    std::optional<grpc::Status> end;
    {
      absl::MutexLock lock(&mu_);
      taken = Take(ok);
      if (!taken) end = EndIfDone();
    }
    if (!taken) return FinishWith(std::move(end));
    // Without the lock: `reply` may run inline and take it.
    const uint64_t slot = taken->slot;
    absl::Status s = process_(
        taken->item, std::move(request_),
        [this, slot](Response response) { Answer(slot, std::move(response)); });
    {
      absl::MutexLock lock(&mu_);
      taking_ = false;
      if (!s.ok()) {
        --in_flight_;
        // Its slot is the last (one read at a time); a break cleared them.
        if (order_ == StreamOrder::kRequest && !broken_) slots_.pop_back();
        if (end_status_.ok()) end_status_ = s;
        reads_done_ = true;
      }
      ReadMoreIfRoom();
      end = EndIfDone();
    }
    FinishWith(std::move(end));
  }

  void OnWriteDone(bool ok) override {
    Touch();
    std::optional<grpc::Status> end;
    {
      absl::MutexLock lock(&mu_);
      slots_.pop_front();
      ++first_slot_;
      writing_ = false;
      if (!ok) {
        broken_ = true;  // the client is gone; drop what is left
        slots_.clear();
      }
      WriteNextIfReady();
      ReadMoreIfRoom();
      end = EndIfDone();
    }
    FinishWith(std::move(end));
  }

  void OnCancel() override {
    std::optional<grpc::Status> end;
    {
      absl::MutexLock lock(&mu_);
      broken_ = true;
      end = EndIfDone();
    }
    FinishWith(std::move(end));
  }

  void OnDone() override {
    if (idle_watch_) idle_watch_->Remove(idle_);
    delete this;
  }

 private:
  struct Slot {
    Response response;
    bool ready = false;
  };

  BoundedStreamReactor(grpc::CallbackServerContext* context,
                       const BoundedStreamOptions& options, Process process,
                       CallGate::Ticket ticket)
      : context_(context),
        max_in_flight_(static_cast<size_t>(std::max(options.max_in_flight, 1))),
        max_items_(options.max_items),
        order_(options.order),
        idle_watch_(options.idle_watch),
        process_(std::move(process)),
        ticket_(std::move(ticket)) {
    if (idle_watch_) idle_ = idle_watch_->Add([this] { OnIdle(); });
    this->StartRead(&request_);
  }

  // A request handed to process_: its item number and, in request order,
  // its slot.
  struct Taken {
    uint64_t item = 0;
    uint64_t slot = 0;
  };

  void Touch() {
    if (idle_) idle_->Touch();
  }

  // The request just read, counted and given a slot, or nothing when the
  // stream reads no more.
  std::optional<Taken> Take(bool ok) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    read_outstanding_ = false;
    // finished_: ended as idle while this arrived.
    if (!ok || finished_ || broken_) {
      reads_done_ = true;
      return std::nullopt;
    }
    if (max_items_ > 0 && taken_ >= static_cast<uint64_t>(max_items_)) {
      over_limit_ = true;  // drop this one and read no more
      reads_done_ = true;
      return std::nullopt;
    }
    Taken t{.item = taken_++, .slot = 0};
    ++in_flight_;
    taking_ = true;  // holds the next read and the end until process_ returns
    if (order_ == StreamOrder::kRequest) {
      t.slot = first_slot_ + slots_.size();
      slots_.emplace_back();
    }
    return t;
  }

  // Nothing read or written for the idle timeout (IdleWatch's thread).
  void OnIdle() ABSL_LOCKS_EXCLUDED(mu_) {
    bool cancel = false;
    std::optional<grpc::Status> end;
    {
      absl::MutexLock lock(&mu_);
      if (finished_ || broken_) return;
      if (writing_) {
        // The client reads nothing: a status could not reach it either.
        cancel = true;
      } else if (!taking_ && in_flight_ == 0 && slots_.empty() &&
                 read_outstanding_) {
        // Only the client keeps this stream waiting (items in work: the
        // wait is the server's).
        finished_ = true;
        end = ToGrpcStatus(StreamIdleError(idle_watch_->timeout()));
      }
    }
    if (cancel) context_->TryCancel();
    FinishWith(std::move(end));
  }

  void Answer(uint64_t slot, Response response) ABSL_LOCKS_EXCLUDED(mu_) {
    std::optional<grpc::Status> end;
    {
      absl::MutexLock lock(&mu_);
      --in_flight_;
      if (!broken_) {
        if (order_ == StreamOrder::kRequest) {
          Slot& s = slots_[slot - first_slot_];
          s.response = std::move(response);
          s.ready = true;
        } else {
          slots_.push_back({std::move(response), true});
        }
        WriteNextIfReady();
      }
      ReadMoreIfRoom();
      end = EndIfDone();
    }
    FinishWith(std::move(end));
  }

  // Finish runs without the lock, and nothing touches `this` after it:
  // OnDone may delete it at once.
  void FinishWith(std::optional<grpc::Status> end) ABSL_LOCKS_EXCLUDED(mu_) {
    if (end) this->Finish(*std::move(end));
  }

  // Writes the oldest response if it is ready and no write is in flight.
  void WriteNextIfReady() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    if (broken_ || writing_ || slots_.empty() || !slots_.front().ready) return;
    writing_ = true;
    this->StartWrite(&slots_.front().response);
  }

  // Starts the next read unless one is outstanding or being processed, or
  // the stream is at its bound.
  void ReadMoreIfRoom() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    if (reads_done_ || broken_ || read_outstanding_ || taking_) return;
    if (in_flight_ >= max_in_flight_ || slots_.size() >= max_in_flight_) {
      return;
    }
    read_outstanding_ = true;
    this->StartRead(&request_);
  }

  // The status to finish with once nothing is left to do (and marks the
  // stream finished), else nothing.
  std::optional<grpc::Status> EndIfDone() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    if (finished_ || taking_ || in_flight_ > 0 || writing_) return std::nullopt;
    if (!broken_ && !(reads_done_ && slots_.empty())) return std::nullopt;
    finished_ = true;
    if (broken_) return StreamEndStatus(true, false, max_items_);
    if (!end_status_.ok()) return ToGrpcStatus(end_status_);
    return StreamEndStatus(false, over_limit_, max_items_);
  }

  grpc::CallbackServerContext* const context_;
  const size_t max_in_flight_;
  const int64_t max_items_;  // 0: no limit
  const StreamOrder order_;
  IdleWatch* const idle_watch_;  // null: no idle timeout
  const Process process_;
  const CallGate::Ticket ticket_;  // held until OnDone deletes the reactor
  std::shared_ptr<IdleWatch::Entry> idle_;

  Request request_;  // the read buffer; one read outstanding at most
  absl::Mutex mu_;
  // Answers not yet written, front first; in request order each item has
  // its slot from the start, number first_slot_ + its index.
  std::deque<Slot> slots_ ABSL_GUARDED_BY(mu_);
  uint64_t first_slot_ ABSL_GUARDED_BY(mu_) = 0;
  uint64_t taken_ ABSL_GUARDED_BY(mu_) = 0;    // items given to process_
  size_t in_flight_ ABSL_GUARDED_BY(mu_) = 0;  // ... and not answered
  bool taking_ ABSL_GUARDED_BY(mu_) = false;   // process_ runs
  bool read_outstanding_ ABSL_GUARDED_BY(mu_) = true;  // the constructor's
  bool reads_done_ ABSL_GUARDED_BY(mu_) = false;
  bool writing_ ABSL_GUARDED_BY(mu_) = false;
  bool broken_ ABSL_GUARDED_BY(mu_) = false;  // cancelled, or a write failed
  bool finished_ ABSL_GUARDED_BY(mu_) = false;
  bool over_limit_ ABSL_GUARDED_BY(mu_) = false;
  absl::Status end_status_ ABSL_GUARDED_BY(mu_);  // process_'s first error
};

}  // namespace radish

#endif  // RADISH_SERVICES_COMMON_BOUNDED_STREAM_REACTOR_H_
