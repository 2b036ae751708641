// BoundedStreamReactor through the real gRPC path, in process, over the
// Index service's Insert types: a test `process` holds each item's reply
// until the test answers it, so ordering, the in-flight bound, cancellation,
// the idle timeout and a failing item can each be driven step by step.
#include "services/common/bounded_stream_reactor.h"

#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "radish/v1/index.grpc.pb.h"
#include "services/common/call_gate.h"
#include "services/common/idle_watch.h"
#include "tests/testing/loopback_server.h"

namespace radish {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using Reactor = BoundedStreamReactor<v1::InsertRequest, v1::InsertResponse>;

// Long enough for anything that should happen; only a failure waits it out.
constexpr absl::Duration kPatience = absl::Seconds(20);

// The test's `process`: an id starting "now:" is answered at once, "bad"
// fails the stream, any other is held until Answer().
class HeldItems {
 public:
  absl::Status Take(grpc::CallbackServerContext* context, uint64_t item,
                    v1::InsertRequest request, Reactor::Reply reply)
      ABSL_LOCKS_EXCLUDED(mu_) {
    {
      absl::MutexLock lock(&mu_);
      EXPECT_EQ(item, numbered_++) << "items are numbered in order from 0";
    }
    if (request.id() == "bad") {
      return absl::InvalidArgumentError("item 'bad' is refused");
    }
    v1::InsertResponse response;
    response.set_id(request.id());
    if (absl::StartsWith(request.id(), "now:")) {
      reply(std::move(response));  // inline, as a refused item is
      return absl::OkStatus();
    }
    absl::MutexLock lock(&mu_);
    ++taken_;
    context_ = context;
    held_.push_back({std::move(response), std::move(reply)});
    max_held_ = std::max(max_held_, held_.size());
    return absl::OkStatus();
  }

  // Waits until `n` held items have been taken in all.
  bool AwaitTaken(size_t n) ABSL_LOCKS_EXCLUDED(mu_) {
    auto enough = [this, n]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
      return taken_ >= n;
    };
    absl::MutexLock lock(&mu_);
    return mu_.AwaitWithTimeout(absl::Condition(&enough), kPatience);
  }

  // Answers the held item at `i` (0: the oldest still held).
  void Answer(size_t i) ABSL_LOCKS_EXCLUDED(mu_) {
    Held h;
    {
      absl::MutexLock lock(&mu_);
      ASSERT_LT(i, held_.size());
      h = std::move(held_[i]);
      held_.erase(held_.begin() + static_cast<std::ptrdiff_t>(i));
    }
    h.reply(std::move(h.response));
  }

  // So that a failed test's streams can end (and the server shut down).
  void AnswerAll() ABSL_LOCKS_EXCLUDED(mu_) {
    while (held() > 0) Answer(0);
  }

  size_t taken() const ABSL_LOCKS_EXCLUDED(mu_) {
    absl::MutexLock lock(&mu_);
    return taken_;
  }
  size_t held() const ABSL_LOCKS_EXCLUDED(mu_) {
    absl::MutexLock lock(&mu_);
    return held_.size();
  }
  size_t max_held() const ABSL_LOCKS_EXCLUDED(mu_) {
    absl::MutexLock lock(&mu_);
    return max_held_;
  }
  // The call of the last held item; valid while an item is held.
  grpc::CallbackServerContext* context() const ABSL_LOCKS_EXCLUDED(mu_) {
    absl::MutexLock lock(&mu_);
    return context_;
  }

 private:
  struct Held {
    v1::InsertResponse response;
    Reactor::Reply reply;
  };
  mutable absl::Mutex mu_;
  std::vector<Held> held_ ABSL_GUARDED_BY(mu_);
  uint64_t numbered_ ABSL_GUARDED_BY(mu_) = 0;  // every item taken
  size_t taken_ ABSL_GUARDED_BY(mu_) = 0;       // ... and held
  size_t max_held_ ABSL_GUARDED_BY(mu_) = 0;
  grpc::CallbackServerContext* context_ ABSL_GUARDED_BY(mu_) = nullptr;
};

class StreamService final : public v1::Index::CallbackService {
 public:
  StreamService(HeldItems* items, CallGate* gate, BoundedStreamOptions options)
      : items_(items), gate_(gate), options_(options) {}

