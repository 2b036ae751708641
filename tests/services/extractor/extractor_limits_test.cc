// The extractor service's admission and limits through the real gRPC path,
// in process: bearer tokens, --max_concurrent_calls, --max_stream_items,
// --max_mesh_bytes and --max_faces, each refused with the limit named.
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>

#include <chrono>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "services/common/call_gate.h"
#include "services/extractor/extractor_service.h"
#include "tests/testing/grpc_health.h"
#include "tests/testing/mesh_factory.h"
#include "tests/testing/mesh_writers.h"

namespace radish {
namespace {

using ::testing::HasSubstr;

constexpr int kMaxCalls = 1;
constexpr int kMaxStreamItems = 2;
constexpr uint64_t kMaxMeshBytes = 20000;
constexpr uint64_t kMaxFaces = 100;
constexpr char kToken[] = "extractor-token";

class ExtractorLimitsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto pool = DescriberPool::Create(
        {.workers = 1, .queue_depth = 4, .renderer = RendererKind::kCpu});
    ASSERT_TRUE(pool.ok()) << pool.status();
    pool_ = *std::move(pool);
    gate_ = std::make_unique<CallGate>(BearerTokenChecker({kToken}), kMaxCalls);
    ExtractorServiceOptions options;
    options.mesh_limits.max_bytes = kMaxMeshBytes;
    options.mesh_limits.max_faces = kMaxFaces;
    options.max_stream_items = kMaxStreamItems;
    options.gate = gate_.get();
    service_ = std::make_unique<ExtractorService>(pool_.get(), options);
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
    stub_ = v1::Extractor::NewStub(channel_);
  }

  void TearDown() override {
    if (server_) server_->Shutdown(std::chrono::system_clock::now());
    if (pool_) pool_->Shutdown();
    server_.reset();
    service_.reset();
    pool_.reset();
  }

  static void Authorize(grpc::ClientContext* ctx, const char* token = kToken) {
    ctx->set_deadline(std::chrono::system_clock::now() +
                      std::chrono::seconds(60));
    if (token != nullptr) {
      ctx->AddMetadata("authorization", absl::StrCat("Bearer ", token));
    }
  }

  static v1::MeshData Obj(const Mesh& mesh) {
    v1::MeshData data;
    data.set_data(testing::WriteObj(mesh));
    data.set_filename("mesh.obj");
    return data;
  }

  grpc::Status Describe(const v1::MeshData& mesh, const char* token = kToken) {
    grpc::ClientContext ctx;
    Authorize(&ctx, token);
    v1::DescribeRequest request;
    *request.mutable_mesh() = mesh;
    v1::DescribeResponse response;
    return stub_->Describe(&ctx, request, &response);
  }

  // Sends `n` small boxes on one stream; the responses go to `out`.
  grpc::Status Stream(int n, std::vector<v1::DescribeStreamResponse>* out,
                      const char* token = kToken) {
    grpc::ClientContext ctx;
    Authorize(&ctx, token);
    auto stream = stub_->DescribeStream(&ctx);
    std::thread writer([&] {
      for (int i = 0; i < n; ++i) {
        v1::DescribeStreamRequest request;
        request.set_tag(absl::StrCat("t", i));
        *request.mutable_mesh() = Obj(testing::Box({1, 2, 3}));
        if (!stream->Write(request)) break;
      }
      stream->WritesDone();
    });
    v1::DescribeStreamResponse response;
    while (stream->Read(&response)) out->push_back(response);
    writer.join();
    return stream->Finish();
  }

  std::unique_ptr<DescriberPool> pool_;
  std::unique_ptr<CallGate> gate_;
  std::unique_ptr<ExtractorService> service_;
  std::unique_ptr<grpc::Server> server_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::Extractor::Stub> stub_;
};

