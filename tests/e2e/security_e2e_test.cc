// TLS, bearer tokens and the message-size limit on the real radish-index and
// radish-extractor binaries and the radish CLI, with certificates made by
// openssl for the test.
#include <grpcpp/grpcpp.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "radish/v1/extractor.grpc.pb.h"
#include "radish/v1/index.grpc.pb.h"
#include "tests/e2e/test_certs.h"
#include "tests/testing/grpc_health.h"
#include "tests/testing/mesh_factory.h"
#include "tests/testing/mesh_writers.h"
#include "tests/testing/subprocess.h"

namespace radish {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using testing::TestCerts;

constexpr char kFileToken[] = "tok-from-file";
constexpr char kEnvToken[] = "tok-from-env";

// One server process on a free loopback port.
struct Server {
  std::string address;
  std::unique_ptr<testing::Subprocess> process;
};

std::shared_ptr<grpc::ChannelCredentials> Tls(const TestCerts& certs,
                                              const std::string& ca,
                                              bool client_cert = false) {
  grpc::SslCredentialsOptions options;
  options.pem_root_certs = TestCerts::Read(ca);
  if (client_cert) {
    options.pem_cert_chain = TestCerts::Read(certs.client_pem);
    options.pem_private_key = TestCerts::Read(certs.client_key);
  }
  return grpc::SslCredentials(options);
}

// This process's own folder: CTest runs each test of this file as a separate
// process, in parallel, and they must not share certificates or data.
std::string Scratch() {
  static const std::string dir = [] {
    std::string d =
        absl::StrCat(::testing::TempDir(), "/security-e2e-", getpid());
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

class SecurityE2eTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    absl::StatusOr<TestCerts> certs =
        testing::MakeTestCerts(Scratch() + "/certs");
    if (!certs.ok()) {
      setup_error_ = new std::string(certs.status().ToString());
      return;
    }
    certs_ = new TestCerts(*certs);
    token_file_ = new std::string(certs_->dir + "/tokens.txt");
    std::ofstream(*token_file_) << "# accepted tokens\n\nother-token\n"
                                << kFileToken << "\n";
    client_token_file_ = new std::string(certs_->dir + "/client-token.txt");
    std::ofstream(*client_token_file_) << "# mine\n" << kFileToken << "\n";

    const std::vector<std::string> tls = {"--tls_cert=" + certs_->server_pem,
                                          "--tls_key=" + certs_->server_key};
    auto tls_with = [&](std::vector<std::string> more) {
      more.insert(more.begin(), tls.begin(), tls.end());
      return more;
    };
    // TLS, tokens from a file.
    index_tls_ =
        StartIndex("tls", tls_with({"--auth_tokens_file=" + *token_file_}), {});
    // Mutual TLS, no tokens.
    index_mtls_ =
        StartIndex("mtls", tls_with({"--tls_client_ca=" + certs_->ca_pem}), {});
    // Plaintext, tokens from the environment, small messages.
    index_env_ = StartIndex("env", {"--max_message_bytes=65536"},
                            {absl::StrCat("RADISH_AUTH_TOKENS=x,", kEnvToken)});
    extractor_tls_ = StartExtractor(
        tls_with({}), {absl::StrCat("RADISH_AUTH_TOKENS=", kEnvToken)});

    // A failure here must fail every test, not skip it (GoogleTest skips
    // the tests of a suite whose SetUpTestSuite fails), so SetUp() reports it.
    std::string error;
    for (auto [server, creds] :
         {std::pair{index_tls_, Tls(*certs_, certs_->ca_pem)},
          std::pair{index_mtls_, Tls(*certs_, certs_->ca_pem, true)},
          std::pair{index_env_, grpc::InsecureChannelCredentials()},
          std::pair{extractor_tls_, Tls(*certs_, certs_->ca_pem)}}) {
      if (error.empty()) error = WaitServing(*server, creds);
    }
    if (!error.empty()) setup_error_ = new std::string(error);
  }

  void SetUp() override { ASSERT_EQ(setup_error_, nullptr) << *setup_error_; }

  static void TearDownTestSuite() {
    for (Server* s : {index_tls_, index_mtls_, index_env_, extractor_tls_}) {
      if (s == nullptr) continue;
      s->process->Signal(SIGTERM);
      s->process->Wait(std::chrono::seconds(10));
      delete s;
    }
    delete certs_;
    delete setup_error_;
    setup_error_ = nullptr;
    delete token_file_;
    delete client_token_file_;
    std::error_code ignored;
    std::filesystem::remove_all(Scratch(), ignored);
  }

  // `env` entries (NAME=VALUE) are set through /usr/bin/env.
  static Server* Start(const std::string& bin, const std::string& log,
                       std::vector<std::string> flags,
                       const std::vector<std::string>& env) {
    auto* s = new Server;
    s->address = absl::StrCat("127.0.0.1:", testing::FreeLoopbackPort());
    std::vector<std::string> argv = {"/usr/bin/env"};
    argv.insert(argv.end(), env.begin(), env.end());
    argv.push_back(bin);
    argv.push_back("--listen=" + s->address);
    argv.push_back("--metrics_listen=");
    argv.insert(argv.end(), flags.begin(), flags.end());
    s->process = std::make_unique<testing::Subprocess>(
        argv, Scratch() + "/" + log + ".log");
    return s;
  }

  static Server* StartIndex(const std::string& name,
                            std::vector<std::string> flags,
                            const std::vector<std::string>& env) {
    const std::string data = Scratch() + "/data-" + name;
    std::filesystem::remove_all(data);
    flags.push_back("--data=" + data);
    return Start(RADISH_INDEX_BIN, "index-" + name, flags, env);
  }

  static Server* StartExtractor(std::vector<std::string> flags,
                                const std::vector<std::string>& env) {
    flags.push_back("--workers=1");
    flags.push_back("--renderer=cpu");
    return Start(RADISH_EXTRACTOR_BIN, "extractor", flags, env);
  }

  // "" once `server` is SERVING, else why not (it exited, or 60 s passed).
  static std::string WaitServing(
      Server& server, const std::shared_ptr<grpc::ChannelCredentials>& creds) {
    auto channel = grpc::CreateChannel(server.address, creds);
    for (int i = 0; i < 200; ++i) {
      absl::StatusOr<int> s =
          testing::HealthCheck(channel, std::chrono::milliseconds(200));
      if (s.ok() && *s == 1) return "";
      if (std::optional<int> rc =
              server.process->Wait(std::chrono::milliseconds(100))) {
        return absl::StrCat(server.address, " exited with status ", *rc,
                            " before serving");
      }
    }
    return absl::StrCat(server.address, " never became SERVING");
  }

  static grpc::Status Stats(
      const std::string& address,
      const std::shared_ptr<grpc::ChannelCredentials>& creds,
      const std::string& token = "") {
    auto stub = v1::Index::NewStub(grpc::CreateChannel(address, creds));
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() +
                     std::chrono::seconds(5));
    if (!token.empty()) ctx.AddMetadata("authorization", "Bearer " + token);
    v1::StatsResponse stats;
    return stub->Stats(&ctx, {}, &stats);
  }

