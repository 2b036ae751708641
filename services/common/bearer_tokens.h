// Bearer-token authentication of radish calls: the accepted tokens (from
// --auth_tokens_file or RADISH_AUTH_TOKENS, never the command line) and the
// check of a call's `authorization: Bearer <token>` metadata.
#ifndef RADISH_SERVICES_COMMON_BEARER_TOKENS_H_
#define RADISH_SERVICES_COMMON_BEARER_TOKENS_H_

#include <grpcpp/support/string_ref.h>

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace radish {

// Tokens of a token file: one a line; blank lines, lines starting with '#'
// and surrounding whitespace (a CR included) are ignored.
std::vector<std::string> ParseTokenFile(absl::string_view contents);

// Tokens of RADISH_AUTH_TOKENS: comma-separated, whitespace trimmed, empty
// entries ignored.
std::vector<std::string> ParseTokenList(absl::string_view list);

// The accepted tokens: those of `file` (when not empty) and of `env_value`
// (RADISH_AUTH_TOKENS; nullopt when it is not set) together. NotFoundError
// naming --auth_tokens_file when it cannot be read; InvalidArgumentError when
// a file is given but holds no token, or the variable is set but holds none
// ("", ",", " , "): either would silently leave the server open.
absl::StatusOr<std::vector<std::string>> LoadAuthTokens(
    const std::string& file, std::optional<absl::string_view> env_value);

// Equal length and bytes, in time that depends only on the lengths.
bool ConstantTimeEquals(absl::string_view a, absl::string_view b);

class BearerTokenChecker {
 public:
  explicit BearerTokenChecker(std::vector<std::string> tokens);

  bool enabled() const { return !tokens_.empty(); }

  // OK when no tokens are configured or the metadata carries one of them;
  // UnauthenticatedError saying what is missing or wrong otherwise. Every
  // accepted token is compared, each in constant time, so the time taken
  // says nothing about which bytes matched.
  absl::Status Check(
      const std::multimap<grpc::string_ref, grpc::string_ref>& metadata) const;

 private:
  std::vector<std::string> tokens_;
};

}  // namespace radish

#endif  // RADISH_SERVICES_COMMON_BEARER_TOKENS_H_
