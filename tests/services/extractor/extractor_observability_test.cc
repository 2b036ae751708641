// The radish-extractor binary's observability: /metrics moves by exactly the
// calls made, per method and code; stage and face histograms; request ids
// echoed and logged; --log_level checked; a taken metrics port survived.
#include <arpa/inet.h>
#include <grpcpp/grpcpp.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "radish/v1/extractor.grpc.pb.h"
#include "tests/testing/grpc_health.h"
#include "tests/testing/http_get.h"
#include "tests/testing/mesh_factory.h"
#include "tests/testing/mesh_writers.h"
#include "tests/testing/prometheus_text.h"
#include "tests/testing/subprocess.h"

namespace radish {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::Optional;

constexpr char kDescribe[] = "/radish.v1.Extractor/Describe";

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// The value of `key` in `metadata`, or "" when absent.
std::string MetadataValue(
    const std::multimap<grpc::string_ref, grpc::string_ref>& metadata,
    const std::string& key) {
  auto it = metadata.find(key);
  return it == metadata.end()
             ? ""
             : std::string(it->second.data(), it->second.size());
}

// An extractor child on free ports, one CPU worker.
class ExtractorProcess {
 public:
  explicit ExtractorProcess(const std::string& log,
                            std::vector<std::string> extra = {})
      : addr_("127.0.0.1:" + std::to_string(testing::FreeLoopbackPort())),
        metrics_port_(testing::FreeLoopbackPort()),
        process_(Argv(extra), log) {
    channel_ = grpc::CreateChannel(addr_, grpc::InsecureChannelCredentials());
    stub_ = v1::Extractor::NewStub(channel_);
  }