  static TestCerts* certs_;
  static std::string* setup_error_;  // why SetUpTestSuite failed, or null
  static std::string* token_file_;
  static std::string* client_token_file_;
  static Server* index_tls_;
  static Server* index_mtls_;
  static Server* index_env_;
  static Server* extractor_tls_;
};

TestCerts* SecurityE2eTest::certs_ = nullptr;
std::string* SecurityE2eTest::setup_error_ = nullptr;
std::string* SecurityE2eTest::token_file_ = nullptr;
std::string* SecurityE2eTest::client_token_file_ = nullptr;
Server* SecurityE2eTest::index_tls_ = nullptr;
Server* SecurityE2eTest::index_mtls_ = nullptr;
Server* SecurityE2eTest::index_env_ = nullptr;
Server* SecurityE2eTest::extractor_tls_ = nullptr;

TEST_F(SecurityE2eTest, TlsWithTheRightCaAndToken) {
  grpc::Status s =
      Stats(index_tls_->address, Tls(*certs_, certs_->ca_pem), kFileToken);
  EXPECT_TRUE(s.ok()) << s.error_message();
  // Any token of the file.
  EXPECT_TRUE(
      Stats(index_tls_->address, Tls(*certs_, certs_->ca_pem), "other-token")
          .ok());
}

