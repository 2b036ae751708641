// The extractor service through its real gRPC path, in process, on a free
// loopback port.
#include "services/extractor/extractor_service.h"

#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>

#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "services/common/descriptor_convert.h"
#include "services/extractor/descriptor/baselines/baseline.h"
#include "services/extractor/descriptor/describe.h"
#include "services/extractor/descriptor/mesh/reader.h"
#include "services/extractor/descriptor/render/thumbnail.h"
#include "tests/testing/grpc_health.h"
#include "tests/testing/mesh_factory.h"
#include "tests/testing/mesh_writers.h"
#include "tests/testing/png_decode.h"

namespace radish {
namespace {

using ::testing::HasSubstr;

class ExtractorServiceTest : public ::testing::Test {
 protected:
  void SetUp() override { Start(/*workers=*/2, /*queue_depth=*/0); }
  void TearDown() override { Stop(); }

  void Start(int workers, int queue_depth) {
    auto pool = DescriberPool::Create({.workers = workers,
                                       .queue_depth = queue_depth,
                                       .renderer = RendererKind::kCpu});
    ASSERT_TRUE(pool.ok()) << pool.status();
    pool_ = *std::move(pool);
    ExtractorServiceOptions options;
    options.mesh_limits.max_bytes = 1 << 20;
    service_ = std::make_unique<ExtractorService>(pool_.get(), options);
    grpc::EnableDefaultHealthCheckService(true);
    grpc::ServerBuilder builder;
    int port = 0;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(),
                             &port);
    builder.SetMaxReceiveMessageSize(4 << 20);
    builder.RegisterService(service_.get());
    server_ = builder.BuildAndStart();
    ASSERT_NE(server_, nullptr);
    ASSERT_GT(port, 0);
    channel_ = grpc::CreateChannel("127.0.0.1:" + std::to_string(port),
                                   grpc::InsecureChannelCredentials());
    stub_ = v1::Extractor::NewStub(channel_);
  }

  void Stop() {
    if (server_) server_->Shutdown(std::chrono::system_clock::now());
    if (pool_) pool_->Shutdown();
    server_.reset();
    service_.reset();
    pool_.reset();
  }

  static v1::MeshData Obj(const Mesh& mesh) {
    v1::MeshData data;
    data.set_data(testing::WriteObj(mesh));
    data.set_filename("mesh.obj");
    return data;
  }

  grpc::Status Describe(
      const v1::MeshData& mesh, v1::DescribeResponse* out,
      std::chrono::milliseconds deadline = std::chrono::seconds(30)) {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + deadline);
    v1::DescribeRequest request;
    *request.mutable_mesh() = mesh;
    return stub_->Describe(&ctx, request, out);
  }

  std::unique_ptr<DescriberPool> pool_;
  std::unique_ptr<ExtractorService> service_;
  std::unique_ptr<grpc::Server> server_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::Extractor::Stub> stub_;
};

TEST_F(ExtractorServiceTest, DescribeMatchesTheLibrary) {
  const Mesh mesh = testing::AsymmetricBlob(2);
  v1::DescribeResponse response;
  grpc::Status status = Describe(Obj(mesh), &response);
  ASSERT_TRUE(status.ok()) << status.error_message();

  auto describer = Describer::Create(RendererKind::kCpu);
  ASSERT_TRUE(describer.ok());
  // The service reads the OBJ text, so compare against the same round trip.
  auto local = (*describer)->Describe(mesh, DescriptorParams{});
  ASSERT_TRUE(local.ok()) << local.status();
  const v1::Descriptor& d = response.record();
  EXPECT_EQ(d.version(), "radish-rd/1");
  ASSERT_EQ(d.global_size(), 72);
  ASSERT_EQ(d.local_size(), 468);
  for (int i = 0; i < 72; ++i) EXPECT_NEAR(d.global(i), local->global[i], 1e-5);
  for (int i = 0; i < 468; ++i)
    EXPECT_NEAR(d.local(i), local->local[i], 1e-4 * (1 + local->local[i]));
  EXPECT_EQ(d.facts().triangles(), mesh.triangles.size());
  EXPECT_EQ(d.params().grid(), 3u);
  EXPECT_EQ(d.params().align(), v1::ALIGNMENT_NONE);
}

