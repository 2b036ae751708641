#include "services/extractor/descriptor/mesh/assimp_collada_check.h"

#include <cctype>
#include <charconv>
#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>

#include "absl/strings/str_cat.h"

namespace radish {
namespace {

bool IsSpace(char c) { return std::isspace(static_cast<unsigned char>(c)); }

// The value of attribute `name` in a start tag, nullopt when absent.
std::optional<std::string_view> Attribute(std::string_view tag,
                                          std::string_view name) {
  for (size_t at = tag.find(name); at != std::string_view::npos;
       at = tag.find(name, at + 1)) {
    if (at == 0 || !IsSpace(tag[at - 1])) continue;
    size_t q = at + name.size();
    while (q < tag.size() && IsSpace(tag[q])) ++q;
    if (q >= tag.size() || tag[q] != '=') continue;
    ++q;
    while (q < tag.size() && IsSpace(tag[q])) ++q;
    if (q >= tag.size() || (tag[q] != '"' && tag[q] != '\'')) continue;
    const size_t end = tag.find(tag[q], q + 1);
    if (end == std::string_view::npos) return std::nullopt;
    return tag.substr(q + 1, end - q - 1);
  }
  return std::nullopt;
}

// An unsigned attribute; `fallback` when absent, nullopt when unparsable.
std::optional<uint64_t> Count(std::string_view tag, std::string_view name,
                              std::optional<uint64_t> fallback) {
  const std::optional<std::string_view> text = Attribute(tag, name);
  if (!text) return fallback;
  uint64_t v = 0;
  const char* end = text->data() + text->size();
  const auto [ptr, ec] = std::from_chars(text->data(), end, v);
  if (ec != std::errc() || ptr != end) return std::nullopt;
  return v;
}

// Whitespace-separated tokens of `text`.
uint64_t Tokens(std::string_view text) {
  uint64_t n = 0;
  bool in_token = false;
  for (char c : text) {
    const bool space = IsSpace(c);
    if (!space && !in_token) ++n;
    in_token = !space;
  }
  return n;
}

constexpr std::string_view kArrays[] = {
    "<float_array", "<int_array", "<Name_array", "<IDREF_array", "<bool_array"};

}  // namespace

absl::Status CheckColladaArrays(std::string_view doc) {
  std::unordered_map<std::string, uint64_t> sizes;  // array id -> values
  for (std::string_view open : kArrays) {
    for (size_t at = doc.find(open); at != std::string_view::npos;
         at = doc.find(open, at + 1)) {
      const size_t after = at + open.size();
      if (after < doc.size() && !IsSpace(doc[after]) && doc[after] != '>' &&
          doc[after] != '/') {
        continue;  // a longer tag name
      }
      const size_t close = doc.find('>', at);
      if (close == std::string_view::npos) {
        return absl::InvalidArgumentError("the COLLADA document is cut short");
      }
      const std::string_view tag = doc.substr(at, close - at);
      const std::string id(Attribute(tag, "id").value_or(""));
      const std::string what =
          absl::StrCat(std::string(open.substr(1)), " \"", id, "\"");
      const std::optional<uint64_t> count = Count(tag, "count", std::nullopt);
      if (!count) {
        return absl::InvalidArgumentError(
            absl::StrCat("COLLADA ", what, " has no count (or no number)"));
      }
      uint64_t held = 0;
      if (tag.empty() || tag.back() != '/') {
        const size_t end = doc.find('<', close);
        held = Tokens(doc.substr(close + 1, end == std::string_view::npos
                                                ? std::string_view::npos
                                                : end - close - 1));
      }
      if (held < *count) {
        return absl::InvalidArgumentError(
            absl::StrCat("COLLADA ", what, " announces ", *count,
                         " values and holds ", held));
      }
      sizes[id] = *count;  // assimp reads `count` values
    }
  }
  // assimp reads a <p> list with strtoul10 until the text ends: a character
  // that is neither a digit nor a space stops it without advancing, and it
  // appends zeros until memory runs out (found by fuzzing).
  for (std::string_view open : {"<p>", "<p ", "<vcount>", "<v>", "<h>"}) {
    for (size_t at = doc.find(open); at != std::string_view::npos;
         at = doc.find(open, at + 1)) {
      const size_t close = doc.find('>', at);
      const size_t end = doc.find('<', close);
      if (close == std::string_view::npos || end == std::string_view::npos) {
        return absl::InvalidArgumentError("the COLLADA document is cut short");
      }
      for (size_t i = close + 1; i < end; ++i) {
        if (!IsSpace(doc[i]) &&
            !std::isdigit(static_cast<unsigned char>(doc[i]))) {
          return absl::InvalidArgumentError(absl::StrCat(
              "COLLADA ", std::string(open.substr(1, open.size() - 2)),
              " index list holds '", std::string(1, doc[i]),
              "', not only digits and spaces"));
        }
      }
    }
  }
  for (size_t at = doc.find("<accessor"); at != std::string_view::npos;
       at = doc.find("<accessor", at + 1)) {
    const size_t close = doc.find('>', at);
    if (close == std::string_view::npos) {
      return absl::InvalidArgumentError("the COLLADA document is cut short");
    }
    const std::string_view tag = doc.substr(at, close - at);
    std::string_view source = Attribute(tag, "source").value_or("");
    if (!source.empty() && source[0] == '#') source.remove_prefix(1);
    const auto it = sizes.find(std::string(source));
    if (it == sizes.end()) continue;  // assimp refuses what it cannot resolve
    const std::optional<uint64_t> count = Count(tag, "count", 0);
    const std::optional<uint64_t> stride = Count(tag, "stride", 1);
    const std::optional<uint64_t> offset = Count(tag, "offset", 0);
    const std::string what =
        absl::StrCat("COLLADA accessor of \"", std::string(source), "\"");
    if (!count || !stride || !offset || *count > (uint64_t{1} << 40) ||
        *stride > (uint64_t{1} << 20) || *offset > (uint64_t{1} << 40)) {
      return absl::InvalidArgumentError(
          absl::StrCat(what, " has an unreadable count, stride or offset"));
    }
    if (*offset + *count * *stride > it->second) {
      return absl::InvalidArgumentError(absl::StrCat(
          what, " needs ", *offset + *count * *stride, " values (offset ",
          *offset, " + count ", *count, " x stride ", *stride,
          ") and the "
          "array holds ",
          it->second));
    }
  }
  return absl::OkStatus();
}

}  // namespace radish
