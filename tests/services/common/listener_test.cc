#include "services/common/listener.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <grpcpp/generic/async_generic_service.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/testing/grpc_health.h"
#include "tests/testing/subprocess.h"

namespace radish {
namespace {

using ::testing::HasSubstr;

TEST(ParseListenAddress, TakesHostPortBracketedIpv6AndUnixSockets) {
  absl::StatusOr<ListenAddress> a =
      ParseListenAddress("127.0.0.1:50051", "--listen");
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_EQ(a->host, "127.0.0.1");
  EXPECT_EQ(a->port, 50051);
  a = ParseListenAddress("[::]:1", "--listen");
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_EQ(a->host, "::");
  EXPECT_EQ(a->port, 1);
  a = ParseListenAddress("index.internal:65535", "--listen");
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_EQ(a->host, "index.internal");
  EXPECT_EQ(a->port, 65535);
  a = ParseListenAddress("unix:/run/radish.sock", "--listen");
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_EQ(a->unix_path, "/run/radish.sock");
}

TEST(ParseListenAddress, RefusesPortsOutOfRangeAndMalformedAddresses) {
  for (const char* bad :
       {"127.0.0.1:99999", "127.0.0.1:65536", "127.0.0.1:0", "127.0.0.1:-1",
        "127.0.0.1:+80", "127.0.0.1:080000", "127.0.0.1", "127.0.0.1:",
        ":50051", "[::1:50051", "[::1]50051", "[nonsense]:1", "::1:50051",
        "127.0.0.1:50x", "999.0.0.1:50051", "1.2.3:80", "unix:", ""}) {
    absl::StatusOr<ListenAddress> a = ParseListenAddress(bad, "--listen");
    ASSERT_FALSE(a.ok()) << bad;
    EXPECT_EQ(a.status().code(), absl::StatusCode::kInvalidArgument) << bad;
    EXPECT_THAT(a.status().message(),
                HasSubstr(absl::StrCat("--listen ", bad)));
  }
  EXPECT_THAT(ParseListenAddress("127.0.0.1:99999", "--metrics_listen")
                  .status()
                  .message(),
              HasSubstr("1..65535"));
}

TEST(ConnectionBudget, LeavesAReserveBelowTheLimit) {
  EXPECT_EQ(ConnectionBudget(100, 4096), 50);
  EXPECT_EQ(ConnectionBudget(300, 4096), 236);
  EXPECT_EQ(ConnectionBudget(1024, 4096), 896);
  EXPECT_EQ(ConnectionBudget(65536, 4096), 4096);
  EXPECT_EQ(ConnectionBudget(65536, 10), 10);
  EXPECT_EQ(ConnectionBudget(2, 4096), 1);
}

TEST(RaiseFileDescriptorLimit, RaisesTheSoftLimitToTheHardOne) {
  rlimit limit;
  ASSERT_EQ(getrlimit(RLIMIT_NOFILE, &limit), 0);
  if (limit.rlim_max == RLIM_INFINITY || limit.rlim_max < 64) {
    GTEST_SKIP() << "hard limit " << limit.rlim_max;
  }
  rlimit lowered = limit;
  lowered.rlim_cur = 32;
  ASSERT_EQ(setrlimit(RLIMIT_NOFILE, &lowered), 0);
  const FileDescriptorLimit fds = RaiseFileDescriptorLimit();
  EXPECT_EQ(fds.before, 32u);
  EXPECT_EQ(fds.soft, limit.rlim_max);
  EXPECT_EQ(fds.hard, limit.rlim_max);
  ASSERT_EQ(getrlimit(RLIMIT_NOFILE, &lowered), 0);
  EXPECT_EQ(lowered.rlim_cur, limit.rlim_max);
}

ListenAddress Loopback(int port) { return {.host = "127.0.0.1", .port = port}; }

TEST(Listener, ASecondBindOnTheSamePortIsAddressInUse) {
  const int port = testing::FreeLoopbackPort();
  const std::string shown = absl::StrCat("127.0.0.1:", port);
  absl::StatusOr<std::unique_ptr<Listener>> first =
      Listener::Bind(Loopback(port), shown);
  ASSERT_TRUE(first.ok()) << first.status();
  absl::StatusOr<std::unique_ptr<Listener>> second =
      Listener::Bind(Loopback(port), shown);
  ASSERT_FALSE(second.ok());
  EXPECT_EQ(second.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_THAT(second.status().message(),
              HasSubstr(shown + ": address already in use"));
  // Once the first has gone the port is free again at once.
  (*first)->Stop();
  first->reset();
  EXPECT_TRUE(Listener::Bind(Loopback(port), shown).ok());
}

TEST(Listener, AUnixSocketInUseIsRefusedAndALeftoverOneReused) {
  const std::string path =
      absl::StrCat(::testing::TempDir(), "/listener-", getpid(), ".sock");
  const ListenAddress address = {.unix_path = path};
  absl::StatusOr<std::unique_ptr<Listener>> first =
      Listener::Bind(address, "unix:" + path);
  ASSERT_TRUE(first.ok()) << first.status();
  absl::StatusOr<std::unique_ptr<Listener>> second =
      Listener::Bind(address, "unix:" + path);
  ASSERT_FALSE(second.ok());
  EXPECT_THAT(second.status().message(), HasSubstr("address already in use"));
  (*first)->Stop();  // removes the file
  EXPECT_NE(access(path.c_str(), F_OK), 0);

  // A socket file nobody listens on (a crashed server's) is taken over.
  int fd = socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un un{};
  un.sun_family = AF_UNIX;
  std::strncpy(un.sun_path, path.c_str(), sizeof(un.sun_path) - 1);
  ASSERT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&un), sizeof(un)), 0);
  close(fd);
  absl::StatusOr<std::unique_ptr<Listener>> again =
      Listener::Bind(address, "unix:" + path);
  EXPECT_TRUE(again.ok()) << again.status();
}