TEST_F(SecurityE2eTest, APlaintextClientOfATlsServerFails) {
  grpc::Status s = Stats(index_tls_->address,
                         grpc::InsecureChannelCredentials(), kFileToken);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAVAILABLE) << s.error_message();
  auto channel = grpc::CreateChannel(index_tls_->address,
                                     grpc::InsecureChannelCredentials());
  EXPECT_FALSE(testing::HealthCheck(channel).ok());
}

TEST_F(SecurityE2eTest, TheWrongCaFails) {
  grpc::Status s = Stats(index_tls_->address,
                         Tls(*certs_, certs_->other_ca_pem), kFileToken);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAVAILABLE) << s.error_message();
}

TEST_F(SecurityE2eTest, WithAClientCaAClientWithoutACertificateIsRefused) {
  EXPECT_FALSE(
      Stats(index_mtls_->address, Tls(*certs_, certs_->ca_pem, false)).ok());
  grpc::Status s =
      Stats(index_mtls_->address, Tls(*certs_, certs_->ca_pem, true));
  EXPECT_TRUE(s.ok()) << s.error_message();
}

TEST_F(SecurityE2eTest, NoOrWrongTokenIsUnauthenticatedOnEveryService) {
  const auto tls = Tls(*certs_, certs_->ca_pem);
  auto index =
      v1::Index::NewStub(grpc::CreateChannel(index_tls_->address, tls));
  auto extractor =
      v1::Extractor::NewStub(grpc::CreateChannel(extractor_tls_->address, tls));
  v1::DescribeRequest describe;
  describe.mutable_mesh()->set_data(testing::WriteObj(testing::Box({1, 1, 1})));
  describe.mutable_mesh()->set_filename("box.obj");
  for (const std::string token : {"", "wrong", "tok-from-fil"}) {
    SCOPED_TRACE("token '" + token + "'");
    auto context = [&] {
      auto ctx = std::make_unique<grpc::ClientContext>();
      ctx->set_deadline(std::chrono::system_clock::now() +
                        std::chrono::seconds(10));
      if (!token.empty()) ctx->AddMetadata("authorization", "Bearer " + token);
      return ctx;
    };
    v1::DescribeResponse described;
    grpc::Status d = extractor->Describe(context().get(), describe, &described);
    EXPECT_EQ(d.error_code(), grpc::StatusCode::UNAUTHENTICATED);
    EXPECT_THAT(d.error_message(),
                HasSubstr(token.empty() ? "Bearer" : "not one this"));

    v1::SearchRequest search;
    search.set_id("anything");
    search.set_k(3);
    auto ctx = context();
    auto reader = index->Search(ctx.get(), search);
    v1::SearchResponse chunk;
    while (reader->Read(&chunk)) {
    }
    EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::UNAUTHENTICATED);

    auto insert_ctx = context();
    auto insert = index->Insert(insert_ctx.get());
    insert->WritesDone();
    v1::InsertResponse ack;
    EXPECT_FALSE(insert->Read(&ack));
    EXPECT_EQ(insert->Finish().error_code(), grpc::StatusCode::UNAUTHENTICATED);
  }
  // The right tokens: the extractor's from its environment.
  grpc::ClientContext ctx;
  ctx.AddMetadata("authorization", absl::StrCat("Bearer ", kEnvToken));
  v1::DescribeResponse described;
  grpc::Status d = extractor->Describe(&ctx, describe, &described);
  EXPECT_TRUE(d.ok()) << d.error_message();
  EXPECT_EQ(described.record().facts().triangles(), 12u);
}

