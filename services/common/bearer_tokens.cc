#include "services/common/bearer_tokens.h"

#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "services/common/server_security.h"

namespace radish {

std::vector<std::string> ParseTokenFile(absl::string_view contents) {
  std::vector<std::string> tokens;
  for (absl::string_view line : absl::StrSplit(contents, '\n')) {
    line = absl::StripAsciiWhitespace(line);
    if (line.empty() || absl::StartsWith(line, "#")) continue;
    tokens.emplace_back(line);
  }
  return tokens;
}

std::vector<std::string> ParseTokenList(absl::string_view list) {
  std::vector<std::string> tokens;
  for (absl::string_view t : absl::StrSplit(list, ',')) {
    t = absl::StripAsciiWhitespace(t);
    if (!t.empty()) tokens.emplace_back(t);
  }
  return tokens;
}

absl::StatusOr<std::vector<std::string>> LoadAuthTokens(
    const std::string& file, std::optional<absl::string_view> env_value) {
  std::vector<std::string> tokens;
  if (env_value.has_value()) {
    tokens = ParseTokenList(*env_value);
    if (tokens.empty()) {
      return absl::InvalidArgumentError(
          "RADISH_AUTH_TOKENS is set but holds no token (comma-separated); "
          "unset it to run without authentication");
    }
  }
  if (file.empty()) return tokens;
  absl::StatusOr<std::string> contents =
      ReadSecretFile(file, "--auth_tokens_file");
  if (!contents.ok()) return contents.status();
  std::vector<std::string> from_file = ParseTokenFile(*contents);
  if (from_file.empty()) {
    // An empty file would silently leave the server open.
    return absl::InvalidArgumentError(absl::StrCat(
        "--auth_tokens_file ", file, " holds no token (one a line)"));
  }
  for (std::string& t : from_file) tokens.push_back(std::move(t));
  return tokens;
}

bool ConstantTimeEquals(absl::string_view a, absl::string_view b) {
  // Walks all of `a` whatever `b` is; the lengths are not secret.
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (size_t i = 0; i < a.size(); ++i) {
    const unsigned char other = i < b.size() ? b[i] : 0;
    diff |= static_cast<unsigned char>(a[i]) ^ other;
  }
  return diff == 0;
}

BearerTokenChecker::BearerTokenChecker(std::vector<std::string> tokens)
    : tokens_(std::move(tokens)) {}

absl::Status BearerTokenChecker::Check(
    const std::multimap<grpc::string_ref, grpc::string_ref>& metadata) const {
  if (tokens_.empty()) return absl::OkStatus();
  auto it = metadata.find("authorization");
  if (it == metadata.end()) {
    return absl::UnauthenticatedError(
        "this server requires a bearer token: send metadata "
        "'authorization: Bearer <token>' (radish: --token_file or "
        "RADISH_TOKEN)");
  }
  const absl::string_view value(it->second.data(), it->second.size());
  constexpr absl::string_view kScheme = "Bearer ";
  if (!absl::StartsWithIgnoreCase(value, kScheme)) {
    return absl::UnauthenticatedError(
        "the authorization metadata must be 'Bearer <token>'");
  }
  const absl::string_view presented = value.substr(kScheme.size());
  bool match = false;
  for (const std::string& token : tokens_) {
    match |= ConstantTimeEquals(token, presented);  // no early exit
  }
  if (!match) {
    return absl::UnauthenticatedError(
        "the bearer token is not one this server accepts");
  }
  return absl::OkStatus();
}

}  // namespace radish
