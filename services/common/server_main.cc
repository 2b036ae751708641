#include "services/common/server_main.h"

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>
#include <signal.h>

#include <algorithm>
#include <cstdint>
#include <memory>

#include "absl/flags/usage.h"
#include "absl/flags/usage_config.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "services/common/listener.h"
#include "spdlog/spdlog.h"

namespace radish {
namespace {

sigset_t TerminationSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  return set;
}

}  // namespace

void BlockTerminationSignals() {
  sigset_t set = TerminationSignals();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

void SetUsage(const std::string& usage) {
  absl::SetProgramUsageMessage(usage);
  absl::FlagsUsageConfig config;
  // absl's --help lists flags of files named after the program; radish's
  // flags live in main.cc files under services/ and clients/.
  config.contains_help_flags = [](absl::string_view file) {
    return absl::StrContains(file, "services/") ||
           absl::StrContains(file, "clients/") ||
           absl::StrContains(file, "tests/bench/");
  };
  config.contains_helpshort_flags = config.contains_help_flags;
  config.normalize_filename = [](absl::string_view f) {
    return std::string(f);
  };
  absl::SetFlagsUsageConfig(config);
}

absl::Status RunServer(const ServerOptions& options,
                       const std::vector<grpc::Service*>& services,
                       const std::function<void()>& on_shutdown) {
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();

  absl::StatusOr<ListenAddress> address =
      ParseListenAddress(options.listen, "--listen");
  if (!address.ok()) return address.status();
  absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> credentials =
      BuildServerCredentials(options.tls);
  if (!credentials.ok()) return credentials.status();
  if (options.auth_tokens_configured && !options.tls.enabled() &&
      !IsLoopbackListenAddress(options.listen)) {
    spdlog::warn(
        "{}: bearer tokens are configured but {} is not loopback and TLS is "
        "off: tokens cross the network in the clear; add --tls_cert and "
        "--tls_key",
        options.name, options.listen);
  }

  // Every connection costs a descriptor: take all the hard limit allows,
  // and keep the connections within it.
  const FileDescriptorLimit fds = RaiseFileDescriptorLimit();
  const int max_connections =
      ConnectionBudget(fds.soft, options.connections.max_connections);
  spdlog::info(
      "{}: file descriptors: soft limit {}{}, hard limit {}; at most {} "
      "connections{}",
      options.name, fds.before,
      fds.soft != fds.before ? absl::StrCat(" raised to ", fds.soft) : "",
      fds.hard, max_connections,
      max_connections < options.connections.max_connections
          ? absl::StrCat(" (--max_connections ",
                         options.connections.max_connections,
                         " does not fit the limit)")
          : "");

  absl::StatusOr<std::unique_ptr<Listener>> listener =
      Listener::Bind(*address, options.listen);
  if (!listener.ok()) return listener.status();

  grpc::ServerBuilder builder;
  // radish accepts the connections (listener.h); gRPC binds nothing itself,
  // and never with SO_REUSEPORT.
  std::unique_ptr<grpc::experimental::ExternalConnectionAcceptor> acceptor =
      builder.experimental().AddExternalConnectionAcceptor(
          grpc::ServerBuilder::experimental_type::ExternalConnectionType::
              FROM_FD,
          *credentials);
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  // A connection that never finishes its handshake (HTTP/2 preface, TLS)
  // holds a descriptor; 10 s is plenty for a real client.
  builder.AddChannelArgument(GRPC_ARG_SERVER_HANDSHAKE_TIMEOUT_MS, 10'000);
  auto ms = [](absl::Duration d) {
    return static_cast<int>(
        std::min<int64_t>(absl::ToInt64Milliseconds(d), INT32_MAX));
  };
  if (options.connections.max_idle > absl::ZeroDuration()) {
    builder.AddChannelArgument(GRPC_ARG_MAX_CONNECTION_IDLE_MS,
                               ms(options.connections.max_idle));
  }
  if (options.connections.max_age > absl::ZeroDuration()) {
    builder.AddChannelArgument(GRPC_ARG_MAX_CONNECTION_AGE_MS,
                               ms(options.connections.max_age));
    builder.AddChannelArgument(GRPC_ARG_MAX_CONNECTION_AGE_GRACE_MS, 60'000);
  }
  // Pings find clients that vanished (host gone, cable out) while their
  // calls are open; without them such a connection lives for hours.
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIME_MS, 120'000);
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIMEOUT_MS, 20'000);
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MAX_PINGS_WITHOUT_DATA, 0);
  builder.SetMaxReceiveMessageSize(options.max_message_bytes);
  builder.SetMaxSendMessageSize(options.max_message_bytes);
  for (grpc::Service* s : services) builder.RegisterService(s);
  if (!options.interceptors.empty()) {
    std::vector<
        std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>>
        factories;
    for (const auto& make : options.interceptors) factories.push_back(make());
    builder.experimental().SetInterceptorCreators(std::move(factories));
  }

  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (!server) {
    return absl::InternalError(
        absl::StrCat(options.name,
                     ": the gRPC server did not start (see gRPC's error "
                     "above)"));
  }
  grpc::HealthCheckServiceInterface* health = server->GetHealthCheckService();
  bool serving = true;
  if (health) {
    health->SetServingStatus("", true);
    health->SetServingStatus(kLivenessHealthService, true);
  }
  (*listener)->Serve(acceptor.get(), max_connections, options.name);
  spdlog::info("{} listening on {} ({})", options.name, options.listen,
               options.tls.enabled()
                   ? (options.tls.client_ca.empty() ? "TLS" : "mutual TLS")
                   : "plaintext");

  // Wait on a thread of our own: the signals are blocked everywhere else.
  // Between waits, keep the health service in step with the load.
  sigset_t set = TerminationSignals();
  const timespec poll_every = {0, 200'000'000};
  auto last_log = std::chrono::steady_clock::time_point();
  int turns = 0;  // since the last log line
  int sig = -1;
  while (sig < 0) {
    sig = sigtimedwait(&set, nullptr, &poll_every);
    if (sig >= 0) break;
    if (!health || !options.accepting_work) continue;
    const bool now = options.accepting_work();
    if (now == serving) continue;
    serving = now;
    health->SetServingStatus("", serving);
    ++turns;
    // At the edge of capacity it may turn every poll: a line per 10 s.
    const auto t = std::chrono::steady_clock::now();
    if (t - last_log >= std::chrono::seconds(10)) {
      spdlog::warn("{}: health {} ({} turn(s) since the last line){}",
                   options.name, serving ? "SERVING" : "NOT_SERVING", turns,
                   serving ? ""
                           : ": every call slot is taken, or the work "
                             "queue is full");
      last_log = t;
      turns = 0;
    }
  }
  spdlog::info("{}: {} received, shutting down", options.name,
               sig == SIGTERM ? "SIGTERM" : "SIGINT");

  if (health) health->SetServingStatus(false);
  // New connections are refused from here; open ones drain.
  (*listener)->Stop();
  server->Shutdown(std::chrono::system_clock::now() + options.shutdown_grace);
  if (on_shutdown) on_shutdown();
  server->Wait();
  spdlog::info("{} stopped", options.name);
  return absl::OkStatus();
}

}  // namespace radish
