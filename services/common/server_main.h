// The start-up every radish service shares: the file descriptor limit,
// listen (services/common/listener.h), connection limits, health service,
// server reflection, message size limits, and a clean shutdown on
// SIGTERM/SIGINT.
#ifndef RADISH_SERVICES_COMMON_SERVER_MAIN_H_
#define RADISH_SERVICES_COMMON_SERVER_MAIN_H_

#include <grpcpp/grpcpp.h>

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/time/time.h"
#include "services/common/server_security.h"

namespace radish {

// How many connections, and for how long (--max_connections,
// --max_connection_idle, --max_connection_age).
struct ConnectionLimits {
  // Open at once, within the file descriptor limit (ConnectionBudget).
  int max_connections = 4096;
  // Without calls for this long: closed. Zero: never.
  absl::Duration max_idle = absl::Minutes(5);
  // This old: asked to close (GOAWAY), its calls given a minute. Zero: never.
  absl::Duration max_age = absl::ZeroDuration();
};

// The health service's name that stays SERVING while the process serves,
// for liveness probes; "" (the whole server) answers NOT_SERVING whenever
// ServerOptions::accepting_work says no, for readiness probes and balancers.
inline constexpr char kLivenessHealthService[] = "liveness";

struct ServerOptions {
  std::string name;    // for logs, e.g. "radish-extractor"
  std::string listen;  // HOST:PORT
  int max_message_bytes = 4 << 20;
  // TLS from these PEM files; all empty: plaintext (server_security.h).
  TlsFiles tls;
  // For the start-up warning about tokens sent in the clear; the services'
  // CallGate checks them.
  bool auth_tokens_configured = false;
  // How long in-flight calls get to finish after SIGTERM.
  std::chrono::milliseconds shutdown_grace{5000};
  ConnectionLimits connections;
  // Asked every 200 ms; while false the health service answers NOT_SERVING
  // for "" (every call slot taken, the work queue full). Null: always true.
  std::function<bool()> accepting_work;
  // Makers of the server interceptors (request ids, metrics), in call order.
  std::vector<std::function<
      std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>()>>
      interceptors;
};

// Blocks SIGTERM and SIGINT in the calling thread (and so in every thread it
// starts later). Call first thing in main(), before any thread exists.
void BlockTerminationSignals();

// Raises the soft file descriptor limit, binds the address, builds and
// starts the server with `services`, marks it SERVING in the health service
// (and keeps that in step with accepting_work), waits for SIGTERM or SIGINT,
// then marks it NOT_SERVING, stops accepting, shuts down with the grace
// period, and calls `on_shutdown` (to drain workers). Errors: the TLS files'
// (InvalidArgumentError or NotFoundError naming the flag and file);
// UnavailableError when the address cannot be bound (in use, not this
// machine's); InvalidArgumentError for a malformed address.
absl::Status RunServer(const ServerOptions& options,
                       const std::vector<grpc::Service*>& services,
                       const std::function<void()>& on_shutdown = {});

// Marks the absl flags of radish's own files as the ones --help lists.
void SetUsage(const std::string& usage);

}  // namespace radish

#endif  // RADISH_SERVICES_COMMON_SERVER_MAIN_H_
