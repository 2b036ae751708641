// The radish CLI against a real radish-extractor process.
#include <signal.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/testing/grpc_health.h"
#include "tests/testing/mesh_factory.h"
#include "tests/testing/mesh_writers.h"
#include "tests/testing/subprocess.h"

namespace radish {
namespace {

using ::testing::HasSubstr;

class CliExtractorTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    addr_ = new std::string("127.0.0.1:" +
                            std::to_string(testing::FreeLoopbackPort()));
    server_ =
        new testing::Subprocess({RADISH_EXTRACTOR_BIN, "--listen=" + *addr_,
                                 "--workers=2", "--renderer=cpu"},
                                ::testing::TempDir() + "/cli-extractor.log");
    auto channel =
        grpc::CreateChannel(*addr_, grpc::InsecureChannelCredentials());
    for (int i = 0; i < 100; ++i) {
      auto s = testing::HealthCheck(channel, std::chrono::milliseconds(200));
      if (s.ok() && *s == 1) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
  static void TearDownTestSuite() {
    server_->Signal(SIGTERM);
    server_->Wait(std::chrono::seconds(10));
    delete server_;
    delete addr_;
  }

  static std::string WriteFile(const std::string& name,
                               const std::string& bytes) {
    const std::string path = ::testing::TempDir() + "/" + name;
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
  }

  static std::string* addr_;
  static testing::Subprocess* server_;
};

std::string* CliExtractorTest::addr_ = nullptr;
testing::Subprocess* CliExtractorTest::server_ = nullptr;

TEST_F(CliExtractorTest, DescribePrintsOneJsonObjectPerMesh) {
  const std::string a =
      WriteFile("sphere.obj", testing::WriteObj(testing::Icosphere(2)));
  const std::string b =
      WriteFile("box.stl", testing::WriteStlBinary(testing::Box({1, 2, 3})));
  std::string out;
  EXPECT_EQ(testing::RunCommand({RADISH_CLI_BIN, "describe",
                                 "--extractor=" + *addr_, "--json", a, b},
                                &out),
            0)
      << out;
  EXPECT_THAT(out, HasSubstr("{\"id\": \"sphere\", \"version\": "
                             "\"radish-rd/1\", \"triangles\": 320"));
  EXPECT_THAT(
      out,
      HasSubstr(
          "{\"id\": \"box\", \"version\": \"radish-rd/1\", \"triangles\": 12"));
}

// The values in the JSON array `"name": [...]` of the first line of out.
int JsonArrayLength(const std::string& out, const std::string& name) {
  const size_t start = out.find("\"" + name + "\": [");
  if (start == std::string::npos) return -1;
  const size_t end = out.find(']', start);
  int commas = 0;
  for (size_t i = start; i < end; ++i) commas += out[i] == ',';
  return commas + 1;
}

TEST_F(CliExtractorTest, DescribeFramesAndSqrtValuesFlags) {
  const std::string mesh =
      WriteFile("framed.obj", testing::WriteObj(testing::AsymmetricBlob(1)));
  std::string out;
  ASSERT_EQ(
      testing::RunCommand({RADISH_CLI_BIN, "describe", "--extractor=" + *addr_,
                           "--json", "--frames=none,cpca", "--values=sqrt",
                           "--grid=2", "--offset=0.25", "--width=64", mesh},
                          &out),
      0)
      << out;
  // Two frames of the default profile's layout (cube-map G 54, 26 views),
  // the harmonic energies (256) once; several frames drop its pose group.
  EXPECT_EQ(JsonArrayLength(out, "global"), 2 * 54 + 256) << out;
  EXPECT_EQ(JsonArrayLength(out, "local"), 2 * 26 * 36);
  // The default profile (radish) describes in the cpca frame: cube-map G
  // and harmonics, 26 views; --align alone changes the frame only;
  // --profile paper is the server's spec record.
  ASSERT_EQ(testing::RunCommand({RADISH_CLI_BIN, "describe",
                                 "--extractor=" + *addr_, "--json", mesh},
                                &out),
            0)
      << out;
  EXPECT_EQ(JsonArrayLength(out, "global"), 54 + 256);
  EXPECT_EQ(JsonArrayLength(out, "local"), 26 * 36);
  ASSERT_EQ(
      testing::RunCommand({RADISH_CLI_BIN, "describe", "--extractor=" + *addr_,
                           "--json", "--align=none", mesh},
                          &out),
      0)
      << out;
  EXPECT_EQ(JsonArrayLength(out, "global"), 54 + 256);
  ASSERT_EQ(
      testing::RunCommand({RADISH_CLI_BIN, "describe", "--extractor=" + *addr_,
                           "--json", "--profile=paper", mesh},
                          &out),
      0)
      << out;
  EXPECT_EQ(JsonArrayLength(out, "global"), 72);
  EXPECT_EQ(JsonArrayLength(out, "local"), 468);
  EXPECT_EQ(
      testing::RunCommand({RADISH_CLI_BIN, "describe", "--extractor=" + *addr_,
                           "--values=cubed", mesh},
                          &out),
      2);
  EXPECT_THAT(out, HasSubstr("--values must be raw or sqrt"));
  EXPECT_EQ(
      testing::RunCommand({RADISH_CLI_BIN, "describe", "--extractor=" + *addr_,
                           "--profile=fast", mesh},
                          &out),
      2);
  EXPECT_THAT(out, HasSubstr("--profile: unknown profile 'fast'; the "
                             "profiles are radish, paper"));

  // A name the CLI does not know fails before any call; a list the server
  // refuses fails with the server's reason.
  EXPECT_EQ(
      testing::RunCommand({RADISH_CLI_BIN, "describe", "--extractor=" + *addr_,
                           "--frames=none,sideways", mesh},
                          &out),
      2);
  EXPECT_THAT(out, HasSubstr("--frames: 'sideways'"));
  EXPECT_EQ(
      testing::RunCommand({RADISH_CLI_BIN, "describe", "--extractor=" + *addr_,
                           "--frames=cpca,cpca", mesh},
                          &out),
      1);
  EXPECT_THAT(out, HasSubstr("twice"));
  std::string help;
  EXPECT_EQ(testing::RunCommand({RADISH_CLI_BIN, "help", "describe"}, &help),
            0);
  for (const char* flag :
       {"--frames", "--values", "--grid", "--offset", "--profile"})
    EXPECT_THAT(help, HasSubstr(flag));
}

TEST_F(CliExtractorTest, ABadFileIsReportedAndTheRestGoesOn) {
  const std::string bad = WriteFile("bad.off", "OFF\n3 1 0\n0 0 0\n");
  const std::string good =
      WriteFile("torus.obj", testing::WriteObj(testing::Torus(1, 0.3, 16, 8)));
  std::string out;
  EXPECT_EQ(
      testing::RunCommand({RADISH_CLI_BIN, "describe", "--extractor=" + *addr_,
                           bad, good, "/nonexistent/x.obj"},
                          &out),
      1);
  EXPECT_THAT(out, HasSubstr("bad.off"));
  EXPECT_THAT(out, HasSubstr("torus"));
  EXPECT_THAT(out, HasSubstr("no such file"));
}

// A file over the extractor's --max_mesh_bytes is refused from its size,
// before it is read or sent, naming the flag (it used to be read whole and
// refused by gRPC as "larger than max", naming nothing).
TEST_F(CliExtractorTest, AFileOverTheMeshLimitIsRefusedBeforeItIsRead) {
  // 303 MiB, sparse: no disk used, and never read.
  const std::string huge = WriteFile("huge.obj", "");
  std::filesystem::resize_file(huge, 303ull << 20);
  const std::string good =
      WriteFile("small.obj", testing::WriteObj(testing::Box({1, 2, 3})));
  std::string out;
  EXPECT_EQ(testing::RunCommand({RADISH_CLI_BIN, "describe",
                                 "--extractor=" + *addr_, huge, good},
                                &out),
            1);
  EXPECT_THAT(out, HasSubstr("huge.obj: 303.0 MiB"));
  EXPECT_THAT(out, HasSubstr("--max_mesh_bytes"));
  EXPECT_THAT(out, HasSubstr("small"));  // the rest goes on
  // The client's limit follows the flag.
  EXPECT_EQ(
      testing::RunCommand({RADISH_CLI_BIN, "describe", "--extractor=" + *addr_,
                           "--max_mesh_bytes=100", good},
                          &out),
      1);
  EXPECT_THAT(out, HasSubstr("over the 0.0 MiB the extractor accepts"));
  std::filesystem::remove(huge);
}

TEST_F(CliExtractorTest, RenderWritesThirteenPngs) {
  const std::string mesh =
      WriteFile("blob.obj", testing::WriteObj(testing::AsymmetricBlob(2)));
  const std::string dir = ::testing::TempDir() + "/views";
  std::filesystem::remove_all(dir);
  std::string out;
  ASSERT_EQ(
      testing::RunCommand({RADISH_CLI_BIN, "render", "--extractor=" + *addr_,
                           mesh, "--out=" + dir, "--width=64"},
                          &out),
      0)
      << out;
  int pngs = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    EXPECT_EQ(e.path().extension(), ".png");
    ++pngs;
  }
  EXPECT_EQ(pngs, 13);
}

TEST(CliErrors, UnreachableExtractorNamesTheAddress) {
  std::string out;
  const std::string addr =
      "127.0.0.1:" + std::to_string(testing::FreeLoopbackPort());
  const std::string mesh = ::testing::TempDir() + "/cube.obj";
  std::ofstream(mesh) << testing::WriteObj(testing::Box({1, 1, 1}));
  EXPECT_EQ(testing::RunCommand({RADISH_CLI_BIN, "describe",
                                 "--extractor=" + addr, "--deadline_s=3", mesh},
                                &out),
            1);
  EXPECT_THAT(out, HasSubstr(addr));
  EXPECT_THAT(out, HasSubstr("radish-extractor"));
}

TEST(CliErrors, UnknownCommandAndMissingArgumentsAreUsageErrors) {
  std::string out;
  EXPECT_EQ(testing::RunCommand({RADISH_CLI_BIN, "frobnicate"}, &out), 2);
  EXPECT_THAT(out, HasSubstr("unknown command"));
  EXPECT_EQ(testing::RunCommand({RADISH_CLI_BIN, "describe"}, &out), 2);
  EXPECT_EQ(testing::RunCommand({RADISH_CLI_BIN, "render", "x.obj"}, &out), 2);
  EXPECT_THAT(out, HasSubstr("--out"));
}

TEST(CliErrors, QueryPoseFlagsAreCheckedBeforeAnyCall) {
  // An unreachable index and extractor: each case must fail on its flags.
  const std::string addr =
      "127.0.0.1:" + std::to_string(testing::FreeLoopbackPort());
  const std::string mesh = ::testing::TempDir() + "/posed.obj";
  std::ofstream(mesh) << testing::WriteObj(testing::Box({1, 2, 3}));
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--id", "m1", "--poses", "48"}, "--id"},
      {{"--id", "m1", "--poses=24"}, "--id"},
      {{mesh, "--poses", "7"}, "24 or 48"},
      {{mesh, "--poses", "-48"}, "24 or 48"},
      {{mesh, "--weight_local", "1.5"}, "--weight_local"},
      {{mesh, "--weight_local", "-0.2"}, "--weight_local"},
      {{mesh, "--weight_local", "nan"}, "--weight_local"},
  };
  for (const auto& [args, message] : cases) {
    std::vector<std::string> argv = {RADISH_CLI_BIN, "--extractor=" + addr,
                                     "--index=" + addr, "--deadline_s=3",
                                     "query"};
    argv.insert(argv.end(), args.begin(), args.end());
    std::string out;
    EXPECT_EQ(testing::RunCommand(argv, &out), 2) << args[1] << ": " << out;
    EXPECT_THAT(out, HasSubstr(message)) << args[1];
  }
  std::string help;
  EXPECT_EQ(testing::RunCommand({RADISH_CLI_BIN, "query", "--help"}, &help), 0);
  EXPECT_THAT(help, HasSubstr("--poses"));
  EXPECT_THAT(help, HasSubstr("--weight_local"));
}

}  // namespace
}  // namespace radish
