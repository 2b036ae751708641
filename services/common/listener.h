// The listening sockets of a radish server, owned by radish rather than by
// gRPC, and the accept loop that hands connections to the gRPC server
// (ServerBuilder's ExternalConnectionAcceptor).
//
// Why not let gRPC listen: gRPC 1.51 sets SO_REUSEPORT, so a second server on
// a busy port starts and takes half the connections; and the first accept()
// that fails with EMFILE stops its listener for good. Here the port is bound
// without SO_REUSEPORT (a busy port is an error at start-up), an accept that
// runs out of descriptors sheds that connection and keeps listening, and at
// most `max_connections` connections are open at once (more are closed as
// soon as they are accepted).
#ifndef RADISH_SERVICES_COMMON_LISTENER_H_
#define RADISH_SERVICES_COMMON_LISTENER_H_

#include <grpcpp/server_builder.h>
#include <sys/types.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace radish {

// HOST:PORT ("127.0.0.1:50051", "[::]:50051", "index.internal:50052") or
// unix:PATH.
struct ListenAddress {
  std::string host;  // without brackets; empty for unix
  int port = 0;      // 1..65535; 0 for unix
  std::string unix_path;
};

// The address of --listen (or --metrics_listen, as `flag` says), checked:
// InvalidArgumentError "FLAG VALUE: why" for a port outside 1..65535 (or
// missing, or not a number), an empty host, an IPv6 address without brackets,
// or a malformed IPv4 address.
absl::StatusOr<ListenAddress> ParseListenAddress(absl::string_view address,
                                                 absl::string_view flag);

// The soft RLIMIT_NOFILE before and after RaiseFileDescriptorLimit, and the
// hard limit.
struct FileDescriptorLimit {
  uint64_t before = 0;
  uint64_t soft = 0;
  uint64_t hard = 0;
};

// Raises the soft limit on open files to the hard limit (a process may, and
// every connection costs one).
FileDescriptorLimit RaiseFileDescriptorLimit();

// The connections a process with `soft_limit` descriptors may keep open: at
// most `wanted`, and always leaving a reserve (an eighth of the limit, at
// least 64 or half of it) for the data files, logs and gRPC's own.
int ConnectionBudget(uint64_t soft_limit, int wanted);

class Listener {
 public:
  // Binds and listens on every address HOST resolves to; `shown` names the
  // address in errors. UnavailableError "cannot listen on ADDR: address
  // already in use ..." (or "not an address of this machine", "permission
  // denied"); NotFoundError for a host that does not resolve.
  static absl::StatusOr<std::unique_ptr<Listener>> Bind(
      const ListenAddress& address, const std::string& shown);
  ~Listener();  // Stop()

  // Starts the accept loop: connections go to `acceptor` (which must
  // outlive Stop()), at most `max_connections` open at once. `name` prefixes
  // the log lines.
  void Serve(grpc::experimental::ExternalConnectionAcceptor* acceptor,
             int max_connections, const std::string& name);

  // Stops accepting and closes the listening sockets; joins. Idempotent.
  void Stop();

  // Connections handed to gRPC that are still open (as of the last check).
  int open_connections() const { return open_.load(); }
  // Connections closed at once: over max_connections or out of descriptors.
  uint64_t shed() const { return shed_.load(); }
  // The port bound (for unix sockets 0).
  int port() const { return port_; }

 private:
  struct Connection {
    int fd;
    dev_t dev;
    ino_t ino;
  };

  Listener() = default;
  void Loop();
  void AcceptFrom(int listen_fd);
  // Drops the connections gRPC has closed since the last call.
  void Prune();
  void Shed(int fd, const char* why);
  // The count of shed connections, if there are any and 10 s have passed
  // since the last line; `why` may be "" (the last reason is said).
  void LogShed(const char* why);

  std::vector<int> fds_;  // listening sockets
  std::string unix_path_;
  int port_ = 0;
  int wake_[2] = {-1, -1};  // a pipe: Stop() writes, the loop wakes
  int spare_fd_ = -1;       // given up to accept-and-close on EMFILE
  grpc::experimental::ExternalConnectionAcceptor* acceptor_ = nullptr;
  int max_connections_ = 0;
  std::string name_;
  std::thread thread_;

  // Loop thread only.
  std::vector<Connection> connections_;
  uint64_t shed_since_log_ = 0;
  int64_t last_shed_log_ns_ = 0;
  const char* last_shed_why_ = "";

  std::atomic<int> open_{0};
  std::atomic<uint64_t> shed_{0};
};

}  // namespace radish

#endif  // RADISH_SERVICES_COMMON_LISTENER_H_
