// The flags every radish server takes for security and limits, read into
// one struct: --tls_cert, --tls_key, --tls_client_ca, --auth_tokens_file (and
// the RADISH_AUTH_TOKENS environment variable), --max_concurrent_calls,
// --unary_reserved_calls, --max_streams_per_client, --max_stream_items,
// --stream_idle_timeout, --max_connections, --max_connection_idle and
// --max_connection_age. Each service's main.cc adds its own limits.
#ifndef RADISH_SERVICES_COMMON_SERVER_FLAGS_H_
#define RADISH_SERVICES_COMMON_SERVER_FLAGS_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/flags/declare.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "services/common/call_gate.h"
#include "services/common/server_main.h"
#include "services/common/server_security.h"

ABSL_DECLARE_FLAG(std::string, tls_cert);
ABSL_DECLARE_FLAG(std::string, tls_key);
ABSL_DECLARE_FLAG(std::string, tls_client_ca);
ABSL_DECLARE_FLAG(std::string, auth_tokens_file);
ABSL_DECLARE_FLAG(int, max_concurrent_calls);
ABSL_DECLARE_FLAG(int64_t, max_stream_items);
ABSL_DECLARE_FLAG(int, unary_reserved_calls);
ABSL_DECLARE_FLAG(int, max_streams_per_client);
ABSL_DECLARE_FLAG(absl::Duration, stream_idle_timeout);
ABSL_DECLARE_FLAG(int, max_connections);
ABSL_DECLARE_FLAG(absl::Duration, max_connection_idle);
ABSL_DECLARE_FLAG(absl::Duration, max_connection_age);

namespace radish {

// Where tokens come from besides --auth_tokens_file.
inline constexpr char kAuthTokensEnv[] = "RADISH_AUTH_TOKENS";

struct CommonServerFlags {
  TlsFiles tls;
  std::vector<std::string> auth_tokens;  // empty: no authentication
  int max_concurrent_calls = 0;
  int unary_reserved_calls = 0;    // resolved: never -1
  int max_streams_per_client = 0;  // 0: no limit
  int64_t max_stream_items = 0;
  absl::Duration stream_idle_timeout;  // zero: never
  ConnectionLimits connections;

  // For the services' CallGate.
  CallGateOptions gate_options() const {
    return {.max_concurrent_calls = max_concurrent_calls,
            .reserved_unary_calls = unary_reserved_calls,
            .max_streams_per_client = max_streams_per_client};
  }
};

// The flags and the environment, checked; InvalidArgumentError naming the
// flag (a value out of range; a --listen or --metrics_listen that is not
// HOST:PORT with a port in 1..65535), or the token file's or variable's
// error.
absl::StatusOr<CommonServerFlags> CommonServerFlagsFromCommandLine();

}  // namespace radish

#endif  // RADISH_SERVICES_COMMON_SERVER_FLAGS_H_
