// The index service's admission and limits through the real gRPC path, in
// process: bearer tokens, --max_concurrent_calls, --max_stream_items and
// --max_k, each refused with the limit named.
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "index/index.h"
#include "services/common/call_gate.h"
#include "services/index/index_service.h"
#include "tests/services/index/index_test_util.h"
#include "tests/testing/grpc_health.h"

namespace radish {
namespace {

using ::testing::HasSubstr;
using testing::InsertOf;
using testing::RandomDescriptor;

constexpr int kMaxK = 100;
constexpr int kMaxCalls = 2;
constexpr int kMaxStreamItems = 3;
constexpr char kToken[] = "s3cret-token";

class IndexLimitsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::path(::testing::TempDir()) /
           (std::string("index_limits_") + info->name());
    std::filesystem::remove_all(dir_);
    index::IndexOptions options;
    options.max_k = kMaxK;
    auto index = index::Index::Open(dir_.string(), options);
    ASSERT_TRUE(index.ok()) << index.status();
    index_ = *std::move(index);
    gate_ = std::make_unique<CallGate>(BearerTokenChecker({kToken}), kMaxCalls);
    IndexServiceOptions service_options;
    service_options.data_dir = dir_.string();
    service_options.max_k = kMaxK;
    service_options.workers = 2;
    service_options.max_stream_items = kMaxStreamItems;
    service_options.gate = gate_.get();
    service_ = std::make_unique<IndexService>(index_.get(), service_options);
    grpc::EnableDefaultHealthCheckService(true);
    grpc::ServerBuilder builder;
    int port = 0;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(),
                             &port);
    builder.RegisterService(service_.get());
    server_ = builder.BuildAndStart();
    ASSERT_NE(server_, nullptr);
    ASSERT_GT(port, 0);
    channel_ = grpc::CreateChannel(absl::StrCat("127.0.0.1:", port),
                                   grpc::InsecureChannelCredentials());
    stub_ = v1::Index::NewStub(channel_);
  }

  void TearDown() override {
    if (server_) server_->Shutdown(std::chrono::system_clock::now());
    if (service_) service_->Shutdown();
    server_.reset();
    service_.reset();
    index_.reset();
    std::filesystem::remove_all(dir_);
  }

  // A context with a deadline and, unless `token` is null, the token.
  static std::unique_ptr<grpc::ClientContext> Context(
      const char* token = kToken) {
    auto ctx = std::make_unique<grpc::ClientContext>();
    ctx->set_deadline(std::chrono::system_clock::now() +
                      std::chrono::seconds(30));
    if (token != nullptr) {
      ctx->AddMetadata("authorization", absl::StrCat("Bearer ", token));
    }
    return ctx;
  }

  grpc::Status Stats(const char* token = kToken) {
    v1::StatsResponse stats;
    return stub_->Stats(Context(token).get(), {}, &stats);
  }

  // Inserts `requests` on one stream; the acknowledgements go to `acks`.
  grpc::Status Insert(const std::vector<v1::InsertRequest>& requests,
                      std::vector<v1::InsertResponse>* acks,
                      const char* token = kToken) {
    std::unique_ptr<grpc::ClientContext> ctx = Context(token);
    auto stream = stub_->Insert(ctx.get());
    std::thread writer([&] {
      for (const v1::InsertRequest& r : requests) {
        if (!stream->Write(r)) break;
      }
      stream->WritesDone();
    });
    v1::InsertResponse ack;
    while (stream->Read(&ack)) acks->push_back(ack);
    writer.join();
    return stream->Finish();
  }

  grpc::Status Search(int k, const char* token = kToken) {
    v1::SearchRequest request;
    std::mt19937 rng(7);
    *request.mutable_record() = RandomDescriptor(rng);
    request.set_k(k);
    std::unique_ptr<grpc::ClientContext> ctx = Context(token);
    auto reader = stub_->Search(ctx.get(), request);
    v1::SearchResponse chunk;
    while (reader->Read(&chunk)) {
    }
    return reader->Finish();
  }

  void WaitForInFlight(int n) {
    for (int i = 0; i < 500 && gate_->in_flight() != n; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ASSERT_EQ(gate_->in_flight(), n);
  }

  std::filesystem::path dir_;
  std::unique_ptr<index::Index> index_;
  std::unique_ptr<CallGate> gate_;
  std::unique_ptr<IndexService> service_;
  std::unique_ptr<grpc::Server> server_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::Index::Stub> stub_;
};

