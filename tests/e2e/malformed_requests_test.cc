// Malformed protobuf fields through the real gRPC path: radish-extractor and
// radish-index run as child processes on free loopback ports, and every bad
// request must get its precise status code, leave the service serving (a
// valid call right after it succeeds) and store nothing. The in-process
// service tests cover the common cases; these are the rest, over the wire.
#include <grpcpp/grpcpp.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "radish/v1/extractor.grpc.pb.h"
#include "radish/v1/index.grpc.pb.h"
#include "tests/services/index/index_test_util.h"
#include "tests/testing/grpc_health.h"
#include "tests/testing/mesh_factory.h"
#include "tests/testing/mesh_writers.h"
#include "tests/testing/subprocess.h"

namespace radish {
namespace {

using ::testing::HasSubstr;

constexpr uint32_t kHuge = 1'000'000'000;

// A channel whose reconnect backoff is short: the first health checks race
// the child's start-up.
std::shared_ptr<grpc::Channel> FastChannel(const std::string& addr) {
  grpc::ChannelArguments args;
  args.SetInt(GRPC_ARG_INITIAL_RECONNECT_BACKOFF_MS, 50);
  args.SetInt(GRPC_ARG_MIN_RECONNECT_BACKOFF_MS, 50);
  args.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS, 100);
  return grpc::CreateCustomChannel(addr, grpc::InsecureChannelCredentials(),
                                   args);
}

bool WaitHealthy(const std::shared_ptr<grpc::Channel>& channel) {
  for (int i = 0; i < 300; ++i) {
    absl::StatusOr<int> s =
        testing::HealthCheck(channel, std::chrono::milliseconds(200));
    if (s.ok() && *s == 1) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

void WithDeadline(grpc::ClientContext* ctx) {
  ctx->set_deadline(std::chrono::system_clock::now() +
                    std::chrono::seconds(60));
}

// Both services, started once for the whole suite.
class MalformedRequestsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // One folder per process: CTest runs each test as its own process, in
    // parallel, and one's TearDownTestSuite must not delete another's data.
    root_ = new std::string(::testing::TempDir() + "/malformed_requests_" +
                            std::to_string(getpid()));
    std::filesystem::remove_all(*root_);
    std::filesystem::create_directories(*root_);
    const std::string extractor_addr =
        absl::StrCat("127.0.0.1:", testing::FreeLoopbackPort());
    const std::string index_addr =
        absl::StrCat("127.0.0.1:", testing::FreeLoopbackPort());
    extractor_process_ = new testing::Subprocess(
        {RADISH_EXTRACTOR_BIN, "--listen=" + extractor_addr, "--workers=1",
         "--renderer=cpu", "--metrics_listen=", "--max_mesh_bytes=1048576",
         // spec's record: the smallest, and what these cases are sized by.
         "--profile=paper"},
        *root_ + "/extractor.log");
    index_process_ = new testing::Subprocess(
        {RADISH_INDEX_BIN, "--listen=" + index_addr,
         "--data=" + *root_ + "/data", "--workers=1", "--max_k=1000"},
        *root_ + "/index.log");
    extractor_channel_ =
        new std::shared_ptr<grpc::Channel>(FastChannel(extractor_addr));
    index_channel_ =
        new std::shared_ptr<grpc::Channel>(FastChannel(index_addr));
  }

  static void TearDownTestSuite() {
    delete extractor_process_;  // SIGKILLs a child still running
    delete index_process_;
    delete extractor_channel_;
    delete index_channel_;
    std::filesystem::remove_all(*root_);
    delete root_;
  }

  void SetUp() override {
    ASSERT_TRUE(WaitHealthy(*extractor_channel_))
        << "radish-extractor is not serving; see " << *root_;
    ASSERT_TRUE(WaitHealthy(*index_channel_))
        << "radish-index is not serving; see " << *root_;
    extractor_ = v1::Extractor::NewStub(*extractor_channel_);
    index_ = v1::Index::NewStub(*index_channel_);
  }

  // A small valid mesh for the extractor.
  static v1::MeshData GoodMesh() {
    v1::MeshData m;
    m.set_data(testing::WriteObj(testing::Box({1, 2, 3})));
    m.set_filename("box.obj");
    return m;
  }

  grpc::Status Describe(const v1::DescribeRequest& request,
                        v1::DescribeResponse* response = nullptr) {
    grpc::ClientContext ctx;
    WithDeadline(&ctx);
    v1::DescribeResponse ignored;
    return extractor_->Describe(&ctx, request, response ? response : &ignored);
  }

  grpc::Status RenderViews(const v1::RenderViewsRequest& request) {
    grpc::ClientContext ctx;
    WithDeadline(&ctx);
    v1::RenderViewsResponse response;
    return extractor_->RenderViews(&ctx, request, &response);
  }

  // The extractor still describes a good mesh.
  void ExpectExtractorServes() {
    v1::DescribeRequest good;
    *good.mutable_mesh() = GoodMesh();
    good.mutable_params()->set_image_size(32);
    v1::DescribeResponse response;
    grpc::Status s = Describe(good, &response);
    EXPECT_TRUE(s.ok()) << s.error_message();
    EXPECT_EQ(response.record().local_size(), 468);
  }

  uint64_t Count() {
    grpc::ClientContext ctx;
    WithDeadline(&ctx);
    v1::StatsResponse stats;
    grpc::Status s = index_->Stats(&ctx, {}, &stats);
    EXPECT_TRUE(s.ok()) << s.error_message();
    return stats.count();
  }

  double MaxGlobal() {
    grpc::ClientContext ctx;
    WithDeadline(&ctx);
    v1::StatsResponse stats;
    grpc::Status s = index_->Stats(&ctx, {}, &stats);
    EXPECT_TRUE(s.ok()) << s.error_message();
    return stats.max_global();
  }

  grpc::Status Search(const v1::SearchRequest& request,
                      std::vector<v1::SearchResult>* results = nullptr) {
    std::vector<v1::SearchResponse> messages;
    grpc::Status s = testing::SearchStream(index_.get(), request, &messages);
    if (results != nullptr) {
      for (const v1::SearchResponse& m : messages) {
        results->insert(results->end(), m.results().begin(), m.results().end());
      }
    }
    return s;
  }

  grpc::StatusCode GetCode(const std::string& id) {
    grpc::ClientContext ctx;
    WithDeadline(&ctx);
    v1::GetRequest get;
    get.set_id(id);
    v1::GetResponse got;
    return index_->Get(&ctx, get, &got).error_code();
  }

  // The index still answers a valid search with every stored item (at most
  // k), and holds `count` items.
  void ExpectIndexServes(uint64_t count) {
    EXPECT_EQ(Count(), count);
    if (count == 0) return;
    std::mt19937 rng(99);
    v1::SearchRequest good;
    good.set_k(1000);
    *good.mutable_record() = testing::RandomDescriptor(rng);
    std::vector<v1::SearchResult> results;
    grpc::Status s = Search(good, &results);
    EXPECT_TRUE(s.ok()) << s.error_message();
    EXPECT_EQ(results.size(), count);
  }

  // Inserts "seed_0".."seed_{n-1}" once for the suite; returns the count.
  uint64_t EnsureSeeded() {
    constexpr int kSeeds = 8;
    if (GetCode("seed_0") == grpc::StatusCode::OK) return Count();
    std::mt19937 rng(1);
    std::vector<v1::InsertRequest> requests;
    for (int i = 0; i < kSeeds; ++i) {
      requests.push_back(testing::InsertOf(absl::StrCat("seed_", i),
                                           testing::RandomDescriptor(rng)));
    }
    std::vector<v1::InsertResponse> responses;
    grpc::Status s = testing::InsertStream(index_.get(), requests, &responses);
    EXPECT_TRUE(s.ok()) << s.error_message();
    for (const v1::InsertResponse& r : responses) {
      EXPECT_FALSE(r.has_error()) << r.error().message();
    }
    return Count();
  }

  static std::string* root_;
  static testing::Subprocess* extractor_process_;
  static testing::Subprocess* index_process_;
  static std::shared_ptr<grpc::Channel>* extractor_channel_;
  static std::shared_ptr<grpc::Channel>* index_channel_;

  std::unique_ptr<v1::Extractor::Stub> extractor_;
  std::unique_ptr<v1::Index::Stub> index_;
};

std::string* MalformedRequestsTest::root_ = nullptr;
testing::Subprocess* MalformedRequestsTest::extractor_process_ = nullptr;
testing::Subprocess* MalformedRequestsTest::index_process_ = nullptr;
std::shared_ptr<grpc::Channel>* MalformedRequestsTest::extractor_channel_ =
    nullptr;
std::shared_ptr<grpc::Channel>* MalformedRequestsTest::index_channel_ = nullptr;

// --- Extractor ---------------------------------------------------------------

TEST_F(MalformedRequestsTest, ExtractorRefusesBadMeshFields) {
  struct Case {
    const char* name;
    v1::MeshData mesh;
    const char* reason;
  };
  std::vector<Case> cases;
  cases.push_back({"no mesh message at all", {}, "empty"});
  {
    v1::MeshData m;
    m.set_format_hint("obj");
    cases.push_back({"empty bytes with a hint", m, "empty"});
  }
  {
    v1::MeshData m = GoodMesh();
    m.set_format_hint("step");
    cases.push_back({"unknown format hint", m, "unknown format hint \"step\""});
  }
  {
    v1::MeshData m = GoodMesh();
    m.clear_filename();
    m.set_data("this is not a mesh\n");
    cases.push_back({"unknown content, no name", m, "cannot tell the format"});
  }
  {
    v1::MeshData m = GoodMesh();
    m.set_filename("model.fbx");
    m.set_data("this is not a mesh\n");
    cases.push_back({"unknown extension", m, ".fbx"});
  }
  {
    v1::MeshData m;
    m.set_format_hint("stl");
    m.set_data(std::string(84, '\0') + "\xff\xff\xff\xff");
    cases.push_back({"binary STL announcing 4 billion facets", m, "STL"});
  }
  {
    v1::MeshData m;
    m.set_format_hint("off");
    m.set_data("OFF\n4000000000 4000000000 0\n0 0 0\n");
    cases.push_back({"OFF announcing 4 billion faces", m, "limit"});
  }
  {
    v1::MeshData m;
    m.set_format_hint("ply");
    m.set_data(
        "ply\nformat binary_little_endian 1.0\nelement vertex 3\n"
        "property float x\nproperty float y\nproperty float z\n"
        "element face 1\nproperty list uchar int vertex_indices\n"
        "end_header\n");
    cases.push_back({"PLY header without data", m, "PLY"});
  }
  {
    v1::MeshData m;
    m.set_format_hint("obj");
    m.set_data(std::string((1 << 20) + 1, '#'));
    cases.push_back({"one byte over --max_mesh_bytes", m, "limit"});
  }
  {
    v1::MeshData m;
    m.set_filename("line.obj");
    m.set_data("v 0 0 0\nv 1 1 1\nv 2 2 2\nf 1 2 3\nf 3 2 1\n");
    cases.push_back(
        {"every face of zero area", m, "all 2 triangles have zero area"});
  }
  for (const Case& c : cases) {
    v1::DescribeRequest request;
    *request.mutable_mesh() = c.mesh;
    grpc::Status s = Describe(request);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << c.name;
    EXPECT_THAT(s.error_message(), HasSubstr(c.reason)) << c.name;
    ExpectExtractorServes();
  }
}

TEST_F(MalformedRequestsTest, ExtractorRefusesAbsurdParams) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Case {
    const char* name;
    v1::DescriptorParams params;
    const char* field;
  };
  std::vector<Case> cases;
  auto add = [&](const char* name, const char* field, auto set) {
    v1::DescriptorParams p;
    set(p);
    cases.push_back({name, p, field});
  };
  add("image size 1", "image_size", [](auto& p) { p.set_image_size(1); });
  add("image size 15", "image_size", [](auto& p) { p.set_image_size(15); });
  add("image size 1e9", "image_size", [](auto& p) { p.set_image_size(kHuge); });
  add("image size 2^32-1", "image_size",
      [](auto& p) { p.set_image_size(UINT32_MAX); });
  add("grid 17", "grid", [](auto& p) { p.set_grid(17); });
  add("grid 1e9", "grid", [](auto& p) { p.set_grid(kHuge); });
  add("grid 2^32-1", "grid", [](auto& p) { p.set_grid(UINT32_MAX); });
  add("bin 7 degrees", "bin_degrees", [](auto& p) { p.set_bin_degrees(7); });
  add("bin -30 degrees", "bin_degrees",
      [](auto& p) { p.set_bin_degrees(-30); });
  add("bin NaN", "bin_degrees", [&](auto& p) { p.set_bin_degrees(nan); });
  add("bin 0.5 degrees", "bin_degrees",
      [](auto& p) { p.set_bin_degrees(0.5); });
  add("gray offset 1", "gray_offset", [](auto& p) { p.set_gray_offset(1); });
  add("gray offset NaN", "gray_offset",
      [&](auto& p) { p.set_gray_offset(nan); });
  add("gray offset -0.1", "gray_offset",
      [](auto& p) { p.set_gray_offset(-0.1); });
  add("12 views", "views", [](auto& p) { p.set_views(12); });
  add("alignment 42", "align",
      [](auto& p) { p.set_align(static_cast<v1::Alignment>(42)); });
  for (const Case& c : cases) {
    v1::DescribeRequest request;
    *request.mutable_mesh() = GoodMesh();
    *request.mutable_params() = c.params;
    grpc::Status s = Describe(request);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << c.name;
    EXPECT_THAT(s.error_message(), HasSubstr(c.field)) << c.name;
    // RenderViews validates the same way before it allocates an image.
    v1::RenderViewsRequest render;
    *render.mutable_mesh() = GoodMesh();
    *render.mutable_params() = c.params;
    s = RenderViews(render);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << c.name;
    EXPECT_THAT(s.error_message(), HasSubstr(c.field)) << c.name;
    ExpectExtractorServes();
  }
}