  grpc::ServerBidiReactor<v1::InsertRequest, v1::InsertResponse>* Insert(
      grpc::CallbackServerContext* context) override {
    return Reactor::Start(
        context, gate_, options_,
        [items = items_, context](uint64_t item, v1::InsertRequest request,
                                  Reactor::Reply reply) {
          return items->Take(context, item, std::move(request),
                             std::move(reply));
        });
  }

 private:
  HeldItems* const items_;
  CallGate* const gate_;
  const BoundedStreamOptions options_;
};

class BoundedStreamReactorTest : public ::testing::Test {
 protected:
  // Serves a StreamService behind `gate` on a loopback port.
  void Serve(CallGate* gate, BoundedStreamOptions options) {
    service_ = std::make_unique<StreamService>(&items_, gate, options);
    std::string address;
    server_ = testing::ServeOnLoopback(service_.get(), &address);
    ASSERT_NE(server_, nullptr);
    stub_ = v1::Index::NewStub(
        grpc::CreateChannel(address, grpc::InsecureChannelCredentials()));
  }

  // Serves behind the open gate_ and opens stream_.
  void Start(BoundedStreamOptions options) {
    Serve(&gate_, options);
    ctx_.set_deadline(std::chrono::system_clock::now() +
                      absl::ToChronoSeconds(kPatience));
    stream_ = stub_->Insert(&ctx_);
  }

  void TearDown() override {
    items_.AnswerAll();
    if (server_) server_->Shutdown(std::chrono::system_clock::now());
  }

  void Send(const std::vector<std::string>& ids) {
    for (const std::string& id : ids) {
      v1::InsertRequest request;
      request.set_id(id);
      ASSERT_TRUE(stream_->Write(request)) << id;
    }
  }

  // Reads `n` responses; their ids.
  std::vector<std::string> Receive(size_t n) {
    std::vector<std::string> ids;
    v1::InsertResponse response;
    while (ids.size() < n && stream_->Read(&response)) {
      ids.push_back(response.id());
    }
    return ids;
  }

  // Waits (up to kPatience) until the gate holds no stream: the reactor is
  // done and deleted.
  bool AwaitStreamGone() {
    const absl::Time end = absl::Now() + kPatience;
    while (gate_.streams() > 0 && absl::Now() < end) {
      absl::SleepFor(absl::Milliseconds(5));
    }
    return gate_.streams() == 0;
  }

  HeldItems items_;
  CallGate gate_{BearerTokenChecker(std::vector<std::string>{}), 0};
  std::unique_ptr<IdleWatch> watch_;  // outlives the server's calls
  std::unique_ptr<StreamService> service_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<v1::Index::Stub> stub_;
  grpc::ClientContext ctx_;
  std::unique_ptr<
      grpc::ClientReaderWriter<v1::InsertRequest, v1::InsertResponse>>
      stream_;
};

TEST_F(BoundedStreamReactorTest, RequestOrderWritesAsTheRequestsCame) {
  Start({.max_in_flight = 4, .order = StreamOrder::kRequest});
  Send({"a", "b", "c", "d"});
  ASSERT_TRUE(items_.AwaitTaken(4));
  for (int i = 3; i >= 0; --i) items_.Answer(i);  // the newest first
  ASSERT_TRUE(stream_->WritesDone());
  EXPECT_THAT(Receive(5), ElementsAre("a", "b", "c", "d"));
  EXPECT_TRUE(stream_->Finish().ok());
}

TEST_F(BoundedStreamReactorTest, CompletionOrderWritesAsTheItemsFinish) {
  Start({.max_in_flight = 4, .order = StreamOrder::kCompletion});
  Send({"a", "b", "c", "d"});
  ASSERT_TRUE(items_.AwaitTaken(4));
  items_.Answer(2);  // c
  EXPECT_THAT(Receive(1), ElementsAre("c"));
  items_.Answer(2);  // d
  items_.Answer(0);  // a
  items_.Answer(0);  // b
  ASSERT_TRUE(stream_->WritesDone());
  EXPECT_THAT(Receive(4), ElementsAre("d", "a", "b"));
  EXPECT_TRUE(stream_->Finish().ok());
}

