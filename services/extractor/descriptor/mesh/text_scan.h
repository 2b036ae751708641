// Small helpers the text readers share for scanning and for messages that
// point at a line.
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_TEXT_SCAN_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_TEXT_SCAN_H_

#include <algorithm>
#include <cstddef>
#include <string>
#include <string_view>

#include "absl/strings/escaping.h"
#include "absl/strings/string_view.h"

namespace radish {

// absl here is built with its own string_view type (not std's), so views
// cross into absl calls explicitly.
inline absl::string_view AsAbsl(std::string_view s) {
  return {s.data(), s.size()};
}

// The line-format blanks: space, tab and the two line ends.
inline bool IsBlank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n';
}

// White space inside a line: space, tab, CR, VT and FF (not '\n').
inline bool IsSpaceInLine(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

// 1-based line of byte `offset`, for messages.
inline size_t LineOf(std::string_view bytes, size_t offset) {
  offset = std::min(offset, bytes.size());
  return 1 + std::count(bytes.begin(), bytes.begin() + offset, '\n');
}

// The next few bytes at `offset` (blanks skipped), escaped, for messages.
inline std::string TokenAt(std::string_view bytes, size_t offset) {
  while (offset < bytes.size() && IsBlank(bytes[offset])) ++offset;
  size_t end = offset;
  while (end < bytes.size() && end - offset < 16 && !IsBlank(bytes[end])) {
    ++end;
  }
  return absl::CHexEscape(AsAbsl(bytes.substr(offset, end - offset)));
}

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_TEXT_SCAN_H_