// Presence tells "the server's default" from a value: unset fields take
// the defaults, and a field set to 0 is 0, refused where 0 is out of range.
TEST_F(MalformedRequestsTest, UnsetParamsAreTheDefaultsAndZeroIsAValue) {
  v1::DescribeRequest request;
  *request.mutable_mesh() = GoodMesh();
  v1::DescribeResponse response;
  grpc::Status s = Describe(request, &response);
  ASSERT_TRUE(s.ok()) << s.error_message();
  EXPECT_EQ(response.record().params().image_size(), 256u);
  EXPECT_EQ(response.record().params().grid(), 3u);
  EXPECT_EQ(response.record().params().bin_degrees(), 30);
  EXPECT_EQ(response.record().global_size(), 72);
  for (const char* field : {"image_size", "grid", "bin_degrees"}) {
    v1::DescribeRequest zero = request;
    v1::DescriptorParams* p = zero.mutable_params();
    if (std::string(field) == "image_size") p->set_image_size(0);
    if (std::string(field) == "grid") p->set_grid(0);
    if (std::string(field) == "bin_degrees") p->set_bin_degrees(0);
    s = Describe(zero, &response);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << field;
    EXPECT_THAT(s.error_message(), HasSubstr(field));
  }
  ExpectExtractorServes();
}

