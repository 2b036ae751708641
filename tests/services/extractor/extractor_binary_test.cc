// The radish-extractor binary itself: flags, health, serving, SIGTERM.
#include <grpcpp/grpcpp.h>
#include <signal.h>

#include <string>
#include <thread>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "radish/v1/extractor.grpc.pb.h"
#include "tests/testing/grpc_health.h"
#include "tests/testing/mesh_factory.h"
#include "tests/testing/mesh_writers.h"
#include "tests/testing/subprocess.h"

namespace radish {
namespace {

using ::testing::HasSubstr;

TEST(ExtractorBinary, HelpDescribesTheFlags) {
  std::string out;
  EXPECT_EQ(testing::RunCommand({RADISH_EXTRACTOR_BIN, "--help"}, &out), 0)
      << out;
  EXPECT_THAT(out, HasSubstr("--listen"));
  EXPECT_THAT(out, HasSubstr("--workers"));
  EXPECT_THAT(out, HasSubstr("Example"));
}

TEST(ExtractorBinary, RejectsAnUnknownRenderer) {
  std::string out;
  EXPECT_EQ(
      testing::RunCommand({RADISH_EXTRACTOR_BIN, "--renderer=vulkan"}, &out),
      2);
  EXPECT_THAT(out, HasSubstr("--renderer"));
}

TEST(ExtractorBinary, ServesThenStopsCleanlyOnSigterm) {
  const std::string addr =
      "127.0.0.1:" + std::to_string(testing::FreeLoopbackPort());
  const std::string log = ::testing::TempDir() + "/extractor.log";
  testing::Subprocess server({RADISH_EXTRACTOR_BIN, "--listen=" + addr,
                              "--workers=1", "--renderer=cpu"},
                             log);
  auto channel = grpc::CreateChannel(addr, grpc::InsecureChannelCredentials());
  int serving = 0;
  for (int i = 0; i < 100 && serving != 1; ++i) {
    absl::StatusOr<int> s =
        testing::HealthCheck(channel, std::chrono::milliseconds(200));
    if (s.ok())
      serving = *s;
    else
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_EQ(serving, 1) << "the extractor did not become healthy; see " << log;

  auto stub = v1::Extractor::NewStub(channel);
  v1::DescribeRequest bad, good;
  bad.mutable_mesh()->set_data("OFF\n3 1 0\n0 0 0\n");
  bad.mutable_mesh()->set_filename("t.off");
  good.mutable_mesh()->set_data(testing::WriteObj(testing::Icosphere(2)));
  good.mutable_mesh()->set_filename("s.obj");
  v1::DescribeResponse response;
  {
    grpc::ClientContext ctx;
    EXPECT_EQ(stub->Describe(&ctx, bad, &response).error_code(),
              grpc::StatusCode::INVALID_ARGUMENT);
  }
  {
    grpc::ClientContext ctx;
    grpc::Status s = stub->Describe(&ctx, good, &response);
    EXPECT_TRUE(s.ok()) << s.error_message();
    // The binary's default is the radish profile: 26 views, cube-map G plus
    // harmonic shell energies.
    EXPECT_EQ(response.record().local_size(), 936);
    EXPECT_EQ(response.record().global_size(), 310);
    EXPECT_EQ(response.record().params().pose_group(), 48u);
  }
  server.Signal(SIGTERM);
  EXPECT_EQ(server.Wait(std::chrono::seconds(15)), 0);
}

}  // namespace
}  // namespace radish
