// Hostile clients and bad start-up input against the real radish-index and
// radish-extractor binaries (issue 18): a second server on a busy port, bad
// --listen values and TLS files, token lists that hold no token, a flood of
// TCP connections under a low file-descriptor limit, idle streams from one
// client, and streams that crowd out unary calls. Each case starts its own
// servers on free loopback ports.
#include <arpa/inet.h>
#include <fcntl.h>
#include <grpcpp/grpcpp.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "radish/v1/extractor.grpc.pb.h"
#include "radish/v1/index.grpc.pb.h"
#include "tests/e2e/test_certs.h"
#include "tests/services/index/index_test_util.h"
#include "tests/testing/grpc_health.h"
#include "tests/testing/mesh_factory.h"
#include "tests/testing/mesh_writers.h"
#include "tests/testing/subprocess.h"

namespace radish {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using Clock = std::chrono::steady_clock;

constexpr int kServing = 1;
constexpr int kNotServing = 2;

// This process's own folder: CTest runs the tests of this file in parallel,
// each as its own process.
std::string Scratch() {
  static const std::string dir = [] {
    std::string d =
        absl::StrCat(::testing::TempDir(), "/hostile-clients-", getpid());
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// A channel whose reconnect backoff is short: health checks race start-up.
std::shared_ptr<grpc::Channel> FastChannel(const std::string& address) {
  grpc::ChannelArguments args;
  args.SetInt(GRPC_ARG_INITIAL_RECONNECT_BACKOFF_MS, 50);
  args.SetInt(GRPC_ARG_MIN_RECONNECT_BACKOFF_MS, 50);
  args.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS, 200);
  return grpc::CreateCustomChannel(address, grpc::InsecureChannelCredentials(),
                                   args);
}

// How to start a server: its binary, flags, environment and an optional
// shell prefix (e.g. "ulimit -n 256") run before it.
struct Launch {
  std::string binary;
  std::string name;  // for the log and data directory
  std::vector<std::string> flags;
  std::vector<std::string> env;  // NAME=VALUE
  std::string shell;             // run by /bin/sh before exec'ing the binary
  // --listen: 127.0.0.1 on a free port unless set.
  std::string listen;
};

struct Child {
  std::string address;  // where clients dial
  std::string log_path;
  std::unique_ptr<testing::Subprocess> process;

  std::string Log() const { return ReadFile(log_path); }
  std::shared_ptr<grpc::Channel> Channel() const {
    return FastChannel(address);
  }
};

std::unique_ptr<Child> Start(Launch launch) {
  auto child = std::make_unique<Child>();
  if (launch.listen.empty()) {
    launch.listen = absl::StrCat("127.0.0.1:", testing::FreeLoopbackPort());
  }
  child->address = launch.listen;
  child->log_path = absl::StrCat(
      Scratch(), "/", launch.name, "-",
      std::filesystem::path(launch.binary).filename().string(), ".log");
  std::vector<std::string> argv = {"/usr/bin/env"};
  argv.insert(argv.end(), launch.env.begin(), launch.env.end());
  if (!launch.shell.empty()) {
    for (const char* a : {"/bin/sh", "-c"}) argv.push_back(a);
    argv.push_back(launch.shell + " && exec \"$0\" \"$@\"");
  }
  argv.push_back(launch.binary);
  argv.push_back("--listen=" + launch.listen);
  // No metrics port: parallel tests would fight over the default one.
  argv.push_back("--metrics_listen=");
  if (launch.binary == RADISH_INDEX_BIN) {
    const std::string data = absl::StrCat(Scratch(), "/data-", launch.name);
    std::filesystem::remove_all(data);
    argv.push_back("--data=" + data);
  } else {
    argv.push_back("--workers=1");
    argv.push_back("--renderer=cpu");
  }
  argv.insert(argv.end(), launch.flags.begin(), launch.flags.end());
  child->process = std::make_unique<testing::Subprocess>(argv, child->log_path);
  return child;
}

std::unique_ptr<Child> StartIndex(const std::string& name,
                                  std::vector<std::string> flags = {}) {
  return Start(
      {.binary = RADISH_INDEX_BIN, .name = name, .flags = std::move(flags)});
}

std::unique_ptr<Child> StartExtractor(const std::string& name,
                                      std::vector<std::string> flags = {}) {
  return Start({.binary = RADISH_EXTRACTOR_BIN,
                .name = name,
                .flags = std::move(flags)});
}

// "" once `child` answers SERVING on `channel`, else why not.
std::string WaitServing(
    Child& child, const std::shared_ptr<grpc::Channel>& channel,
    std::chrono::seconds timeout = std::chrono::seconds(30)) {
  const auto end = Clock::now() + timeout;
  while (Clock::now() < end) {
    absl::StatusOr<int> s =
        testing::HealthCheck(channel, std::chrono::milliseconds(300));
    if (s.ok() && *s == kServing) return "";
    if (std::optional<int> rc =
            child.process->Wait(std::chrono::milliseconds(50))) {
      return absl::StrCat("exited with status ", *rc, ":\n", child.Log());
    }
  }
  return absl::StrCat("not SERVING after ", timeout.count(), " s:\n",
                      child.Log());
}

std::string WaitServing(Child& child) {
  return WaitServing(child, child.Channel());
}

// Polls health until it is `want` or `timeout` passes; the last answer.
int WaitHealth(const std::shared_ptr<grpc::Channel>& channel, int want,
               std::chrono::milliseconds timeout) {
  const auto end = Clock::now() + timeout;
  int last = -1;
  do {
    absl::StatusOr<int> s =
        testing::HealthCheck(channel, std::chrono::milliseconds(500));
    last = s.ok() ? *s : -1;
    if (last == want) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  } while (Clock::now() < end);
  return last;
}

// Runs `launch` and waits for it to exit: its exit code (nullopt: still
// running after 20 s, then killed) and log.
std::pair<std::optional<int>, std::string> RunToExit(Launch launch) {
  std::unique_ptr<Child> child = Start(std::move(launch));
  std::optional<int> rc = child->process->Wait(std::chrono::seconds(20));
  return {rc, child->Log()};
}

std::unique_ptr<grpc::ClientContext> Deadline(std::chrono::seconds s) {
  auto ctx = std::make_unique<grpc::ClientContext>();
  ctx->set_deadline(std::chrono::system_clock::now() + s);
  return ctx;
}

grpc::Status Stats(const std::shared_ptr<grpc::Channel>& channel) {
  auto stub = v1::Index::NewStub(channel);
  v1::StatsResponse stats;
  return stub->Stats(Deadline(std::chrono::seconds(10)).get(), {}, &stats);
}

v1::MeshData BoxMesh() {
  v1::MeshData mesh;
  mesh.set_data(testing::WriteObj(testing::Box({1, 2, 3})));
  mesh.set_filename("box.obj");
  return mesh;
}

// `n` Insert streams on one channel that send nothing, opened with the async
// API so that none blocks the test: the server refuses some at once and
// holds the rest open until the destructor cancels them.
class IdleInsertStreams {
 public:
  IdleInsertStreams(const std::shared_ptr<grpc::Channel>& channel, int n)
      : stub_(v1::Index::NewStub(channel)), streams_(n) {
    for (int i = 0; i < n; ++i) {
      Stream& s = streams_[i];
      s.ctx.set_deadline(std::chrono::system_clock::now() +
                         std::chrono::seconds(60));
      s.stream = stub_->AsyncInsert(&s.ctx, &cq_, Tag(i, kStarted));
    }
    int started = 0;
    while (started < n) {
      void* tag;
      bool ok;
      if (!cq_.Next(&tag, &ok)) break;
      ++started;
    }
    for (int i = 0; i < n; ++i) {
      streams_[i].stream->Finish(&streams_[i].status, Tag(i, kFinished));
    }
  }

  ~IdleInsertStreams() {
    for (Stream& s : streams_) {
      if (!s.finished) s.ctx.TryCancel();
    }
    Collect(std::chrono::seconds(30), static_cast<int>(streams_.size()));
    cq_.Shutdown();
    void* tag;
    bool ok;
    while (cq_.Next(&tag, &ok)) {
    }
  }

  // Waits up to `wait` for streams to finish; the statuses of all that have
  // finished so far.
  std::vector<grpc::Status> Finished(std::chrono::milliseconds wait) {
    Collect(wait, static_cast<int>(streams_.size()));
    std::vector<grpc::Status> out;
    for (const Stream& s : streams_) {
      if (s.finished) out.push_back(s.status);
    }
    return out;
  }

  int open() const {
    int n = 0;
    for (const Stream& s : streams_) n += s.finished ? 0 : 1;
    return n;
  }

  // Cancels the first `n` streams still open and waits for them to end.
  void Cancel(int n) {
    int want = static_cast<int>(streams_.size()) - open();
    for (Stream& s : streams_) {
      if (n == 0) break;
      if (s.finished) continue;
      s.ctx.TryCancel();
      --n;
      ++want;
    }
    Collect(std::chrono::seconds(10), want);
  }

 private:
  enum Kind { kStarted = 0, kFinished = 1 };
  struct Stream {
    grpc::ClientContext ctx;
    std::unique_ptr<
        grpc::ClientAsyncReaderWriter<v1::InsertRequest, v1::InsertResponse>>
        stream;
    grpc::Status status;
    bool finished = false;
  };

  static void* Tag(int i, Kind k) {
    return reinterpret_cast<void*>(static_cast<intptr_t>(2 * i + k));
  }

  // Takes finish events until `finished` streams have finished or `wait`
  // passes.
  void Collect(std::chrono::milliseconds wait, int finished) {
    const auto end = std::chrono::system_clock::now() + wait;
    while (static_cast<int>(streams_.size()) - open() < finished) {
      void* tag;
      bool ok;
      grpc::CompletionQueue::NextStatus st = cq_.AsyncNext(&tag, &ok, end);
      if (st != grpc::CompletionQueue::GOT_EVENT) return;
      const intptr_t t = reinterpret_cast<intptr_t>(tag);
      if (t % 2 == kFinished) streams_[t / 2].finished = true;
    }
  }

  std::unique_ptr<v1::Index::Stub> stub_;
  grpc::CompletionQueue cq_;
  std::vector<Stream> streams_;
};

// --- start-up --------------------------------------------------------------

TEST(HostileClients, ASecondServerOnABusyPortFailsToStart) {
  std::unique_ptr<Child> first = StartIndex("busy-first");
  ASSERT_EQ(WaitServing(*first), "");
  const std::string address = first->address;
  for (const std::string bin : {RADISH_INDEX_BIN, RADISH_EXTRACTOR_BIN}) {
    SCOPED_TRACE(bin);
    auto [rc, log] =
        RunToExit({.binary = bin, .name = "busy-second", .listen = address});
    ASSERT_TRUE(rc.has_value())
        << "a second server started on " << address << ":\n"
        << log;
    EXPECT_EQ(*rc, 1) << log;
    EXPECT_THAT(log, HasSubstr("address already in use")) << log;
    EXPECT_THAT(log, HasSubstr(address)) << log;
  }
  // The first one is untouched and takes every connection.
  for (int i = 0; i < 5; ++i) {
    grpc::Status s = Stats(FastChannel(address));
    EXPECT_TRUE(s.ok()) << s.error_message();
  }
}

TEST(HostileClients, ListenAddressesOutOfRangeOrMalformedAreRefused) {
  for (const std::string bad :
       {"127.0.0.1:99999", "127.0.0.1:65536", "127.0.0.1:0", "127.0.0.1:-1",
        "127.0.0.1", "127.0.0.1:", ":50051", "[::1:50051", "127.0.0.1:50x",
        "999.0.0.1:50051"}) {
    SCOPED_TRACE(bad);
    auto [rc, log] = RunToExit(
        {.binary = RADISH_EXTRACTOR_BIN, .name = "bad-listen", .listen = bad});
    ASSERT_TRUE(rc.has_value()) << "started on --listen " << bad << ":\n"
                                << log;
    EXPECT_EQ(*rc, 2) << log;
    EXPECT_THAT(log, HasSubstr("--listen " + bad)) << log;
  }
  auto [rc, log] = RunToExit({.binary = RADISH_INDEX_BIN,
                              .name = "bad-metrics-listen",
                              .flags = {"--metrics_listen=127.0.0.1:70000"}});
  ASSERT_TRUE(rc.has_value()) << log;
  EXPECT_EQ(*rc, 2) << log;
  EXPECT_THAT(log, HasSubstr("--metrics_listen 127.0.0.1:70000")) << log;
}

TEST(HostileClients, TokenListsThatHoldNoTokenAreRefused) {
  for (const std::string value : {",", " , ", "", " ,, "}) {
    SCOPED_TRACE("RADISH_AUTH_TOKENS='" + value + "'");
    for (const std::string bin : {RADISH_INDEX_BIN, RADISH_EXTRACTOR_BIN}) {
      auto [rc, log] = RunToExit({.binary = bin,
                                  .name = "empty-tokens",
                                  .env = {"RADISH_AUTH_TOKENS=" + value}});
      ASSERT_TRUE(rc.has_value()) << "started without authentication:\n" << log;
      EXPECT_EQ(*rc, 2) << log;
      EXPECT_THAT(log, HasSubstr("RADISH_AUTH_TOKENS")) << log;
      EXPECT_THAT(log, HasSubstr("no token")) << log;
    }
  }
}

TEST(HostileClients, TlsFilesThatDoNotFitAreNamedAsTlsErrors) {
  absl::StatusOr<testing::TestCerts> certs =
      testing::MakeTestCerts(Scratch() + "/certs");
  ASSERT_TRUE(certs.ok()) << certs.status();
  const std::string garbage = certs->dir + "/garbage.pem";
  std::ofstream(garbage) << "-----BEGIN CERTIFICATE-----\nbm90IGEgY2VydA==\n"
                            "-----END CERTIFICATE-----\n";
  struct Case {
    std::string cert, key, want_file, want;
  };
  for (const Case& c : std::vector<Case>{
           // The client's key with the server's certificate.
           {certs->server_pem, certs->client_key, certs->client_key,
            "does not match"},
           {garbage, certs->server_key, garbage, "--tls_cert"},
           // A certificate where the key should be.
           {certs->server_pem, certs->server_pem, certs->server_pem,
            "--tls_key"},
       }) {
    SCOPED_TRACE(c.cert + " / " + c.key);
    for (const std::string bin : {RADISH_INDEX_BIN, RADISH_EXTRACTOR_BIN}) {
      auto [rc, log] =
          RunToExit({.binary = bin,
                     .name = "bad-tls",
                     .flags = {"--tls_cert=" + c.cert, "--tls_key=" + c.key}});
      ASSERT_TRUE(rc.has_value()) << log;
      EXPECT_NE(*rc, 0) << log;
      EXPECT_THAT(log, HasSubstr(c.want)) << log;
      EXPECT_THAT(log, HasSubstr(c.want_file)) << log;
      EXPECT_THAT(log, Not(HasSubstr("in use"))) << log;
    }
  }
}

// --- connections -----------------------------------------------------------

// Opens `n` TCP connections to 127.0.0.1:port that never say anything (the
// kernel completes the handshake whether or not the server accepts them).
std::vector<int> HalfOpenConnections(int port, int n) {
  std::vector<int> fds;
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = htons(static_cast<uint16_t>(port));
  for (int i = 0; i < n; ++i) {
    int fd = socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (fd < 0) break;
    connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr));
    fds.push_back(fd);
  }
  return fds;
}