TEST(Listener, AnAddressOfAnotherMachineIsNamed) {
  absl::StatusOr<std::unique_ptr<Listener>> l =
      Listener::Bind({.host = "192.0.2.1", .port = 50051}, "192.0.2.1:50051");
  ASSERT_FALSE(l.ok());
  EXPECT_THAT(l.status().message(), HasSubstr("not an address of this"));
}

// A gRPC server fed by a Listener, as RunServer builds it.
class ListenerServerTest : public ::testing::Test {
 protected:
  void Start(int max_connections) {
    port_ = testing::FreeLoopbackPort();
    absl::StatusOr<std::unique_ptr<Listener>> l =
        Listener::Bind(Loopback(port_), Address());
    ASSERT_TRUE(l.ok()) << l.status();
    listener_ = *std::move(l);
    grpc::EnableDefaultHealthCheckService(true);
    grpc::ServerBuilder builder;
    // Some service, so that the server has a queue to poll.
    builder.RegisterCallbackGenericService(&generic_);
    acceptor_ = builder.experimental().AddExternalConnectionAcceptor(
        grpc::ServerBuilder::experimental_type::ExternalConnectionType::FROM_FD,
        grpc::InsecureServerCredentials());
    server_ = builder.BuildAndStart();
    ASSERT_NE(server_, nullptr);
    listener_->Serve(acceptor_.get(), max_connections, "test");
  }

  void TearDown() override {
    if (listener_) listener_->Stop();
    if (server_) server_->Shutdown(std::chrono::system_clock::now());
  }

  std::string Address() const { return absl::StrCat("127.0.0.1:", port_); }

  // n client sockets, not yet connected.
  static std::vector<int> Sockets(int n) {
    std::vector<int> fds;
    for (int i = 0; i < n; ++i) {
      const int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
      EXPECT_GE(fd, 0) << "socket " << i;
      fds.push_back(fd);
    }
    return fds;
  }

  // Connects each of `fds` to the server (no new descriptor is needed).
  void ConnectEach(const std::vector<int>& fds) {
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    addr.sin_port = htons(static_cast<uint16_t>(port_));
    for (int fd : fds) {
      EXPECT_EQ(connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)),
                0);
    }
  }

  std::vector<int> Connect(int n) {
    std::vector<int> fds = Sockets(n);
    ConnectEach(fds);
    return fds;
  }

  // True when the server closed `fd` (EOF or reset) within a second.
  static bool ClosedByServer(int fd) {
    pollfd p = {fd, POLLIN, 0};
    if (poll(&p, 1, 1000) != 1) return false;
    char byte;
    return recv(fd, &byte, 1, MSG_DONTWAIT) <= 0;
  }

  bool Healthy() {
    auto channel =
        grpc::CreateChannel(Address(), grpc::InsecureChannelCredentials());
    for (int i = 0; i < 50; ++i) {
      absl::StatusOr<int> s =
          testing::HealthCheck(channel, std::chrono::milliseconds(200));
      if (s.ok() && *s == 1) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  }

  int port_ = 0;
  grpc::CallbackGenericService generic_;
  std::unique_ptr<Listener> listener_;
  std::unique_ptr<grpc::experimental::ExternalConnectionAcceptor> acceptor_;
  std::unique_ptr<grpc::Server> server_;
};

TEST_F(ListenerServerTest, ServesGrpcThroughTheAcceptor) {
  Start(16);
  EXPECT_TRUE(Healthy());
  EXPECT_GE(listener_->open_connections(), 1);
}

TEST_F(ListenerServerTest, ConnectionsPastTheLimitAreClosedAtOnce) {
  Start(3);
  std::vector<int> fds = Connect(5);
  int closed = 0;
  for (int fd : fds) closed += ClosedByServer(fd) ? 1 : 0;
  EXPECT_EQ(closed, 2);
  EXPECT_EQ(listener_->open_connections(), 3);
  EXPECT_EQ(listener_->shed(), 2u);
  // Once they are gone, there is room again.
  for (int fd : fds) close(fd);
  for (int i = 0; i < 300 && listener_->open_connections() > 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(listener_->open_connections(), 0);
  EXPECT_TRUE(Healthy());
}

TEST_F(ListenerServerTest, RunningOutOfDescriptorsShedsAndKeepsListening) {
  Start(1000);
  ASSERT_TRUE(Healthy());
  rlimit limit;
  ASSERT_EQ(getrlimit(RLIMIT_NOFILE, &limit), 0);
  // The test's own sockets (the client ends) are made first; then the
  // limit leaves room for only a few of the server's ends, so its accepts
  // run out while the clients connect (connecting takes no descriptor).
  std::vector<int> fds = Sockets(30);
  {
    rlimit low = limit;
    int in_use = 0;
    for (int fd = 0; fd < 4096; ++fd) in_use += fcntl(fd, F_GETFD) != -1;
    low.rlim_cur = static_cast<rlim_t>(in_use + 5);
    ASSERT_EQ(setrlimit(RLIMIT_NOFILE, &low), 0);
    ConnectEach(fds);  // past the first few, the server's accepts fail
    // Until the listener has met the limit (under load its thread may take
    // a while to try an accept), with a generous bound.
    for (int i = 0; i < 200 && listener_->shed() == 0; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    for (int fd : fds) close(fd);
    ASSERT_EQ(setrlimit(RLIMIT_NOFILE, &limit), 0);
  }
  EXPECT_GT(listener_->shed(), 0u);
  EXPECT_TRUE(Healthy());  // gRPC's own listener would have stopped for good
}

}  // namespace
}  // namespace radish