TEST_F(ExtractorServiceTest,
       BadInputGetsInvalidArgumentAndServiceKeepsServing) {
  const std::map<std::string, std::string> bad = {
      {"empty.obj", ""},
      {"garbage.stl", std::string("\x01\x02\xff\xfe garbage \x00\x13", 16)},
      {"nan.obj", "v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n"},
      {"inf.obj", "v 0 0 0\nv 1 0 inf\nv 0 1 0\nf 1 2 3\n"},
      {"counts.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"},
      {"range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"},
      {"noface.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n"},
      {"same.obj", "v 1 1 1\nv 1 1 1\nv 1 1 1\nf 1 2 3\n"},
      {"truncated.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n"},
  };
  for (const auto& [name, bytes] : bad) {
    v1::MeshData data;
    data.set_data(bytes);
    data.set_filename(name);
    v1::DescribeResponse response;
    grpc::Status status = Describe(data, &response);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << name;
    EXPECT_FALSE(status.error_message().empty()) << name;
  }
  // Over the service's configured byte limit (1 MiB here).
  v1::MeshData big;
  big.set_data(std::string(2 << 20, ' '));
  big.set_filename("big.obj");
  v1::DescribeResponse response;
  grpc::Status status = Describe(big, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("limit"));

  // Bad parameters.
  grpc::ClientContext ctx;
  v1::DescribeRequest request;
  *request.mutable_mesh() = Obj(testing::Box({1, 1, 1}));
  request.mutable_params()->set_bin_degrees(7);
  status = stub_->Describe(&ctx, request, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("bin_degrees"));

  // Still serving.
  status = Describe(Obj(testing::Box({1, 2, 3})), &response);
  EXPECT_TRUE(status.ok()) << status.error_message();
}

// The record as bytes: equal bytes mean equal records, bit for bit.
std::string Bytes(const v1::Descriptor& d) { return d.SerializeAsString(); }

TEST_F(ExtractorServiceTest, PosesGiveTheCubeGroupWithTheRecordFirst) {
  const v1::MeshData mesh = Obj(testing::AsymmetricBlob(2));
  v1::DescribeResponse plain;
  grpc::Status status = Describe(mesh, &plain);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(plain.poses_size(), 0);

  for (uint32_t group : {24u, 48u}) {
    grpc::ClientContext ctx;
    v1::DescribeRequest request;
    *request.mutable_mesh() = mesh;
    request.set_poses(group);
    v1::DescribeResponse posed;
    status = stub_->Describe(&ctx, request, &posed);
    ASSERT_TRUE(status.ok()) << status.error_message();
    ASSERT_EQ(posed.poses_size(), static_cast<int>(group));
    EXPECT_EQ(Bytes(posed.record()), Bytes(plain.record())) << group;
    EXPECT_EQ(Bytes(posed.poses(0)), Bytes(plain.record())) << group;
    // An asymmetric mesh looks different in every pose.
    std::set<std::string> distinct;
    for (const v1::Descriptor& d : posed.poses()) {
      EXPECT_EQ(d.local_size(), 468);
      EXPECT_EQ(d.facts().triangles(), plain.record().facts().triangles());
      distinct.insert(Bytes(d));
    }
    EXPECT_EQ(distinct.size(), group);
  }
}