int PortOf(const std::string& address) {
  return std::stoi(address.substr(address.rfind(':') + 1));
}

TEST(HostileClients, AFloodOfConnectionsUnderALowFdLimitLeavesItServing) {
  // Hard limit 300: the server can raise its soft limit of 100 only that
  // far, and 350 half-open connections are more than it has descriptors.
  std::unique_ptr<Child> index =
      Start({.binary = RADISH_INDEX_BIN,
             .name = "fd-flood",
             .shell = "ulimit -S -n 100 && ulimit -H -n 300"});
  ASSERT_EQ(WaitServing(*index), "");
  const std::string log = index->Log();
  EXPECT_THAT(log, HasSubstr("file descriptors")) << log;
  EXPECT_THAT(log, HasSubstr("100")) << log;
  EXPECT_THAT(log, HasSubstr("300")) << log;

  std::vector<int> flood = HalfOpenConnections(PortOf(index->address), 350);
  ASSERT_EQ(flood.size(), 350u);
  // Long enough for the server to accept (and shed) what it can.
  std::this_thread::sleep_for(std::chrono::seconds(2));
  for (int fd : flood) close(fd);

  // Once the flood is gone the server accepts again, within seconds.
  auto channel = index->Channel();
  EXPECT_EQ(WaitHealth(channel, kServing, std::chrono::seconds(10)), kServing)
      << index->Log();
  grpc::Status s = Stats(channel);
  EXPECT_TRUE(s.ok()) << s.error_message() << "\n" << index->Log();
}