TEST_F(ExtractorLimitsTest, EveryMethodWantsTheToken) {
  const v1::MeshData box = Obj(testing::Box({1, 1, 1}));
  for (const char* token : {static_cast<const char*>(nullptr), "wrong"}) {
    SCOPED_TRACE(token ? token : "(no token)");
    EXPECT_EQ(Describe(box, token).error_code(),
              grpc::StatusCode::UNAUTHENTICATED);
    std::vector<v1::DescribeStreamResponse> responses;
    EXPECT_EQ(Stream(1, &responses, token).error_code(),
              grpc::StatusCode::UNAUTHENTICATED);
    EXPECT_TRUE(responses.empty());
    grpc::ClientContext ctx;
    Authorize(&ctx, token);
    v1::RenderViewsRequest render;
    *render.mutable_mesh() = box;
    v1::RenderViewsResponse views;
    EXPECT_EQ(stub_->RenderViews(&ctx, render, &views).error_code(),
              grpc::StatusCode::UNAUTHENTICATED);
    grpc::ClientContext thumbnail_ctx;
    Authorize(&thumbnail_ctx, token);
    v1::RenderThumbnailRequest thumbnail;
    *thumbnail.mutable_mesh() = box;
    v1::RenderThumbnailResponse picture;
    EXPECT_EQ(stub_->RenderThumbnail(&thumbnail_ctx, thumbnail, &picture)
                  .error_code(),
              grpc::StatusCode::UNAUTHENTICATED);
  }
  EXPECT_TRUE(Describe(box).ok());
  absl::StatusOr<int> health = testing::HealthCheck(channel_);
  ASSERT_TRUE(health.ok()) << health.status();
  EXPECT_EQ(*health, 1);
}

TEST_F(ExtractorLimitsTest, AStreamPastMaxStreamItemsEndsAfterTheAnsweredOnes) {
  std::vector<v1::DescribeStreamResponse> responses;
  grpc::Status s = Stream(kMaxStreamItems + 3, &responses);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(
      s.error_message(),
      HasSubstr(absl::StrCat("exceeds --max_stream_items ", kMaxStreamItems)));
  ASSERT_EQ(responses.size(), static_cast<size_t>(kMaxStreamItems));
  for (const auto& r : responses) {
    EXPECT_TRUE(r.has_record()) << r.error().message();
  }
  responses.clear();
  // The refused stream holds its --max_concurrent_calls slot until the server
  // has torn it down, a moment after the client has seen its status.
  for (int i = 0; i < 500 && gate_->in_flight() != 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_TRUE(Stream(kMaxStreamItems, &responses).ok());
  EXPECT_EQ(responses.size(), static_cast<size_t>(kMaxStreamItems));
}

TEST_F(ExtractorLimitsTest, CallsPastMaxConcurrentCallsAreRefused) {
  grpc::ClientContext ctx;
  Authorize(&ctx);
  auto open = stub_->DescribeStream(&ctx);  // holds the only slot
  for (int i = 0; i < 500 && gate_->in_flight() != 1; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(gate_->in_flight(), 1);
  grpc::Status refused = Describe(Obj(testing::Box({1, 1, 1})));
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(refused.error_message(), HasSubstr("--max_concurrent_calls 1"));
  absl::StatusOr<int> health = testing::HealthCheck(channel_);
  ASSERT_TRUE(health.ok()) << health.status();

  ASSERT_TRUE(open->WritesDone());
  v1::DescribeStreamResponse r;
  EXPECT_FALSE(open->Read(&r));
  EXPECT_TRUE(open->Finish().ok());
  for (int i = 0; i < 500 && gate_->in_flight() != 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_TRUE(Describe(Obj(testing::Box({1, 1, 1}))).ok());
}

TEST_F(ExtractorLimitsTest, MeshBytesAndFacesPastTheLimitsNameThem) {
  v1::MeshData big = Obj(testing::Box({1, 1, 1}));
  big.mutable_data()->append(kMaxMeshBytes, '#');  // comments pad it out
  grpc::Status bytes = Describe(big);
  EXPECT_EQ(bytes.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(
      bytes.error_message(),
      HasSubstr(absl::StrCat("over the ", kMaxMeshBytes, "-byte limit")));

  const Mesh sphere = testing::Icosphere(2);  // 320 triangles
  ASSERT_GT(sphere.triangles.size(), kMaxFaces);
  grpc::Status faces = Describe(Obj(sphere));
  EXPECT_EQ(faces.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(faces.error_message(),
              HasSubstr(absl::StrCat("over the limit of ", kMaxFaces)));
}

}  // namespace
}  // namespace radish