TEST_F(MalformedRequestsTest, ExtractorStreamAnswersBadItemsAndGoesOn) {
  grpc::ClientContext ctx;
  WithDeadline(&ctx);
  auto stream = extractor_->DescribeStream(&ctx);
  std::vector<v1::DescribeStreamRequest> requests(5);
  requests[0].set_tag("empty");
  requests[0].mutable_mesh()->set_format_hint("obj");
  requests[1].set_tag("hint");
  *requests[1].mutable_mesh() = GoodMesh();
  requests[1].mutable_mesh()->set_format_hint("step");
  requests[2].set_tag("width");
  *requests[2].mutable_mesh() = GoodMesh();
  requests[2].mutable_params()->set_image_size(kHuge);
  requests[3].set_tag("bin");
  *requests[3].mutable_mesh() = GoodMesh();
  requests[3].mutable_params()->set_bin_degrees(7);
  requests[4].set_tag("good");
  *requests[4].mutable_mesh() = GoodMesh();
  requests[4].mutable_params()->set_image_size(32);
  for (const auto& r : requests) ASSERT_TRUE(stream->Write(r));
  stream->WritesDone();
  std::map<std::string, v1::DescribeStreamResponse> by_tag;
  v1::DescribeStreamResponse response;
  while (stream->Read(&response)) by_tag[response.tag()] = response;
  grpc::Status s = stream->Finish();
  ASSERT_TRUE(s.ok()) << s.error_message();
  ASSERT_EQ(by_tag.size(), requests.size());
  for (const char* tag : {"empty", "hint", "width", "bin"}) {
    ASSERT_TRUE(by_tag[tag].has_error()) << tag;
    EXPECT_EQ(by_tag[tag].error().code(), grpc::StatusCode::INVALID_ARGUMENT)
        << tag;
  }
  EXPECT_THAT(by_tag["hint"].error().message(), HasSubstr("step"));
  EXPECT_THAT(by_tag["width"].error().message(), HasSubstr("image_size"));
  EXPECT_THAT(by_tag["bin"].error().message(), HasSubstr("bin_degrees"));
  ASSERT_TRUE(by_tag["good"].has_record()) << by_tag["good"].error().message();
  EXPECT_EQ(by_tag["good"].record().local_size(), 468);
  ExpectExtractorServes();
}