// --- streams ---------------------------------------------------------------

TEST(HostileClients, IdleStreamsOfOneClientLeaveTheServerToEveryoneElse) {
  // Dual-stack, so that a second client can come from another address (::1)
  // than the flood (127.0.0.1).
  const int port = testing::FreeLoopbackPort();
  std::unique_ptr<Child> index = Start({.binary = RADISH_INDEX_BIN,
                                        .name = "idle-flood",
                                        .listen = absl::StrCat("[::]:", port)});
  auto v4 = FastChannel(absl::StrCat("127.0.0.1:", port));
  ASSERT_EQ(WaitServing(*index, v4), "");

  // 1,030 streams from one client, as many as broke the old server.
  IdleInsertStreams flood(v4, 1030);
  std::vector<grpc::Status> refused = flood.Finished(std::chrono::seconds(3));
  EXPECT_EQ(flood.open(), 64);  // --max_streams_per_client's default
  ASSERT_EQ(refused.size(), 1030u - flood.open());
  for (const grpc::Status& s : refused) {
    EXPECT_EQ(s.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
    EXPECT_THAT(s.error_message(), HasSubstr("--max_streams_per_client 64"));
  }
  // Unary calls, from that client too, and health.
  grpc::Status s = Stats(v4);
  EXPECT_TRUE(s.ok()) << s.error_message();
  EXPECT_EQ(WaitHealth(v4, kServing, std::chrono::seconds(1)), kServing);

  // Another client's stream gets through.
  auto v6 = FastChannel(absl::StrCat("[::1]:", port));
  if (!testing::HealthCheck(v6).ok()) {
    GTEST_SKIP() << "no IPv6 loopback here: the second client is not tried";
  }
  auto stub = v1::Index::NewStub(v6);
  auto ctx = Deadline(std::chrono::seconds(20));
  auto stream = stub->Insert(ctx.get());
  std::mt19937 rng(3);
  ASSERT_TRUE(stream->Write(
      testing::InsertOf("v6-item", testing::RandomDescriptor(rng))));
  v1::InsertResponse ack;
  ASSERT_TRUE(stream->Read(&ack));
  EXPECT_FALSE(ack.has_error()) << ack.error().message();
  ASSERT_TRUE(stream->WritesDone());
  EXPECT_FALSE(stream->Read(&ack));
  s = stream->Finish();
  EXPECT_TRUE(s.ok()) << s.error_message();
}

TEST(HostileClients, StreamsCannotTakeTheSlotsReservedForUnaryCalls) {
  std::unique_ptr<Child> index = StartIndex(
      "reserve", {"--max_concurrent_calls=16", "--unary_reserved_calls=4",
                  "--max_streams_per_client=0"});
  ASSERT_EQ(WaitServing(*index), "");
  auto channel = index->Channel();
  IdleInsertStreams streams(channel, 16);
  std::vector<grpc::Status> refused = streams.Finished(std::chrono::seconds(3));
  EXPECT_EQ(streams.open(), 12);
  ASSERT_EQ(refused.size(), 4u);
  for (const grpc::Status& s : refused) {
    EXPECT_EQ(s.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
    EXPECT_THAT(s.error_message(), HasSubstr("--unary_reserved_calls 4"));
  }
  for (int i = 0; i < 3; ++i) {
    grpc::Status s = Stats(channel);
    EXPECT_TRUE(s.ok()) << s.error_message();
  }
  EXPECT_EQ(WaitHealth(channel, kServing, std::chrono::seconds(1)), kServing);
}

TEST(HostileClients, HealthIsNotServingWhileEveryCallSlotIsTaken) {
  std::unique_ptr<Child> index = StartIndex(
      "saturated", {"--max_concurrent_calls=4", "--unary_reserved_calls=0",
                    "--max_streams_per_client=0"});
  ASSERT_EQ(WaitServing(*index), "");
  auto channel = index->Channel();
  IdleInsertStreams streams(channel, 4);
  EXPECT_TRUE(streams.Finished(std::chrono::milliseconds(500)).empty());
  EXPECT_EQ(WaitHealth(channel, kNotServing, std::chrono::seconds(5)),
            kNotServing);
  EXPECT_EQ(Stats(channel).error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  streams.Cancel(1);
  EXPECT_EQ(WaitHealth(channel, kServing, std::chrono::seconds(5)), kServing);
  grpc::Status s = Stats(channel);
  EXPECT_TRUE(s.ok()) << s.error_message();
}

TEST(HostileClients, StreamsThatSendNothingEndAfterTheIdleTimeout) {
  std::unique_ptr<Child> index =
      StartIndex("idle-timeout", {"--stream_idle_timeout=1s"});
  std::unique_ptr<Child> extractor =
      StartExtractor("idle-timeout", {"--stream_idle_timeout=1s"});
  ASSERT_EQ(WaitServing(*index), "");
  ASSERT_EQ(WaitServing(*extractor), "");
  auto index_stub = v1::Index::NewStub(index->Channel());
  auto extractor_stub = v1::Extractor::NewStub(extractor->Channel());
  std::mt19937 rng(4);

  auto expect_idle_end = [](grpc::Status s, Clock::time_point since) {
    EXPECT_EQ(s.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED)
        << s.error_message();
    EXPECT_THAT(s.error_message(), HasSubstr("--stream_idle_timeout"));
    EXPECT_LT(Clock::now() - since, std::chrono::seconds(10));
  };
  {
    SCOPED_TRACE("an Insert stream that never sends");
    auto ctx = Deadline(std::chrono::seconds(30));
    const auto start = Clock::now();
    auto stream = index_stub->Insert(ctx.get());
    v1::InsertResponse ack;
    EXPECT_FALSE(stream->Read(&ack));
    expect_idle_end(stream->Finish(), start);
  }
  {
    SCOPED_TRACE("an Insert stream that goes quiet after one item");
    auto ctx = Deadline(std::chrono::seconds(30));
    auto stream = index_stub->Insert(ctx.get());
    ASSERT_TRUE(stream->Write(
        testing::InsertOf("quiet", testing::RandomDescriptor(rng))));
    v1::InsertResponse ack;
    ASSERT_TRUE(stream->Read(&ack));
    EXPECT_FALSE(ack.has_error()) << ack.error().message();
    const auto start = Clock::now();
    EXPECT_FALSE(stream->Read(&ack));
    expect_idle_end(stream->Finish(), start);
  }
  {
    SCOPED_TRACE("a DescribeStream that never sends");
    auto ctx = Deadline(std::chrono::seconds(30));
    const auto start = Clock::now();
    auto stream = extractor_stub->DescribeStream(ctx.get());
    v1::DescribeStreamResponse response;
    EXPECT_FALSE(stream->Read(&response));
    expect_idle_end(stream->Finish(), start);
  }
  {
    SCOPED_TRACE("a DescribeStream whose client sends and never reads");
    auto ctx = Deadline(std::chrono::seconds(30));
    const auto start = Clock::now();
    auto stream = extractor_stub->DescribeStream(ctx.get());
    v1::DescribeStreamRequest request;
    *request.mutable_mesh() = BoxMesh();
    // The server stops reading once its answers go unread, the writes here
    // block, and a timeout later the server cancels the stream.
    int written = 0;
    while (written < 100'000 && stream->Write(request)) ++written;
    EXPECT_LT(written, 100'000);
    EXPECT_LT(Clock::now() - start, std::chrono::seconds(15));
    // What arrived before the cancellation, then the status.
    v1::DescribeStreamResponse response;
    while (stream->Read(&response)) {
    }
    EXPECT_EQ(stream->Finish().error_code(), grpc::StatusCode::CANCELLED);
  }
  {
    SCOPED_TRACE("a slow but steady Insert stream is left alone");
    auto ctx = Deadline(std::chrono::seconds(30));
    auto stream = index_stub->Insert(ctx.get());
    for (int i = 0; i < 6; ++i) {
      ASSERT_TRUE(stream->Write(testing::InsertOf(
          absl::StrCat("steady-", i), testing::RandomDescriptor(rng))));
      v1::InsertResponse ack;
      ASSERT_TRUE(stream->Read(&ack));
      EXPECT_FALSE(ack.has_error()) << ack.error().message();
      std::this_thread::sleep_for(std::chrono::milliseconds(400));
    }
    ASSERT_TRUE(stream->WritesDone());
    grpc::Status s = stream->Finish();
    EXPECT_TRUE(s.ok()) << s.error_message();
  }
}

TEST(HostileClients, DescribeStreamsDoNotStarveUnaryDescribe) {
  std::unique_ptr<Child> extractor = StartExtractor("starve");
  ASSERT_EQ(WaitServing(*extractor), "");
  auto channel = extractor->Channel();
  auto stub = v1::Extractor::NewStub(channel);

  // 100 streams from one client, each describing boxes one after another.
  constexpr int kStreams = 100;
  std::atomic<bool> stop{false};
  std::atomic<int> answered{0};  // streams with at least one response
  std::vector<std::thread> streams;
  for (int i = 0; i < kStreams; ++i) {
    streams.emplace_back([&, i] {
      grpc::ClientContext ctx;
      ctx.set_deadline(std::chrono::system_clock::now() +
                       std::chrono::seconds(120));
      auto stream = stub->DescribeStream(&ctx);
      v1::DescribeStreamRequest request;
      *request.mutable_mesh() = BoxMesh();
      v1::DescribeStreamResponse response;
      bool first = true;
      for (int n = 0; !stop.load(); ++n) {
        request.set_tag(absl::StrCat(i, "-", n));
        if (!stream->Write(request) || !stream->Read(&response)) break;
        if (first) ++answered;
        first = false;
      }
      stream->WritesDone();
      while (stream->Read(&response)) {
      }
      stream->Finish();
    });
  }
  const auto end = Clock::now() + std::chrono::seconds(30);
  while (answered.load() < 32 && Clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_GE(answered.load(), 32);

  v1::DescribeRequest request;
  *request.mutable_mesh() = BoxMesh();
  for (int i = 0; i < 5; ++i) {
    v1::DescribeResponse response;
    grpc::Status s = stub->Describe(Deadline(std::chrono::seconds(20)).get(),
                                    request, &response);
    EXPECT_TRUE(s.ok()) << s.error_message();
    EXPECT_EQ(response.record().facts().triangles(), 12u);
  }
  stop = true;
  for (std::thread& t : streams) t.join();
}

}  // namespace
}  // namespace radish