// The record asked for by frames and values is the two single-frame records
// of the service itself, concatenated and rooted, bit for bit.
TEST_F(ExtractorServiceTest, DescribeGivesTwoFramesWithSqrtValues) {
  const v1::MeshData mesh = Obj(testing::AsymmetricBlob(2));
  auto single = [&](v1::Alignment align, v1::DescribeResponse* out) {
    grpc::ClientContext ctx;
    v1::DescribeRequest request;
    *request.mutable_mesh() = mesh;
    request.mutable_params()->set_align(align);
    return stub_->Describe(&ctx, request, out);
  };
  v1::DescribeResponse none, cpca, both;
  ASSERT_TRUE(single(v1::ALIGNMENT_NONE, &none).ok());
  ASSERT_TRUE(single(v1::ALIGNMENT_CPCA, &cpca).ok());
  grpc::ClientContext ctx;
  v1::DescribeRequest request;
  *request.mutable_mesh() = mesh;
  request.mutable_params()->add_frames(v1::ALIGNMENT_NONE);
  request.mutable_params()->add_frames(v1::ALIGNMENT_CPCA);
  request.mutable_params()->set_values(v1::VALUES_SQRT);
  grpc::Status status = stub_->Describe(&ctx, request, &both);
  ASSERT_TRUE(status.ok()) << status.error_message();

  const v1::Descriptor& d = both.record();
  ASSERT_EQ(d.global_size(), 144);
  ASSERT_EQ(d.local_size(), 936);
  for (int i = 0; i < 72; ++i) {
    EXPECT_EQ(d.global(i), std::sqrt(none.record().global(i))) << i;
    EXPECT_EQ(d.global(72 + i), std::sqrt(cpca.record().global(i))) << i;
  }
  for (int i = 0; i < 468; ++i) {
    EXPECT_EQ(d.local(i), std::sqrt(none.record().local(i))) << i;
    EXPECT_EQ(d.local(468 + i), std::sqrt(cpca.record().local(i))) << i;
  }
  EXPECT_EQ(d.params().align(), v1::ALIGNMENT_NONE);
  EXPECT_THAT(d.params().frames(),
              ::testing::ElementsAre(v1::ALIGNMENT_NONE, v1::ALIGNMENT_CPCA));
  EXPECT_EQ(d.params().values(), v1::VALUES_SQRT);
  EXPECT_EQ(none.record().params().frames_size(), 0);
  EXPECT_EQ(none.record().params().values(), v1::VALUES_RAW);
  EXPECT_EQ(d.facts().triangles(), none.record().facts().triangles());
}

TEST_F(ExtractorServiceTest, BadFramesAndValuesAreInvalidArgument) {
  struct Case {
    const char* name;
    std::vector<v1::Alignment> frames;
    v1::Alignment align;
    v1::Values values;
    uint32_t poses;
    const char* reason;
  };
  const auto kNone = v1::ALIGNMENT_NONE, kCpca = v1::ALIGNMENT_CPCA;
  const Case cases[] = {
      {"duplicate", {kNone, kNone}, {}, {}, 0, "twice"},
      {"unknown",
       {kNone, static_cast<v1::Alignment>(9)},
       {},
       {},
       0,
       "frames[1] is 9"},
      {"four",
       {kNone, kCpca, v1::ALIGNMENT_PCA, kNone},
       {},
       {},
       0,
       "at most 3"},
      {"align disagrees", {kCpca, kNone}, kNone, {}, 0, "first frame"},
      {"values", {}, {}, static_cast<v1::Values>(5), 0, "values is 5"},
      {"poses", {kNone, kCpca}, {}, {}, 24, "single frame"},
  };
  for (const Case& c : cases) {
    grpc::ClientContext ctx;
    v1::DescribeRequest request;
    *request.mutable_mesh() = Obj(testing::Box({1, 2, 3}));
    for (v1::Alignment a : c.frames) request.mutable_params()->add_frames(a);
    request.mutable_params()->set_align(c.align);
    request.mutable_params()->set_values(c.values);
    request.set_poses(c.poses);
    v1::DescribeResponse response;
    grpc::Status status = stub_->Describe(&ctx, request, &response);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT)
        << c.name;
    EXPECT_THAT(status.error_message(), HasSubstr(c.reason)) << c.name;
  }
  v1::DescribeResponse response;
  grpc::Status status = Describe(Obj(testing::Box({1, 2, 3})), &response);
  EXPECT_TRUE(status.ok()) << status.error_message();
}

TEST_F(ExtractorServiceTest, BadPoseCountIsInvalidArgumentAndServiceServes) {
  for (uint32_t bad : {2u, 23u, 25u, 47u, 49u, 4000000000u}) {
    grpc::ClientContext ctx;
    v1::DescribeRequest request;
    *request.mutable_mesh() = Obj(testing::Box({1, 2, 3}));
    request.set_poses(bad);
    v1::DescribeResponse response;
    grpc::Status status = stub_->Describe(&ctx, request, &response);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << bad;
    EXPECT_THAT(status.error_message(), HasSubstr("0, 1, 24 or 48")) << bad;
  }
  // poses 1 is the plain record alone.
  grpc::ClientContext ctx;
  v1::DescribeRequest request;
  *request.mutable_mesh() = Obj(testing::Box({1, 2, 3}));
  request.set_poses(1);
  v1::DescribeResponse response;
  grpc::Status status = stub_->Describe(&ctx, request, &response);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(response.poses_size(), 0);
  EXPECT_EQ(response.record().local_size(), 468);
}