// --- Index -------------------------------------------------------------------

TEST_F(MalformedRequestsTest, IndexInsertRefusesBadRecordsAndStoresNothing) {
  const uint64_t before = EnsureSeeded();
  std::mt19937 rng(2);
  auto item = [&](const std::string& id) {
    return testing::InsertOf(id, testing::RandomDescriptor(rng));
  };
  std::vector<v1::InsertRequest> requests;
  std::vector<const char*> reasons;
  auto add = [&](v1::InsertRequest r, const char* reason) {
    requests.push_back(std::move(r));
    reasons.push_back(reason);
  };
  {
    v1::InsertRequest r = item("long_g");
    r.mutable_record()->add_global(0.5f);
    add(r, "73 global");
  }
  {
    v1::InsertRequest r = item("short_l");
    r.mutable_record()->mutable_local()->RemoveLast();
    add(r, "467 local");
  }
  {
    v1::InsertRequest r = item("no_vectors");
    r.mutable_record()->clear_global();
    r.mutable_record()->clear_local();
    add(r, "0 global");
  }
  {
    v1::InsertRequest r = item("nan_g");
    r.mutable_record()->set_global(0, std::nanf(""));
    add(r, "G[0]");
  }
  {
    v1::InsertRequest r = item("ninf_l");
    r.mutable_record()->set_local(467, -std::numeric_limits<float>::infinity());
    add(r, "L[467]");
  }
  {
    // No extractor makes these (value_bounds.h); stored, 3e38 would set M_g.
    v1::InsertRequest r = item("huge_g");
    r.mutable_record()->set_global(3, 3e38f);
    add(r, "G[3] is 3e+38, outside [0, 1.05]");
  }
  {
    v1::InsertRequest r = item("negative_l");
    r.mutable_record()->set_local(40, -0.5f);
    add(r, "L[40] is -0.5, outside [0, ");
  }
  {
    v1::InsertRequest r = item("bin7");
    r.mutable_record()->mutable_params()->set_bin_degrees(7);
    add(r, "bin_degrees");
  }
  {
    v1::InsertRequest r = item("grid_huge");
    r.mutable_record()->mutable_params()->set_grid(kHuge);
    add(r, "grid");
  }
  {
    v1::InsertRequest r = item("width_huge");
    r.mutable_record()->mutable_params()->set_image_size(kHuge);
    add(r, "image_size");
  }
  {
    v1::InsertRequest r = item("views_12");
    r.mutable_record()->mutable_params()->set_views(12);
    add(r, "views");
  }
  {
    v1::InsertRequest r = item("align_42");
    r.mutable_record()->mutable_params()->set_align(
        static_cast<v1::Alignment>(42));
    add(r, "align");
  }
  add(item(""), "empty id");
  add(item("twice"), "");  // stored: the first of a pair
  add(item("twice"), "already sent");
  {
    v1::InsertRequest r;
    r.set_id("no_record");
    add(r, "");
  }
  const double max_global = MaxGlobal();
  std::vector<v1::InsertResponse> responses;
  grpc::Status s = testing::InsertStream(index_.get(), requests, &responses);
  ASSERT_TRUE(s.ok()) << s.error_message();
  ASSERT_EQ(responses.size(), requests.size());
  EXPECT_EQ(MaxGlobal(), max_global);
  for (size_t i = 0; i < requests.size(); ++i) {
    const std::string& id = requests[i].id();
    EXPECT_EQ(responses[i].id(), id);
    if (i == 13) {  // the first "twice"
      EXPECT_FALSE(responses[i].has_error()) << responses[i].error().message();
      continue;
    }
    ASSERT_TRUE(responses[i].has_error()) << "request " << i << " " << id;
    EXPECT_EQ(responses[i].error().code(), grpc::StatusCode::INVALID_ARGUMENT)
        << id << ": " << responses[i].error().message();
    EXPECT_THAT(responses[i].error().message(), HasSubstr(reasons[i])) << id;
    if (!id.empty() && id != "twice") {
      EXPECT_EQ(GetCode(id), grpc::StatusCode::NOT_FOUND) << id;
    }
  }
  ExpectIndexServes(before + 1);
  // Leave the seeded set as it was for the other tests.
  grpc::ClientContext ctx;
  WithDeadline(&ctx);
  v1::DeleteRequest del;
  del.add_ids("twice");
  v1::DeleteResponse deleted;
  ASSERT_TRUE(index_->Delete(&ctx, del, &deleted).ok());
  ExpectIndexServes(before);
}

