// The CLI's IndexClient reads the index's error reasons: a Search or an
// Insert of another descriptor identity is IDENTITY_MISMATCH through
// ErrorReasonOf (services/common/status_to_grpc.h), its status as the CLI
// prints it (ExplainRpcError) and its item error alike; the message is the
// server's.
#include "clients/radish/index_client.h"

#include <grpcpp/grpcpp.h>

#include <chrono>
#include <memory>
#include <random>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "index/bulk_load.h"
#include "index/index.h"
#include "index/storage/memory_store.h"
#include "services/common/status_to_grpc.h"
#include "services/index/index_service.h"
#include "tests/services/index/index_test_util.h"

namespace radish::cli {
namespace {

using index::ErrorReason;
using ::testing::HasSubstr;
using testing::InsertOf;
using testing::RandomDescriptor;

class IndexClientTest : public ::testing::Test {
 protected:
  void SetUp() override {
    index::IndexOptions options;
    options.backend.background_rebuild = false;
    auto index = index::Index::Create(index::NewMemoryStore(), options);
    ASSERT_TRUE(index.ok()) << index.status();
    index_ = *std::move(index);
    service_ = std::make_unique<IndexService>(
        index_.get(), IndexServiceOptions{.workers = 2});
    std::string address;
    server_ = testing::ServeOnLoopback(service_.get(), &address);
    ASSERT_NE(server_, nullptr);
    client_ = std::make_unique<IndexClient>(address, std::chrono::seconds(30));
    // The first item locks the index to the default parameters.
    auto insert = client_->OpenInsert(std::chrono::seconds(30));
    ASSERT_TRUE(insert->Write(InsertOf("first", RandomDescriptor(rng_))));
    insert->WritesDone();
    v1::InsertResponse ack;
    ASSERT_TRUE(insert->Read(&ack));
    ASSERT_FALSE(ack.has_error()) << ack.error().message();
    while (insert->Read(&ack)) {
    }
    ASSERT_TRUE(insert->Finish().ok());
  }

  void TearDown() override {
    if (server_) server_->Shutdown(std::chrono::system_clock::now());
    if (service_) service_->Shutdown();
  }

  v1::Descriptor OtherParams() { return testing::OtherParamsDescriptor(rng_); }

  std::mt19937 rng_{5};
  std::unique_ptr<index::Index> index_;
  std::unique_ptr<IndexService> service_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<IndexClient> client_;
};

TEST_F(IndexClientTest, SearchOfOtherParamsIsIdentityMismatch) {
  v1::SearchRequest request;
  request.set_k(3);
  *request.mutable_record() = OtherParams();
  const absl::Status s =
      client_->Search(request, [](const v1::SearchResult&) {});
  EXPECT_EQ(s.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(s.message(), HasSubstr("grid=4"));
  EXPECT_EQ(ErrorReasonOf(s), ErrorReason::kIdentityMismatch);

  // Other refusals have none, but an id too long has its own.
  request.set_k(0);
  EXPECT_EQ(
      ErrorReasonOf(client_->Search(request, [](const v1::SearchResult&) {})),
      ErrorReason::kUnspecified);
  EXPECT_EQ(ErrorReasonOf(client_->Get("missing").status()),
            ErrorReason::kUnspecified);
  EXPECT_EQ(ErrorReasonOf(client_->Get(std::string(5000, 'x')).status()),
            ErrorReason::kInvalidId);
}

TEST_F(IndexClientTest, InsertOfOtherParamsIsIdentityMismatch) {
  auto insert = client_->OpenInsert(std::chrono::seconds(30));
  ASSERT_TRUE(insert->Write(InsertOf("other", OtherParams())));
  ASSERT_TRUE(insert->Write(InsertOf("first", RandomDescriptor(rng_))));
  insert->WritesDone();
  v1::InsertResponse other, first, none;
  ASSERT_TRUE(insert->Read(&other));
  ASSERT_TRUE(insert->Read(&first));
  EXPECT_FALSE(insert->Read(&none));
  EXPECT_TRUE(insert->Finish().ok());
  EXPECT_EQ(ErrorReasonOf(other.error()), ErrorReason::kIdentityMismatch);
  EXPECT_EQ(ErrorReasonOf(FromItemError(other.error())),
            ErrorReason::kIdentityMismatch);
  EXPECT_EQ(first.error().code(),
            static_cast<int>(absl::StatusCode::kAlreadyExists));
  EXPECT_EQ(ErrorReasonOf(first.error()), ErrorReason::kUnspecified);
}

// A bulk load makes the server refuse searches with UNAVAILABLE: the CLI
// says what the server says, not that it cannot reach it.
TEST_F(IndexClientTest, ASearchDuringABulkLoadSaysSoNotThatTheServerIsDown) {
  absl::StatusOr<std::unique_ptr<index::BulkLoad>> load =
      index_->StartBulkLoad({});
  ASSERT_TRUE(load.ok()) << load.status();
  v1::SearchRequest request;
  request.set_k(3);
  request.set_id("first");
  const absl::Status s =
      client_->Search(request, [](const v1::SearchResult&) {});
  EXPECT_EQ(s.code(), absl::StatusCode::kUnavailable);
  EXPECT_EQ(ErrorReasonOf(s), ErrorReason::kBulkLoadInProgress);
  EXPECT_THAT(s.message(), HasSubstr("a bulk load is in progress"));
  EXPECT_THAT(s.message(), ::testing::Not(HasSubstr("cannot reach")));
  ASSERT_TRUE((*load)->Commit().ok());
  EXPECT_TRUE(client_->Search(request, [](const v1::SearchResult&) {}).ok());

  // An index that is not there is still "cannot reach".
  IndexClient nowhere("127.0.0.1:1", std::chrono::seconds(5));
  EXPECT_THAT(nowhere.Stats().status().message(), HasSubstr("cannot reach"));
}

}  // namespace
}  // namespace radish::cli