// A baseline through the service: its version, its size, its key, G only,
// its metric, and BaselineRecordVector of DescribeBaseline's feature on the
// same OBJ bytes (d2: the feature; shell, spider: z = Lᵀx), bit for bit.
TEST_F(ExtractorServiceTest, BaselineDescriptorsComeThroughTheRegistry) {
  const v1::MeshData data = Obj(testing::AsymmetricBlob(2));
  absl::StatusOr<Mesh> read = ReadMesh(data.data(), {.filename = "mesh.obj"});
  ASSERT_TRUE(read.ok()) << read.status();
  struct Case {
    const char* kind;
    v1::Alignment align;
    const char* version;
    int size;
    bool keyed_align;
    v1::Metric metric;
  };
  for (const Case& c : {Case{"d2", v1::ALIGNMENT_UNSPECIFIED, "radish-d2/1", 64,
                             false, v1::METRIC_UNSPECIFIED},
                        Case{"shell", v1::ALIGNMENT_CPCA, "radish-shell/2", 120,
                             false, v1::METRIC_L2},
                        Case{"sector", v1::ALIGNMENT_NONE, "radish-sector/2",
                             120, false, v1::METRIC_L2},
                        Case{"spider", v1::ALIGNMENT_CPCA, "radish-spider/2",
                             120, true, v1::METRIC_L2}}) {
    grpc::ClientContext ctx;
    v1::DescribeRequest request;
    *request.mutable_mesh() = data;
    request.set_descriptor_kind(c.kind);
    request.mutable_params()->set_align(c.align);
    // The hybrid's parameters are ignored, as a client profile sends them.
    request.mutable_params()->set_grid(2);
    request.mutable_params()->add_frames(v1::ALIGNMENT_NONE);
    request.mutable_params()->add_frames(v1::ALIGNMENT_CPCA);
    v1::DescribeResponse response;
    grpc::Status status = stub_->Describe(&ctx, request, &response);
    ASSERT_TRUE(status.ok()) << c.kind << ": " << status.error_message();
    const v1::Descriptor& d = response.record();
    EXPECT_EQ(d.version(), c.version);
    EXPECT_EQ(d.metric(), c.metric) << c.kind;
    ASSERT_EQ(d.global_size(), c.size) << c.kind;
    EXPECT_EQ(d.local_size(), 0) << c.kind;
    EXPECT_EQ(d.params_key().find("align=cpca") != std::string::npos,
              c.keyed_align)
        << d.params_key();
    EXPECT_EQ(d.facts().triangles(), read->triangles.size());
    BaselineOptions options;
    options.align = c.keyed_align ? Alignment::kCpca : Alignment::kNone;
    absl::StatusOr<std::vector<float>> want =
        DescribeBaseline(c.kind, *read, options);
    ASSERT_TRUE(want.ok()) << want.status();
    absl::StatusOr<std::vector<float>> stored =
        BaselineRecordVector(c.kind, *want);
    ASSERT_TRUE(stored.ok()) << stored.status();
    EXPECT_EQ(std::vector<float>(d.global().begin(), d.global().end()), *stored)
        << c.kind;
  }
}