TEST_F(MalformedRequestsTest, IndexSearchRefusesBadQueries) {
  const uint64_t before = EnsureSeeded();
  std::mt19937 rng(3);
  v1::SearchRequest base;
  base.set_k(5);
  *base.mutable_record() = testing::RandomDescriptor(rng);
  struct Case {
    const char* name;
    v1::SearchRequest request;
    grpc::StatusCode code;
    const char* reason;
  };
  std::vector<Case> cases;
  auto add = [&](const char* name, grpc::StatusCode code, const char* reason,
                 auto change) {
    v1::SearchRequest r = base;
    change(r);
    cases.push_back({name, r, code, reason});
  };
  const auto kInvalid = grpc::StatusCode::INVALID_ARGUMENT;
  add("k 0", kInvalid, "1..1000", [](auto& r) { r.set_k(0); });
  add("k max_k + 1", kInvalid, "1..1000", [](auto& r) { r.set_k(1001); });
  add("k 2^32-1", kInvalid, "1..1000", [](auto& r) { r.set_k(UINT32_MAX); });
  add("no query", kInvalid, "", [](auto& r) { r.clear_record(); });
  add("empty query id", kInvalid, "empty", [](auto& r) { r.set_id(""); });
  add("unknown query id", grpc::StatusCode::NOT_FOUND, "ghost",
      [](auto& r) { r.set_id("ghost"); });
  add("long G", kInvalid, "73 global",
      [](auto& r) { r.mutable_record()->add_global(0); });
  add("empty L", kInvalid, "0 local",
      [](auto& r) { r.mutable_record()->clear_local(); });
  add("NaN in L", kInvalid, "L[5]",
      [](auto& r) { r.mutable_record()->set_local(5, std::nanf("")); });
  add("Inf in G", kInvalid, "G[71]", [](auto& r) {
    r.mutable_record()->set_global(71, std::numeric_limits<float>::infinity());
  });
  add("3e38 in G", kInvalid, "G[2] is 3e+38, outside [0, 1.05]",
      [](auto& r) { r.mutable_record()->set_global(2, 3e38f); });
  add("negative L", kInvalid, "L[0] is -1, outside [0, 1.05]",
      [](auto& r) { r.mutable_record()->set_local(0, -1); });
  add("bin 7 degrees", kInvalid, "bin_degrees", [](auto& r) {
    r.mutable_record()->mutable_params()->set_bin_degrees(7);
  });
  add("normalisation 42", kInvalid, "normalisation",
      [](auto& r) { r.set_normalisation(static_cast<v1::Normalisation>(42)); });
  add("component -1", kInvalid, "component",
      [](auto& r) { r.set_component(static_cast<v1::Component>(-1)); });
  add("candidate factor 2^32-1", kInvalid, "candidate_factor",
      [](auto& r) { r.set_candidate_factor(UINT32_MAX); });
  for (const Case& c : cases) {
    grpc::Status s = Search(c.request);
    EXPECT_EQ(s.error_code(), c.code) << c.name << ": " << s.error_message();
    EXPECT_THAT(s.error_message(), HasSubstr(c.reason)) << c.name;
    ExpectIndexServes(before);
  }
}

