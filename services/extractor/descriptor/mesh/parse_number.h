// Strict text-to-number conversion for the mesh readers of radish's own: the
// whole token must be the number, locale plays no part, "nan" and "inf" are
// numbers (ValidateMesh decides about them, so a reader need not).
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_PARSE_NUMBER_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_PARSE_NUMBER_H_

#include <charconv>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>
#include <system_error>

namespace radish::mesh_internal {

inline bool ParseDouble(std::string_view token, double* out) {
  // from_chars refuses a leading '+' ("+1.5"), which strtod and so some
  // writers accept.
  if (token.size() > 1 && token[0] == '+' && token[1] != '-') {
    token.remove_prefix(1);
  }
  if (token.empty()) return false;
  const char* last = token.data() + token.size();
  const auto [end, ec] = std::from_chars(token.data(), last, *out);
  if (end != last) return false;
  if (ec == std::errc::result_out_of_range) {
    // Overflow becomes +-inf, underflow a denormal or zero, as strtod does.
    const std::string copy(token);
    *out = std::strtod(copy.c_str(), nullptr);
    return true;
  }
  return ec == std::errc();
}

inline bool ParseInt64(std::string_view token, int64_t* out) {
  if (token.size() > 1 && token[0] == '+' && token[1] != '-') {
    token.remove_prefix(1);
  }
  const char* last = token.data() + token.size();
  const auto [end, ec] = std::from_chars(token.data(), last, *out);
  return ec == std::errc() && end == last && !token.empty();
}

}  // namespace radish::mesh_internal

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_PARSE_NUMBER_H_