TEST_F(ExtractorServiceTest, UnknownKindsAndBaselinePosesAreInvalidArgument) {
  auto call = [&](const std::string& kind, uint32_t poses) {
    grpc::ClientContext ctx;
    v1::DescribeRequest request;
    *request.mutable_mesh() = Obj(testing::AsymmetricBlob(1));
    request.set_descriptor_kind(kind);
    request.set_poses(poses);
    v1::DescribeResponse response;
    return stub_->Describe(&ctx, request, &response);
  };
  grpc::Status status = call("lightfield", 0);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("\"lightfield\""));
  EXPECT_THAT(status.error_message(),
              HasSubstr("hybrid, d2, shell, sector, spider"));
  status = call("sector", 24);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("sector"));
  EXPECT_THAT(status.error_message(), HasSubstr("no pose variants"));
  // The hybrid, by name or by default, still has them; the service serves.
  EXPECT_TRUE(call("hybrid", 24).ok());
  EXPECT_TRUE(call("", 0).ok());

  // On a stream, a bad kind is that item's error and the rest go on.
  grpc::ClientContext ctx;
  auto stream = stub_->DescribeStream(&ctx);
  for (const char* kind : {"d2", "nope", "shell"}) {
    v1::DescribeStreamRequest request;
    request.set_tag(kind);
    *request.mutable_mesh() = Obj(testing::AsymmetricBlob(1));
    request.set_descriptor_kind(kind);
    ASSERT_TRUE(stream->Write(request));
  }
  stream->WritesDone();
  v1::DescribeStreamResponse response;
  std::map<std::string, std::string> got;
  while (stream->Read(&response)) {
    got[response.tag()] =
        response.has_error()
            ? "error " + std::to_string(response.error().code())
            : response.record().version();
  }
  EXPECT_TRUE(stream->Finish().ok());
  const std::map<std::string, std::string> want = {
      {"d2", "radish-d2/1"},
      {"nope", "error " + std::to_string(grpc::StatusCode::INVALID_ARGUMENT)},
      {"shell", "radish-shell/2"}};
  EXPECT_EQ(got, want);
}

TEST_F(ExtractorServiceTest, StreamItemsCarryTheirPoses) {
  grpc::ClientContext ctx;
  auto stream = stub_->DescribeStream(&ctx);
  const std::map<std::string, uint32_t> poses = {
      {"none", 0}, {"rotations", 24}, {"all", 48}, {"bad", 5}};
  for (const auto& [tag, count] : poses) {
    v1::DescribeStreamRequest request;
    request.set_tag(tag);
    *request.mutable_mesh() = Obj(testing::AsymmetricBlob(1));
    request.set_poses(count);
    ASSERT_TRUE(stream->Write(request));
  }
  stream->WritesDone();
  v1::DescribeStreamResponse response;
  std::map<std::string, int> got;
  while (stream->Read(&response)) {
    if (response.tag() == "bad") {
      ASSERT_TRUE(response.has_error());
      EXPECT_EQ(response.error().code(), grpc::StatusCode::INVALID_ARGUMENT);
      EXPECT_EQ(response.poses_size(), 0);
      got[response.tag()] = -1;
      continue;
    }
    ASSERT_TRUE(response.has_record()) << response.error().message();
    if (response.poses_size() > 0) {
      EXPECT_EQ(Bytes(response.poses(0)), Bytes(response.record()));
    }
    got[response.tag()] = response.poses_size();
  }
  grpc::Status status = stream->Finish();
  EXPECT_TRUE(status.ok()) << status.error_message();
  const std::map<std::string, int> want = {
      {"none", 0}, {"rotations", 24}, {"all", 48}, {"bad", -1}};
  EXPECT_EQ(got, want);
}

TEST_F(ExtractorServiceTest, StreamAnswersEveryItemWithItsTag) {
  grpc::ClientContext ctx;
  auto stream = stub_->DescribeStream(&ctx);
  const int kItems = 12;
  std::map<std::string, bool> expect_ok;
  for (int i = 0; i < kItems; ++i) {
    v1::DescribeStreamRequest request;
    request.set_tag("item-" + std::to_string(i));
    if (i % 3 == 1) {
      request.mutable_mesh()->set_data("not a mesh");
      request.mutable_mesh()->set_filename("bad.off");
      expect_ok[request.tag()] = false;
    } else {
      *request.mutable_mesh() = Obj(testing::Box({1.0 + i, 1, 0.5}));
      expect_ok[request.tag()] = true;
    }
    ASSERT_TRUE(stream->Write(request));
  }
  stream->WritesDone();
  v1::DescribeStreamResponse response;
  std::map<std::string, bool> got_ok;
  while (stream->Read(&response)) {
    EXPECT_EQ(got_ok.count(response.tag()), 0u)
        << "duplicate " << response.tag();
    got_ok[response.tag()] = response.has_record();
    if (response.has_error()) {
      EXPECT_EQ(response.error().code(), grpc::StatusCode::INVALID_ARGUMENT);
      EXPECT_FALSE(response.error().message().empty());
    } else {
      EXPECT_EQ(response.record().local_size(), 468);
    }
  }
  grpc::Status status = stream->Finish();
  EXPECT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(got_ok, expect_ok);
}