TEST_F(SecurityE2eTest, HealthNeedsNoToken) {
  for (Server* s : {index_tls_, extractor_tls_}) {
    auto channel =
        grpc::CreateChannel(s->address, Tls(*certs_, certs_->ca_pem));
    absl::StatusOr<int> health = testing::HealthCheck(channel);
    ASSERT_TRUE(health.ok()) << health.status();
    EXPECT_EQ(*health, 1);
  }
}

TEST_F(SecurityE2eTest, TokensFromTheEnvironmentWorkForTheServer) {
  const auto plain = grpc::InsecureChannelCredentials();
  EXPECT_EQ(Stats(index_env_->address, plain).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(Stats(index_env_->address, plain, kFileToken).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_TRUE(Stats(index_env_->address, plain, kEnvToken).ok());
  EXPECT_TRUE(Stats(index_env_->address, plain, "x").ok());
}

TEST_F(SecurityE2eTest, AMessagePastMaxMessageBytesIsResourceExhausted) {
  auto stub = v1::Index::NewStub(grpc::CreateChannel(
      index_env_->address, grpc::InsecureChannelCredentials()));
  grpc::ClientContext ctx;
  ctx.AddMetadata("authorization", absl::StrCat("Bearer ", kEnvToken));
  v1::GetRequest get;
  get.set_id(std::string(70000, 'x'));  // over --max_message_bytes=65536
  v1::GetResponse got;
  grpc::Status s = stub->Get(&ctx, get, &got);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(s.error_message(), HasSubstr("65536"));
}

TEST_F(SecurityE2eTest, TheCliTakesTheCaAndATokenFileOrEnvironment) {
  std::string out;
  // --token_file and --tls_ca, by IP (the certificate's SAN).
  EXPECT_EQ(
      testing::RunCommand(
          {RADISH_CLI_BIN, "stats", "--index=" + index_tls_->address,
           "--tls_ca=" + certs_->ca_pem, "--token_file=" + *client_token_file_},
          &out),
      0)
      << out;
  // RADISH_TOKEN and a name override.
  EXPECT_EQ(testing::RunCommand(
                {"/usr/bin/env", absl::StrCat("RADISH_TOKEN=", kFileToken),
                 RADISH_CLI_BIN, "stats", "--index=" + index_tls_->address,
                 "--tls_ca=" + certs_->ca_pem, "--tls_server_name=localhost"},
                &out),
            0)
      << out;
  EXPECT_EQ(testing::RunCommand(
                {"/usr/bin/env", absl::StrCat("RADISH_TOKEN=", kEnvToken),
                 RADISH_CLI_BIN, "stats", "--index=" + index_env_->address},
                &out),
            0)
      << out;
  // Without a token the refusal says what to pass.
  EXPECT_EQ(
      testing::RunCommand(
          {"/usr/bin/env", "-u", "RADISH_TOKEN", RADISH_CLI_BIN, "stats",
           "--index=" + index_tls_->address, "--tls_ca=" + certs_->ca_pem},
          &out),
      1);
  EXPECT_THAT(out, HasSubstr("--token_file"));
  // Without the CA the TLS server cannot be reached.
  EXPECT_NE(testing::RunCommand(
                {RADISH_CLI_BIN, "stats", "--index=" + index_tls_->address,
                 "--token_file=" + *client_token_file_, "--deadline_s=5"},
                &out),
            0);
  EXPECT_THAT(out, HasSubstr("--tls_ca"));
  // A client certificate for mutual TLS.
  EXPECT_EQ(
      testing::RunCommand(
          {RADISH_CLI_BIN, "stats", "--index=" + index_mtls_->address,
           "--tls_ca=" + certs_->ca_pem, "--tls_cert=" + certs_->client_pem,
           "--tls_key=" + certs_->client_key},
          &out),
      0)
      << out;
  EXPECT_NE(testing::RunCommand(
                {RADISH_CLI_BIN, "stats", "--index=" + index_mtls_->address,
                 "--tls_ca=" + certs_->ca_pem, "--deadline_s=5"},
                &out),
            0);
  // The extractor too: describe over TLS with the token.
  const std::string mesh = certs_->dir + "/box.obj";
  std::ofstream(mesh) << testing::WriteObj(testing::Box({1, 2, 3}));
  EXPECT_EQ(testing::RunCommand(
                {"/usr/bin/env", absl::StrCat("RADISH_TOKEN=", kEnvToken),
                 RADISH_CLI_BIN, "describe", "--json",
                 "--extractor=" + extractor_tls_->address,
                 "--tls_ca=" + certs_->ca_pem, mesh},
                &out),
            0)
      << out;
  EXPECT_THAT(out, HasSubstr("\"triangles\": 12"));
}

TEST(SecurityFlags, BadSecurityFlagsStopTheServersAtStartUp) {
  std::string out;
  EXPECT_EQ(testing::RunCommand({RADISH_INDEX_BIN, "--metrics_listen=",
                                 "--tls_cert=/nonexistent/cert.pem",
                                 "--tls_key=/nonexistent/key.pem",
                                 "--data=" + Scratch() + "/sf"},
                                &out),
            1);
  EXPECT_THAT(out, HasSubstr("--tls_cert /nonexistent/cert.pem"));
  EXPECT_EQ(testing::RunCommand({RADISH_INDEX_BIN, "--metrics_listen=",
                                 "--auth_tokens_file=/nonexistent/tokens",
                                 "--data=" + Scratch() + "/sf"},
                                &out),
            2);
  EXPECT_THAT(out, HasSubstr("--auth_tokens_file /nonexistent/tokens"));
  EXPECT_EQ(testing::RunCommand(
                {RADISH_EXTRACTOR_BIN, "--metrics_listen=",
                 "--max_mesh_bytes=1000000", "--max_message_bytes=1000"},
                &out),
            2);
  EXPECT_THAT(out, HasSubstr("--max_message_bytes 1000"));
  EXPECT_EQ(testing::RunCommand(
                {RADISH_CLI_BIN, "stats", "--token_file=/nonexistent/t"}, &out),
            2);
  EXPECT_THAT(out, HasSubstr("--token_file /nonexistent/t"));
}

TEST(SecurityFlags, HelpListsTheSecurityAndLimitFlags) {
  for (const char* bin : {RADISH_INDEX_BIN, RADISH_EXTRACTOR_BIN}) {
    std::string out;
    testing::RunCommand({bin, "--help"}, &out);
    for (const char* flag :
         {"--tls_cert", "--tls_key", "--tls_client_ca", "--auth_tokens_file",
          "--max_concurrent_calls", "--max_stream_items", "--max_message_bytes",
          "--unary_reserved_calls", "--max_streams_per_client",
          "--stream_idle_timeout", "--max_connections", "--max_connection_idle",
          "--max_connection_age"}) {
      EXPECT_THAT(out, HasSubstr(flag)) << bin;
    }
    EXPECT_THAT(out, Not(HasSubstr("--token_file"))) << bin;
  }
  std::string out;
  EXPECT_EQ(testing::RunCommand({RADISH_CLI_BIN, "help", "services"}, &out), 0);
  for (const char* flag : {"--tls_ca", "--tls_cert", "--tls_key",
                           "--tls_server_name", "--token_file"}) {
    EXPECT_THAT(out, HasSubstr(flag));
  }
}

}  // namespace
}  // namespace radish