  bool WaitHealthy() {
    for (int i = 0; i < 150; ++i) {
      absl::StatusOr<int> s =
          testing::HealthCheck(channel_, std::chrono::milliseconds(200));
      if (s.ok() && *s == 1) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return false;
  }

  std::vector<testing::PrometheusSample> Scrape() {
    absl::StatusOr<std::string> text =
        testing::HttpGet(metrics_port_, "/metrics");
    EXPECT_TRUE(text.ok()) << text.status();
    if (!text.ok()) return {};
    absl::StatusOr<std::vector<testing::PrometheusSample>> samples =
        testing::ParsePrometheusText(*text);
    EXPECT_TRUE(samples.ok()) << samples.status();
    return samples.ok() ? *samples : std::vector<testing::PrometheusSample>{};
  }

  v1::Extractor::Stub* stub() { return stub_.get(); }
  testing::Subprocess& process() { return process_; }
  int metrics_port() const { return metrics_port_; }

 private:
  std::vector<std::string> Argv(const std::vector<std::string>& extra) {
    std::vector<std::string> argv = {
        RADISH_EXTRACTOR_BIN, "--listen=" + addr_,
        "--metrics_listen=127.0.0.1:" + std::to_string(metrics_port_),
        "--workers=1", "--renderer=cpu",
        // spec's 13-view record: quick, and posed describes need it.
        "--profile=paper"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return argv;
  }

  std::string addr_;
  int metrics_port_;
  testing::Subprocess process_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::Extractor::Stub> stub_;
};

v1::DescribeRequest MeshRequest(const Mesh& mesh) {
  v1::DescribeRequest r;
  r.mutable_mesh()->set_data(testing::WriteObj(mesh));
  r.mutable_mesh()->set_filename("m.obj");
  return r;
}

TEST(ExtractorObservability, MetricsCountExactlyTheCallsMade) {
  const std::string log = ::testing::TempDir() + "/extractor_metrics.log";
  ExtractorProcess server(log);
  ASSERT_TRUE(server.WaitHealthy()) << ReadAll(log);

  // Before any radish call: no Describe series yet, an empty queue.
  std::vector<testing::PrometheusSample> before = server.Scrape();
  EXPECT_EQ(testing::FindSample(before, "radish_grpc_requests_total",
                                {{"method", kDescribe}, {"code", "OK"}}),
            std::nullopt);
  EXPECT_THAT(testing::FindSample(before, "radish_extract_queue_depth"),
              Optional(0.0));

  // Two good meshes (320 and 12 triangles) and one that cannot be read.
  v1::DescribeRequest bad;
  bad.mutable_mesh()->set_data("OFF\n3 1 0\n0 0 0\n");
  bad.mutable_mesh()->set_filename("t.off");
  const std::vector<std::pair<v1::DescribeRequest, grpc::StatusCode>> calls = {
      {MeshRequest(testing::Icosphere(2)), grpc::StatusCode::OK},
      {MeshRequest(testing::Box({1, 2, 3})), grpc::StatusCode::OK},
      {bad, grpc::StatusCode::INVALID_ARGUMENT}};
  for (const auto& [request, want] : calls) {
    grpc::ClientContext ctx;
    v1::DescribeResponse response;
    grpc::Status s = server.stub()->Describe(&ctx, request, &response);
    EXPECT_EQ(s.error_code(), want) << s.error_message();
  }
  std::vector<testing::PrometheusSample> after = server.Scrape();
  EXPECT_THAT(testing::FindSample(after, "radish_grpc_requests_total",
                                  {{"method", kDescribe}, {"code", "OK"}}),
              Optional(2.0));
  EXPECT_THAT(testing::FindSample(
                  after, "radish_grpc_requests_total",
                  {{"method", kDescribe}, {"code", "INVALID_ARGUMENT"}}),
              Optional(1.0));
  EXPECT_THAT(
      testing::FindSample(after, "radish_grpc_request_duration_seconds_count",
                          {{"method", kDescribe}}),
      Optional(3.0));
  EXPECT_THAT(
      testing::FindSample(after, "radish_grpc_request_duration_seconds_bucket",
                          {{"method", kDescribe}, {"le", "+Inf"}}),
      Optional(3.0));
  EXPECT_THAT(testing::FindSample(after, "radish_grpc_requests_in_flight"),
              Optional(0.0));
  // Only the two meshes that were read reach the stage histograms.
  for (const char* stage :
       {"read", "normalise", "align", "global", "render", "zernike"}) {
    EXPECT_THAT(testing::FindSample(after, "radish_extract_stage_seconds_count",
                                    {{"stage", stage}}),
                Optional(2.0))
        << stage;
    std::optional<double> sum = testing::FindSample(
        after, "radish_extract_stage_seconds_sum", {{"stage", stage}});
    ASSERT_TRUE(sum.has_value()) << stage;
    EXPECT_GE(*sum, 0.0) << stage;
  }
  EXPECT_THAT(testing::FindSample(after, "radish_extract_mesh_faces_count"),
              Optional(2.0));
  EXPECT_THAT(testing::FindSample(after, "radish_extract_mesh_faces_sum"),
              Optional(320.0 + 12.0));
  EXPECT_THAT(testing::FindSample(after, "radish_extract_queue_depth"),
              Optional(0.0));

  server.process().Signal(SIGTERM);
  EXPECT_EQ(server.process().Wait(std::chrono::seconds(15)), 0);
  // --log_level defaults to info: call ends are logged, starts are not.
  const std::string text = ReadAll(log);
  EXPECT_THAT(text, HasSubstr("rpc end request_id="));
  EXPECT_THAT(text, HasSubstr("method=/radish.v1.Extractor/Describe "
                              "code=INVALID_ARGUMENT duration_ms="));
  EXPECT_THAT(text, Not(HasSubstr("rpc start")));
  EXPECT_THAT(text, Not(HasSubstr("method=/grpc.health.v1.Health/Check")));
}

// A posed describe is one pipeline run: each stage observed once (summed
// over the poses); a bad pose count is refused before the mesh is read.
TEST(ExtractorObservability, APosedDescribeRecordsItsStagesOnce) {
  const std::string log = ::testing::TempDir() + "/extractor_poses.log";
  ExtractorProcess server(log);
  ASSERT_TRUE(server.WaitHealthy()) << ReadAll(log);
  for (const auto& [poses, want] :
       {std::pair{48u, grpc::StatusCode::OK},
        std::pair{3u, grpc::StatusCode::INVALID_ARGUMENT}}) {
    v1::DescribeRequest request = MeshRequest(testing::AsymmetricBlob(1));
    request.set_poses(poses);
    grpc::ClientContext ctx;
    v1::DescribeResponse response;
    grpc::Status s = server.stub()->Describe(&ctx, request, &response);
    EXPECT_EQ(s.error_code(), want) << s.error_message();
    EXPECT_EQ(response.poses_size(), want == grpc::StatusCode::OK ? 48 : 0);
  }
  std::vector<testing::PrometheusSample> after = server.Scrape();
  for (const char* stage :
       {"read", "normalise", "align", "global", "render", "zernike"}) {
    EXPECT_THAT(testing::FindSample(after, "radish_extract_stage_seconds_count",
                                    {{"stage", stage}}),
                Optional(1.0))
        << stage;
  }
  EXPECT_THAT(testing::FindSample(after, "radish_extract_mesh_faces_count"),
              Optional(1.0));
  server.process().Signal(SIGTERM);
  EXPECT_EQ(server.process().Wait(std::chrono::seconds(15)), 0);
}

TEST(ExtractorObservability, EchoesTheClientsRequestIdAndLogsIt) {
  const std::string log = ::testing::TempDir() + "/extractor_request_id.log";
  ExtractorProcess server(log, {"--log_level=debug"});
  ASSERT_TRUE(server.WaitHealthy()) << ReadAll(log);

  v1::DescribeRequest bad;
  bad.mutable_mesh()->set_data("not a mesh");
  bad.mutable_mesh()->set_filename("t.off");
  v1::DescribeResponse response;
  {
    grpc::ClientContext ctx;
    ctx.AddMetadata("x-request-id", "trace-7f3a-0001");
    EXPECT_EQ(server.stub()->Describe(&ctx, bad, &response).error_code(),
              grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_EQ(MetadataValue(ctx.GetServerTrailingMetadata(), "x-request-id"),
              "trace-7f3a-0001");
  }
  {
    grpc::ClientContext ctx;
    ctx.AddMetadata("x-request-id", "trace-7f3a-0002");
    grpc::Status s = server.stub()->Describe(
        &ctx, MeshRequest(testing::Box({1, 1, 1})), &response);
    ASSERT_TRUE(s.ok()) << s.error_message();
    EXPECT_EQ(MetadataValue(ctx.GetServerInitialMetadata(), "x-request-id"),
              "trace-7f3a-0002");
    EXPECT_EQ(MetadataValue(ctx.GetServerTrailingMetadata(), "x-request-id"),
              "trace-7f3a-0002");
  }
  // A call without an id gets a fresh one, in both metadata sets.
  std::string generated;
  {
    grpc::ClientContext ctx;
    grpc::Status s = server.stub()->Describe(
        &ctx, MeshRequest(testing::Box({1, 1, 1})), &response);
    ASSERT_TRUE(s.ok()) << s.error_message();
    generated = MetadataValue(ctx.GetServerInitialMetadata(), "x-request-id");
    EXPECT_THAT(generated, ::testing::MatchesRegex("[0-9a-f]{16}"));
    EXPECT_EQ(MetadataValue(ctx.GetServerTrailingMetadata(), "x-request-id"),
              generated);
  }
  // An id with a space would split a log line: replaced, not echoed.
  {
    grpc::ClientContext ctx;
    ctx.AddMetadata("x-request-id", "two words");
    grpc::Status s = server.stub()->Describe(
        &ctx, MeshRequest(testing::Box({1, 1, 1})), &response);
    ASSERT_TRUE(s.ok()) << s.error_message();
    EXPECT_THAT(MetadataValue(ctx.GetServerTrailingMetadata(), "x-request-id"),
                ::testing::MatchesRegex("[0-9a-f]{16}"));
  }
  server.process().Signal(SIGTERM);
  EXPECT_EQ(server.process().Wait(std::chrono::seconds(15)), 0);
  const std::string text = ReadAll(log);
  EXPECT_THAT(text, HasSubstr("rpc start request_id=trace-7f3a-0001 "
                              "method=/radish.v1.Extractor/Describe peer="));
  EXPECT_THAT(text, HasSubstr("rpc end request_id=trace-7f3a-0001 "
                              "method=/radish.v1.Extractor/Describe "
                              "code=INVALID_ARGUMENT"));
  EXPECT_THAT(text, HasSubstr("rpc end request_id=" + generated +
                              " method=/radish.v1.Extractor/Describe code=OK"));
  EXPECT_THAT(text, Not(HasSubstr("two words")));
}

TEST(ExtractorObservability, RejectsABadLogLevel) {
  for (const char* bad :
       {"--log_level=loud", "--log_level=INFO", "--log_level="}) {
    std::string out;
    EXPECT_EQ(testing::RunCommand({RADISH_EXTRACTOR_BIN, bad}, &out), 2)
        << bad << ": " << out;
    EXPECT_THAT(out, HasSubstr("--log_level must be trace, debug, info, warn, "
                               "error or off"))
        << bad;
  }
}

// A metrics port someone else holds costs the metrics, not the service.
TEST(ExtractorObservability, ServesWithoutMetricsWhenTheirPortIsTaken) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)), 0);
  ASSERT_EQ(listen(fd, 1), 0);
  socklen_t len = sizeof(addr);
  getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  const std::string taken = "127.0.0.1:" + std::to_string(ntohs(addr.sin_port));

  const std::string log = ::testing::TempDir() + "/extractor_taken.log";
  ExtractorProcess server(log, {"--metrics_listen=" + taken});
  EXPECT_TRUE(server.WaitHealthy()) << ReadAll(log);
  server.process().Signal(SIGTERM);
  EXPECT_EQ(server.process().Wait(std::chrono::seconds(15)), 0);
  close(fd);
  EXPECT_THAT(ReadAll(log), HasSubstr("cannot serve metrics on " + taken));
  EXPECT_THAT(ReadAll(log), HasSubstr("serving without metrics"));
}

}  // namespace
}  // namespace radish