TEST_F(ExtractorServiceTest, ManyConcurrentStreamsAndCalls) {
  std::vector<std::thread> clients;
  std::atomic<int> ok{0};
  for (int c = 0; c < 6; ++c) {
    clients.emplace_back([&, c] {
      grpc::ClientContext ctx;
      auto stream = stub_->DescribeStream(&ctx);
      for (int i = 0; i < 5; ++i) {
        v1::DescribeStreamRequest request;
        request.set_tag(std::to_string(c * 100 + i));
        *request.mutable_mesh() = Obj(testing::Icosphere(1, 1.0 + c));
        if (!stream->Write(request)) return;
      }
      stream->WritesDone();
      v1::DescribeStreamResponse response;
      while (stream->Read(&response))
        if (response.has_record()) ++ok;
      stream->Finish();
    });
  }
  for (auto& t : clients) t.join();
  EXPECT_EQ(ok.load(), 30);
}

TEST_F(ExtractorServiceTest, RenderViewsGivesThirteenPngs) {
  grpc::ClientContext ctx;
  v1::RenderViewsRequest request;
  *request.mutable_mesh() = Obj(testing::Torus(1, 0.3, 24, 12));
  request.mutable_params()->set_image_size(64);
  v1::RenderViewsResponse response;
  grpc::Status status = stub_->RenderViews(&ctx, request, &response);
  ASSERT_TRUE(status.ok()) << status.error_message();
  ASSERT_EQ(response.views_size(), 13);
  for (int i = 0; i < 13; ++i) {
    EXPECT_EQ(response.views(i).index(), static_cast<uint32_t>(i));
    EXPECT_EQ(response.views(i).png().substr(1, 3), "PNG");
    EXPECT_FALSE(response.views(i).name().empty());
  }
  EXPECT_EQ(response.params().image_size(), 64u);
}

TEST_F(ExtractorServiceTest, RenderThumbnailIsTheLibrarysPng) {
  const v1::MeshData obj = Obj(testing::Torus(1, 0.3, 24, 12));
  grpc::ClientContext ctx;
  v1::RenderThumbnailRequest request;
  *request.mutable_mesh() = obj;  // size 0: the default
  v1::RenderThumbnailResponse response;
  grpc::Status status = stub_->RenderThumbnail(&ctx, request, &response);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(response.width(), 256u);
  EXPECT_EQ(response.height(), 256u);
  // The service reads the OBJ text, so compare against the same round trip.
  absl::StatusOr<Mesh> mesh = ReadMesh(obj.data(), {.filename = "mesh.obj"});
  ASSERT_TRUE(mesh.ok()) << mesh.status();
  absl::StatusOr<std::string> local = RenderThumbnailPng(*mesh, {});
  ASSERT_TRUE(local.ok()) << local.status();
  EXPECT_EQ(response.png(), *local);
}

TEST_F(ExtractorServiceTest, RenderThumbnailHonoursSizeAndRefusesOthers) {
  const v1::MeshData box = Obj(testing::Box({1, 2, 3}));
  auto call = [&](uint32_t size, v1::RenderThumbnailResponse* response) {
    grpc::ClientContext ctx;
    v1::RenderThumbnailRequest request;
    *request.mutable_mesh() = box;
    request.set_size(size);
    return stub_->RenderThumbnail(&ctx, request, response);
  };
  for (uint32_t size : {16u, 90u, 1024u}) {
    v1::RenderThumbnailResponse response;
    grpc::Status status = call(size, &response);
    ASSERT_TRUE(status.ok()) << status.error_message();
    EXPECT_EQ(response.width(), size);
    absl::StatusOr<testing::RgbImage> image =
        testing::DecodePngRgb(response.png());
    ASSERT_TRUE(image.ok()) << image.status();
    EXPECT_EQ(image->width, static_cast<int>(size));
    EXPECT_EQ(image->height, static_cast<int>(size));
  }
  for (uint32_t size : {1u, 15u, 1025u, 1u << 31}) {
    v1::RenderThumbnailResponse response;
    grpc::Status status = call(size, &response);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << size;
    EXPECT_THAT(status.error_message(), HasSubstr("thumbnail size"));
    EXPECT_TRUE(response.png().empty());
  }
}