TEST_F(BoundedStreamReactorTest, StopsReadingAtTheBoundOfItemsInFlight) {
  constexpr size_t kBound = 3, kItems = 10;
  Start({.max_in_flight = kBound, .order = StreamOrder::kRequest});
  std::vector<std::string> ids;
  for (size_t i = 0; i < kItems; ++i) ids.push_back(absl::StrCat("i", i));
  Send(ids);  // small messages: the transport takes them all at once
  ASSERT_TRUE(stream_->WritesDone());
  ASSERT_TRUE(items_.AwaitTaken(kBound));
  // Every request is there to read; a reactor over its bound would take the
  // fourth now.
  absl::SleepFor(absl::Milliseconds(200));
  EXPECT_EQ(items_.taken(), kBound);
  for (size_t answered = 1; answered <= kItems; ++answered) {
    items_.Answer(0);
    ASSERT_TRUE(items_.AwaitTaken(std::min(kItems, answered + kBound)));
  }
  EXPECT_EQ(items_.max_held(), kBound);
  EXPECT_EQ(Receive(kItems + 1), ids);
  EXPECT_TRUE(stream_->Finish().ok());
}

TEST_F(BoundedStreamReactorTest, CancellationEndsTheStreamOnceItsItemsAnswer) {
  Start({.max_in_flight = 4, .order = StreamOrder::kRequest});
  Send({"a", "b"});
  ASSERT_TRUE(items_.AwaitTaken(2));
  grpc::CallbackServerContext* server_call = items_.context();
  ctx_.TryCancel();
  EXPECT_EQ(stream_->Finish().error_code(), grpc::StatusCode::CANCELLED);
  const absl::Time end = absl::Now() + kPatience;
  while (!server_call->IsCancelled() && absl::Now() < end) {
    absl::SleepFor(absl::Milliseconds(5));
  }
  ASSERT_TRUE(server_call->IsCancelled());
  // Two replies are still owed: the reactor must stay until they come.
  absl::SleepFor(absl::Milliseconds(100));
  EXPECT_EQ(gate_.streams(), 1);
  items_.Answer(1);
  items_.Answer(0);
  EXPECT_TRUE(AwaitStreamGone());
  EXPECT_EQ(items_.taken(), 2u);
}

TEST_F(BoundedStreamReactorTest, IdleTimeoutEndsAStreamWaitingOnItsClient) {
  watch_ = std::make_unique<IdleWatch>(absl::Milliseconds(200));
  Start({.max_in_flight = 4,
         .order = StreamOrder::kRequest,
         .idle_watch = watch_.get()});
  // An item in work for many timeouts: the wait is the server's.
  Send({"b"});
  ASSERT_TRUE(items_.AwaitTaken(1));
  absl::SleepFor(absl::Milliseconds(1200));
  items_.Answer(0);
  EXPECT_THAT(Receive(1), ElementsAre("b"));
  // Now only the client keeps it waiting.
  EXPECT_THAT(Receive(1), ::testing::IsEmpty());
  grpc::Status s = stream_->Finish();
  EXPECT_EQ(s.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
  EXPECT_THAT(s.error_message(), HasSubstr("--stream_idle_timeout"));
  EXPECT_TRUE(AwaitStreamGone());
}

TEST_F(BoundedStreamReactorTest, AnErrorFromProcessEndsTheStreamWithIt) {
  Start({.max_in_flight = 4, .order = StreamOrder::kRequest});
  Send({"a", "bad", "c"});
  ASSERT_TRUE(items_.AwaitTaken(1));
  items_.Answer(0);  // taken before the error: still answered
  EXPECT_THAT(Receive(2), ElementsAre("a"));
  grpc::Status s = stream_->Finish();
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(s.error_message(), "item 'bad' is refused");
  EXPECT_EQ(items_.taken(), 1u);  // nothing after "bad" is read
  EXPECT_TRUE(AwaitStreamGone());
}

TEST_F(BoundedStreamReactorTest, PastMaxItemsTheStreamEndsExhausted) {
  Start({.max_in_flight = 4, .max_items = 2, .order = StreamOrder::kRequest});
  Send({"now:a", "now:b", "now:c"});
  EXPECT_THAT(Receive(3), ElementsAre("now:a", "now:b"));
  grpc::Status s = stream_->Finish();
  EXPECT_EQ(s.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(s.error_message(), HasSubstr("--max_stream_items 2"));
}

TEST_F(BoundedStreamReactorTest, AGateRefusalEndsTheStreamAtOnce) {
  CallGate closed(BearerTokenChecker({"secret"}), 0);
  Serve(&closed, {.max_in_flight = 1});
  grpc::ClientContext ctx;
  auto stream = stub_->Insert(&ctx);
  v1::InsertResponse response;
  EXPECT_FALSE(stream->Read(&response));
  EXPECT_EQ(stream->Finish().error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(items_.taken(), 0u);
}

}  // namespace
}  // namespace radish