TEST_F(MalformedRequestsTest, IndexGetAndDeleteRefuseBadIds) {
  const uint64_t before = EnsureSeeded();
  EXPECT_EQ(GetCode(""), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(GetCode(std::string("seed_0\0", 7)), grpc::StatusCode::NOT_FOUND);
  struct Case {
    const char* name;
    std::vector<std::string> ids;
    grpc::StatusCode code;
    const char* reason;
  };
  const std::vector<Case> cases = {
      {"no ids", {}, grpc::StatusCode::INVALID_ARGUMENT, "no ids"},
      {"an empty id",
       {"seed_1", ""},
       grpc::StatusCode::INVALID_ARGUMENT,
       "empty id"},
      {"a duplicate id",
       {"seed_1", "seed_2", "seed_1"},
       grpc::StatusCode::INVALID_ARGUMENT,
       "more than once"},
      {"an unknown id",
       {"seed_1", "ghost"},
       grpc::StatusCode::NOT_FOUND,
       "ghost"},
  };
  // Ids past the 4,096-byte limit are refused by every method, and no error
  // echoes a whole long id (a client refuses a status message over its
  // metadata limit, which a 5,000-byte id would pass once quoted twice).
  const std::string too_long(5000, 'x'), long_unknown(4000, 'y');
  for (const std::string& id : {too_long, long_unknown}) {
    const grpc::StatusCode want = id.size() > 4096
                                      ? grpc::StatusCode::INVALID_ARGUMENT
                                      : grpc::StatusCode::NOT_FOUND;
    grpc::ClientContext get_ctx;
    WithDeadline(&get_ctx);
    v1::GetRequest get;
    get.set_id(id);
    v1::GetResponse got;
    grpc::Status s = index_->Get(&get_ctx, get, &got);
    EXPECT_EQ(s.error_code(), want) << s.error_message();
    EXPECT_LT(s.error_message().size(), 300u) << s.error_message();
    EXPECT_THAT(s.error_message(),
                HasSubstr(absl::StrCat(id.size(), " bytes")));

    grpc::ClientContext del_ctx;
    WithDeadline(&del_ctx);
    v1::DeleteRequest del;
    del.add_ids(id);
    v1::DeleteResponse deleted;
    s = index_->Delete(&del_ctx, del, &deleted);
    EXPECT_EQ(s.error_code(), want) << s.error_message();
    EXPECT_LT(s.error_message().size(), 300u) << s.error_message();

    v1::SearchRequest search;
    search.set_k(3);
    search.set_id(id);
    s = Search(search);
    EXPECT_EQ(s.error_code(), want) << s.error_message();
    EXPECT_LT(s.error_message().size(), 300u) << s.error_message();
  }
  for (const Case& c : cases) {
    grpc::ClientContext ctx;
    WithDeadline(&ctx);
    v1::DeleteRequest del;
    for (const std::string& id : c.ids) del.add_ids(id);
    v1::DeleteResponse response;
    grpc::Status s = index_->Delete(&ctx, del, &response);
    EXPECT_EQ(s.error_code(), c.code) << c.name << ": " << s.error_message();
    EXPECT_THAT(s.error_message(), HasSubstr(c.reason)) << c.name;
    // All or nothing: the valid ids of the batch are still there.
    EXPECT_EQ(GetCode("seed_1"), grpc::StatusCode::OK) << c.name;
    ExpectIndexServes(before);
  }
}

}  // namespace
}  // namespace radish