TEST_F(ExtractorServiceTest,
       RenderThumbnailOfABadMeshIsInvalidArgumentAndServiceServes) {
  const std::map<std::string, std::string> bad = {
      {"empty.obj", ""},
      {"garbage.stl", std::string("\x01\x02\xff\xfe garbage \x00\x13", 16)},
      {"nan.obj", "v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n"},
      {"range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"},
      {"same.obj", "v 1 1 1\nv 1 1 1\nv 1 1 1\nf 1 2 3\n"},
      {"big.obj", std::string(2 << 20, ' ')},  // over the 1 MiB limit here
  };
  for (const auto& [name, bytes] : bad) {
    grpc::ClientContext ctx;
    v1::RenderThumbnailRequest request;
    request.mutable_mesh()->set_data(bytes);
    request.mutable_mesh()->set_filename(name);
    v1::RenderThumbnailResponse response;
    grpc::Status status = stub_->RenderThumbnail(&ctx, request, &response);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << name;
    EXPECT_THAT(status.error_message(), HasSubstr(name)) << name;
  }
  grpc::ClientContext ctx;
  v1::RenderThumbnailRequest request;
  *request.mutable_mesh() = Obj(testing::Icosphere(1));
  v1::RenderThumbnailResponse response;
  grpc::Status status = stub_->RenderThumbnail(&ctx, request, &response);
  EXPECT_TRUE(status.ok()) << status.error_message();
  v1::DescribeResponse described;
  EXPECT_TRUE(Describe(Obj(testing::Icosphere(1)), &described).ok());
}

TEST_F(ExtractorServiceTest, ExpiredDeadlineIsHonoured) {
  v1::DescribeResponse response;
  grpc::Status status = Describe(Obj(testing::Icosphere(3)), &response,
                                 std::chrono::milliseconds(0));
  EXPECT_EQ(status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
  status = Describe(Obj(testing::Icosphere(1)), &response);
  EXPECT_TRUE(status.ok());
}

TEST_F(ExtractorServiceTest, FullQueueGivesResourceExhausted) {
  Stop();
  Start(/*workers=*/1, /*queue_depth=*/1);
  // Many slow calls at once: one runs, one waits, the rest are refused.
  const v1::MeshData mesh = Obj(testing::Icosphere(5));
  std::vector<std::thread> clients;
  std::atomic<int> ok{0}, exhausted{0};
  for (int i = 0; i < 8; ++i) {
    clients.emplace_back([&] {
      v1::DescribeResponse response;
      grpc::Status s = Describe(mesh, &response);
      if (s.ok()) ++ok;
      if (s.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED) {
        EXPECT_THAT(s.error_message(), HasSubstr("queue"));
        ++exhausted;
      }
    });
  }
  for (auto& t : clients) t.join();
  EXPECT_GE(ok.load(), 1);
  EXPECT_GE(exhausted.load(), 1);
  EXPECT_EQ(ok.load() + exhausted.load(), 8);
}

TEST_F(ExtractorServiceTest, HealthServiceReportsServing) {
  auto health = server_->GetHealthCheckService();
  ASSERT_NE(health, nullptr);
  health->SetServingStatus(true);
  absl::StatusOr<int> status = testing::HealthCheck(channel_);
  ASSERT_TRUE(status.ok()) << status.status();
  EXPECT_EQ(*status, 1);  // SERVING
  health->SetServingStatus(false);
  status = testing::HealthCheck(channel_);
  ASSERT_TRUE(status.ok()) << status.status();
  EXPECT_EQ(*status, 2);  // NOT_SERVING
}

}  // namespace
}  // namespace radish
