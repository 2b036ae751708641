#include "services/common/server_flags.h"

#include <cstdlib>

#include "absl/flags/flag.h"
#include "absl/strings/str_cat.h"
#include "services/common/bearer_tokens.h"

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

namespace radish {

absl::StatusOr<CommonServerFlags> CommonServerFlagsFromCommandLine() {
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
  return flags;
}

}  // namespace radish