TEST_F(IndexLimitsTest, EveryMethodWantsTheToken) {
  std::mt19937 rng(1);
  const std::vector<v1::InsertRequest> one = {
      InsertOf("m0", RandomDescriptor(rng))};
  for (const char* token : {static_cast<const char*>(nullptr), "wrong",
                            "s3cret-toke", "s3cret-token2"}) {
    SCOPED_TRACE(token ? token : "(no token)");
    std::vector<v1::InsertResponse> acks;
    grpc::Status insert = Insert(one, &acks, token);
    EXPECT_EQ(insert.error_code(), grpc::StatusCode::UNAUTHENTICATED);
    EXPECT_TRUE(acks.empty());
    EXPECT_EQ(Search(5, token).error_code(), grpc::StatusCode::UNAUTHENTICATED);
    grpc::Status stats = Stats(token);
    EXPECT_EQ(stats.error_code(), grpc::StatusCode::UNAUTHENTICATED);
    EXPECT_THAT(stats.error_message(),
                HasSubstr(token ? "not one this server accepts"
                                : "authorization: Bearer"));
    v1::GetRequest get;
    get.set_id("m0");
    v1::GetResponse got;
    EXPECT_EQ(stub_->Get(Context(token).get(), get, &got).error_code(),
              grpc::StatusCode::UNAUTHENTICATED);
    v1::DeleteRequest del;
    del.add_ids("m0");
    v1::DeleteResponse deleted;
    EXPECT_EQ(stub_->Delete(Context(token).get(), del, &deleted).error_code(),
              grpc::StatusCode::UNAUTHENTICATED);
  }
  EXPECT_EQ(index_->Stats().count, 0u);  // nothing got in
  EXPECT_EQ(gate_->in_flight(), 0);

  std::vector<v1::InsertResponse> acks;
  ASSERT_TRUE(Insert(one, &acks).ok());
  ASSERT_EQ(acks.size(), 1u);
  EXPECT_FALSE(acks[0].has_error());
  // A call's slot is released just after its client sees the status: with
  // kMaxCalls 2, wait for it, or the next call may find the gate full.
  WaitForInFlight(0);
  const grpc::Status searched = Search(5);
  EXPECT_TRUE(searched.ok()) << searched.error_message();
  WaitForInFlight(0);
  const grpc::Status stats = Stats();
  EXPECT_TRUE(stats.ok()) << stats.error_message();
  absl::StatusOr<int> health = testing::HealthCheck(channel_);
  ASSERT_TRUE(health.ok()) << health.status();  // no token needed
  EXPECT_EQ(*health, 1);
}

TEST_F(IndexLimitsTest, AStreamPastMaxStreamItemsEndsAfterTheAnsweredOnes) {
  std::mt19937 rng(2);
  std::vector<v1::InsertRequest> requests;
  for (int i = 0; i < kMaxStreamItems + 2; ++i) {
    requests.push_back(InsertOf(absl::StrCat("m", i), RandomDescriptor(rng)));
  }
  std::vector<v1::InsertResponse> acks;
  grpc::Status s = Insert(requests, &acks);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(
      s.error_message(),
      HasSubstr(absl::StrCat("stream item ", kMaxStreamItems + 1,
                             " exceeds --max_stream_items ", kMaxStreamItems)));
  ASSERT_EQ(acks.size(), static_cast<size_t>(kMaxStreamItems));
  for (int i = 0; i < kMaxStreamItems; ++i) {
    EXPECT_EQ(acks[i].id(), absl::StrCat("m", i));
    EXPECT_FALSE(acks[i].has_error()) << acks[i].error().message();
  }
  EXPECT_EQ(index_->Stats().count, static_cast<uint64_t>(kMaxStreamItems));

  // Exactly the limit is fine.
  requests.resize(kMaxStreamItems);
  for (int i = 0; i < kMaxStreamItems; ++i) {
    requests[i] = InsertOf(absl::StrCat("n", i), RandomDescriptor(rng));
  }
  acks.clear();
  EXPECT_TRUE(Insert(requests, &acks).ok());
  EXPECT_EQ(acks.size(), static_cast<size_t>(kMaxStreamItems));
}

TEST_F(IndexLimitsTest, CallsPastMaxConcurrentCallsAreRefusedUntilOneEnds) {
  // Open Insert streams hold their slots until they finish.
  std::vector<std::unique_ptr<grpc::ClientContext>> contexts;
  std::vector<std::unique_ptr<
      grpc::ClientReaderWriter<v1::InsertRequest, v1::InsertResponse>>>
      streams;
  for (int i = 0; i < kMaxCalls; ++i) {
    contexts.push_back(Context());
    streams.push_back(stub_->Insert(contexts.back().get()));
  }
  WaitForInFlight(kMaxCalls);

  grpc::Status refused = Stats();
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(refused.error_message(),
              HasSubstr(absl::StrCat("--max_concurrent_calls ", kMaxCalls)));
  EXPECT_EQ(Search(5).error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  std::vector<v1::InsertResponse> acks;
  EXPECT_EQ(Insert({}, &acks).error_code(),
            grpc::StatusCode::RESOURCE_EXHAUSTED);
  // Health checks are not counted.
  absl::StatusOr<int> health = testing::HealthCheck(channel_);
  ASSERT_TRUE(health.ok()) << health.status();
  EXPECT_EQ(*health, 1);

  ASSERT_TRUE(streams[0]->WritesDone());
  EXPECT_TRUE(streams[0]->Finish().ok());
  WaitForInFlight(kMaxCalls - 1);
  EXPECT_TRUE(Stats().ok());

  ASSERT_TRUE(streams[1]->WritesDone());
  EXPECT_TRUE(streams[1]->Finish().ok());
  WaitForInFlight(0);
}

TEST_F(IndexLimitsTest, KPastMaxKNamesTheLimit) {
  grpc::Status s = Search(kMaxK + 1);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(
      s.error_message(),
      HasSubstr(absl::StrCat("must be 1..", kMaxK, " (the server's --max_k)")));
  EXPECT_TRUE(Search(kMaxK).ok());
}

}  // namespace
}  // namespace radish
