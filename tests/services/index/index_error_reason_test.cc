// The index service's error reasons through the real gRPC path, in process:
// a descriptor of other parameters is IDENTITY_MISMATCH in its Insert ack
// (ItemError.reason) and in a Search's status details; an id that is too
// long, empty or repeated, and a value out of range, each have theirs; other
// refusals have none.
#include <grpcpp/grpcpp.h>

#include <chrono>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "index/descriptor_record.h"
#include "index/error_reason.h"
#include "index/index.h"
#include "index/storage/memory_store.h"
#include "radish/v1/error_reason.pb.h"
#include "services/common/status_to_grpc.h"
#include "services/index/index_service.h"
#include "services/index/record_bounds.h"
#include "tests/services/index/index_test_util.h"

namespace radish {
namespace {

using index::ErrorReason;
using testing::InsertOf;
using testing::RandomDescriptor;

class IndexErrorReasonTest : public ::testing::Test {
 protected:
  void SetUp() override {
    index::IndexOptions options;
    options.backend.background_rebuild = false;
    options.value_bounds = RecordBounds;  // as radish-index sets it
    auto index = index::Index::Create(index::NewMemoryStore(), options);
    ASSERT_TRUE(index.ok()) << index.status();
    index_ = *std::move(index);
    IndexServiceOptions service_options;
    service_options.workers = 2;
    service_ = std::make_unique<IndexService>(index_.get(), service_options);
    std::string address;
    server_ = testing::ServeOnLoopback(service_.get(), &address);
    ASSERT_NE(server_, nullptr);
    stub_ = v1::Index::NewStub(
        grpc::CreateChannel(address, grpc::InsecureChannelCredentials()));
    // The first item locks the index to the default parameters.
    std::vector<v1::InsertResponse> acks;
    ASSERT_TRUE(
        testing::InsertStream(
            stub_.get(), {InsertOf("first", RandomDescriptor(rng_))}, &acks)
            .ok());
    ASSERT_EQ(acks.size(), 1u);
    ASSERT_FALSE(acks[0].has_error()) << acks[0].error().message();
  }

  void TearDown() override {
    if (server_) server_->Shutdown(std::chrono::system_clock::now());
    if (service_) service_->Shutdown();
  }

  // The acks of one Insert stream of `requests`, one per request.
  std::vector<v1::InsertResponse> Insert(
      const std::vector<v1::InsertRequest>& requests) {
    std::vector<v1::InsertResponse> acks;
    const grpc::Status s = testing::InsertStream(stub_.get(), requests, &acks);
    EXPECT_TRUE(s.ok()) << s.error_message();
    EXPECT_EQ(acks.size(), requests.size());
    return acks;
  }

  // A Search's final status, as a client reads it (FromGrpcStatus).
  absl::Status Search(const v1::SearchRequest& request) {
    std::vector<v1::SearchResponse> messages;
    return FromGrpcStatus(
        testing::SearchStream(stub_.get(), request, &messages));
  }

  static v1::SearchRequest ByRecord(const v1::Descriptor& d) {
    v1::SearchRequest r;
    r.set_k(5);
    *r.mutable_record() = d;
    return r;
  }

  v1::Descriptor OtherParams() { return testing::OtherParamsDescriptor(rng_); }

