#include "services/common/server_flags.h"

#include <cstdlib>
#include <utility>

#include "absl/flags/flag.h"
#include "absl/flags/reflection.h"
#include "absl/strings/str_cat.h"
#include "services/common/bearer_tokens.h"
#include "services/common/listener.h"

ABSL_FLAG(std::string, tls_cert, "",
          "server certificate chain, PEM; with --tls_key enables TLS "
          "(default: plaintext)");
ABSL_FLAG(std::string, tls_key, "", "private key of --tls_cert, PEM");
ABSL_FLAG(std::string, tls_client_ca, "",
          "CA bundle, PEM: clients must then present a certificate it signed");
ABSL_FLAG(std::string, auth_tokens_file, "",
          "accepted bearer tokens, one a line ('#' comments); also from the "
          "RADISH_AUTH_TOKENS environment variable, comma-separated. Without "
          "either, calls need no token");
ABSL_FLAG(int, max_concurrent_calls, 1024,
          "calls served at once (health checks not counted); more get "
          "RESOURCE_EXHAUSTED");
ABSL_FLAG(int64_t, max_stream_items, 1'000'000,
          "requests one streaming call (Insert, DescribeStream) may send; the "
          "stream then ends with RESOURCE_EXHAUSTED after the ones answered");
ABSL_FLAG(int, unary_reserved_calls, -1,
          "slots of --max_concurrent_calls that streams (Insert, "
          "DescribeStream) may not take, kept for the other calls; -1: a "
          "quarter of --max_concurrent_calls; 0: none");
ABSL_FLAG(int, max_streams_per_client, 64,
          "streams (Insert, DescribeStream) one client address may have open "
          "at once; more get RESOURCE_EXHAUSTED; 0: no limit");
ABSL_FLAG(absl::Duration, stream_idle_timeout, absl::Seconds(60),
          "a stream that sends no request for this long while the server "
          "has nothing of it to do ends with DEADLINE_EXCEEDED; one whose "
          "client reads no response for this long is cancelled; 0: never");
ABSL_FLAG(int, max_connections, 4096,
          "connections open at once; more are closed as soon as they are "
          "accepted. Held below the file descriptor limit (the soft limit, "
          "raised to the hard one at start-up, less a reserve)");
ABSL_FLAG(absl::Duration, max_connection_idle, absl::Minutes(5),
          "a connection without calls for this long is closed (clients "
          "reconnect when they next call); 0: never");
ABSL_FLAG(absl::Duration, max_connection_age, absl::ZeroDuration(),
          "a connection this old is asked to close, its calls given another "
          "minute to finish (spreads clients over restarted replicas); 0: "
          "never");

namespace radish {
namespace {

// --listen and --metrics_listen live in each service's main.cc, with their
// own defaults; they are checked here, by name, before anything starts.
absl::Status CheckListenFlag(const char* name, bool empty_ok) {
  const absl::CommandLineFlag* flag = absl::FindCommandLineFlag(name);
  if (flag == nullptr) return absl::OkStatus();
  const std::string value = flag->CurrentValue();
  if (empty_ok && value.empty()) return absl::OkStatus();
  return ParseListenAddress(value, absl::StrCat("--", name)).status();
}

absl::Status CheckDuration(const char* flag, absl::Duration d) {
  if (d < absl::ZeroDuration() || d == absl::InfiniteDuration()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--", flag, " must be 0 or a positive duration such as 60s, not ",
        absl::FormatDuration(d)));
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<CommonServerFlags> CommonServerFlagsFromCommandLine() {
  if (absl::Status s = CheckListenFlag("listen", false); !s.ok()) return s;
  if (absl::Status s = CheckListenFlag("metrics_listen", true); !s.ok()) {
    return s;
  }
  CommonServerFlags flags;
  flags.tls.cert = absl::GetFlag(FLAGS_tls_cert);
  flags.tls.key = absl::GetFlag(FLAGS_tls_key);
  flags.tls.client_ca = absl::GetFlag(FLAGS_tls_client_ca);
  const char* env = std::getenv(kAuthTokensEnv);
  absl::StatusOr<std::vector<std::string>> tokens = LoadAuthTokens(
      absl::GetFlag(FLAGS_auth_tokens_file),
      env ? std::optional<absl::string_view>(env) : std::nullopt);
  if (!tokens.ok()) return tokens.status();
  flags.auth_tokens = *std::move(tokens);
  flags.max_concurrent_calls = absl::GetFlag(FLAGS_max_concurrent_calls);
  if (flags.max_concurrent_calls < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("--max_concurrent_calls must be at least 1, not ",
                     flags.max_concurrent_calls));
  }
  flags.max_stream_items = absl::GetFlag(FLAGS_max_stream_items);
  if (flags.max_stream_items < 1) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--max_stream_items must be at least 1, not ", flags.max_stream_items));
  }
  const int reserved = absl::GetFlag(FLAGS_unary_reserved_calls);
  flags.unary_reserved_calls =
      reserved == -1 ? flags.max_concurrent_calls / 4 : reserved;
  if (flags.unary_reserved_calls < 0 ||
      (flags.unary_reserved_calls >= flags.max_concurrent_calls &&
       flags.unary_reserved_calls > 0)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--unary_reserved_calls must be -1 or in 0..--max_concurrent_calls "
        "- 1 (",
        flags.max_concurrent_calls - 1, "), not ", reserved));
  }
  flags.max_streams_per_client = absl::GetFlag(FLAGS_max_streams_per_client);
  if (flags.max_streams_per_client < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("--max_streams_per_client must be 0 or more, not ",
                     flags.max_streams_per_client));
  }
  flags.stream_idle_timeout = absl::GetFlag(FLAGS_stream_idle_timeout);
  flags.connections.max_connections = absl::GetFlag(FLAGS_max_connections);
  if (flags.connections.max_connections < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("--max_connections must be at least 1, not ",
                     flags.connections.max_connections));
  }
  flags.connections.max_idle = absl::GetFlag(FLAGS_max_connection_idle);
  flags.connections.max_age = absl::GetFlag(FLAGS_max_connection_age);
  for (const auto& [name, d] :
       {std::pair{"stream_idle_timeout", flags.stream_idle_timeout},
        std::pair{"max_connection_idle", flags.connections.max_idle},
        std::pair{"max_connection_age", flags.connections.max_age}}) {
    if (absl::Status s = CheckDuration(name, d); !s.ok()) return s;
  }
  return flags;
}

}  // namespace radish