  std::mt19937 rng_{11};
  std::unique_ptr<index::Index> index_;
  std::unique_ptr<IndexService> service_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<v1::Index::Stub> stub_;
};

TEST_F(IndexErrorReasonTest, InsertOfOtherParamsIsIdentityMismatch) {
  const auto acks = Insert({InsertOf("other", OtherParams())});
  ASSERT_TRUE(acks[0].has_error());
  EXPECT_EQ(acks[0].error().code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_EQ(acks[0].error().reason(), v1::IDENTITY_MISMATCH);
  EXPECT_EQ(ErrorReasonOf(acks[0].error()), ErrorReason::kIdentityMismatch);
}

TEST_F(IndexErrorReasonTest, SearchWithOtherParamsIsIdentityMismatch) {
  std::vector<v1::SearchResponse> messages;
  const grpc::Status wire =
      testing::SearchStream(stub_.get(), ByRecord(OtherParams()), &messages);
  EXPECT_EQ(wire.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  // The details decode as any gRPC client would decode them.
  v1::RpcStatus details;
  ASSERT_TRUE(details.ParseFromString(wire.error_details()));
  ASSERT_EQ(details.details_size(), 1);
  v1::ErrorDetail detail;
  ASSERT_TRUE(details.details(0).UnpackTo(&detail));
  EXPECT_EQ(detail.reason(), v1::IDENTITY_MISMATCH);
  EXPECT_EQ(ErrorReasonOf(FromGrpcStatus(wire)),
            ErrorReason::kIdentityMismatch);
  // A pose of other parameters too.
  v1::SearchRequest poses;
  poses.set_k(5);
  *poses.add_poses() = RandomDescriptor(rng_);
  *poses.add_poses() = OtherParams();
  EXPECT_EQ(ErrorReasonOf(Search(poses)), ErrorReason::kIdentityMismatch);
}

TEST_F(IndexErrorReasonTest, IdsTooLongEmptyOrRepeated) {
  const std::string long_id(index::kMaxIdBytes + 1, 'x');
  const auto acks = Insert({InsertOf(long_id, RandomDescriptor(rng_)),
                            InsertOf("", RandomDescriptor(rng_)),
                            InsertOf("twice", RandomDescriptor(rng_)),
                            InsertOf("twice", RandomDescriptor(rng_))});
  EXPECT_EQ(acks[0].error().code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(acks[0].error().reason(), v1::INVALID_ID);
  EXPECT_EQ(acks[1].error().reason(), v1::INVALID_ID);
  EXPECT_FALSE(acks[2].has_error()) << acks[2].error().message();
  EXPECT_EQ(acks[3].error().code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(acks[3].error().reason(), v1::DUPLICATE_ID);

  v1::SearchRequest by_id;
  by_id.set_k(5);
  by_id.set_id(long_id);
  absl::Status s = Search(by_id);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ErrorReasonOf(s), ErrorReason::kInvalidId);
  grpc::ClientContext ctx;
  v1::GetRequest get;
  get.set_id(long_id);
  v1::GetResponse got;
  s = FromGrpcStatus(stub_->Get(&ctx, get, &got));
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ErrorReasonOf(s), ErrorReason::kInvalidId);
}

TEST_F(IndexErrorReasonTest, ValueOutOfRange) {
  v1::Descriptor high = RandomDescriptor(rng_);
  high.set_global(0, 1e30f);
  const auto acks = Insert({InsertOf("high", high)});
  EXPECT_EQ(acks[0].error().code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(acks[0].error().reason(), v1::VALUE_OUT_OF_RANGE);
  EXPECT_EQ(ErrorReasonOf(Search(ByRecord(high))),
            ErrorReason::kValueOutOfRange);
}

TEST_F(IndexErrorReasonTest, OtherErrorsHaveNoReason) {
  v1::Descriptor short_g = RandomDescriptor(rng_);
  short_g.mutable_global()->RemoveLast();
  const auto acks = Insert(
      {InsertOf("first", RandomDescriptor(rng_)), InsertOf("short", short_g)});
  EXPECT_EQ(acks[0].error().code(), grpc::StatusCode::ALREADY_EXISTS);
  EXPECT_EQ(acks[0].error().reason(), v1::REASON_UNSPECIFIED);
  EXPECT_EQ(acks[1].error().code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(acks[1].error().reason(), v1::REASON_UNSPECIFIED);

  v1::SearchRequest missing;
  missing.set_k(5);
  missing.set_id("missing");
  std::vector<v1::SearchResponse> messages;
  const grpc::Status wire =
      testing::SearchStream(stub_.get(), missing, &messages);
  EXPECT_EQ(wire.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_TRUE(wire.error_details().empty());
  EXPECT_EQ(ErrorReasonOf(FromGrpcStatus(wire)), ErrorReason::kUnspecified);
  v1::SearchRequest no_k = ByRecord(RandomDescriptor(rng_));
  no_k.set_k(0);
  EXPECT_EQ(ErrorReasonOf(Search(no_k)), ErrorReason::kUnspecified);
}

}  // namespace
}  // namespace radish
