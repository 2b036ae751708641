#include "services/extractor/descriptor/mesh/ply_header.h"

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "services/extractor/descriptor/mesh/text_scan.h"

namespace radish::mesh_internal {
namespace {

struct TypeName {
  std::string_view name;
  PlyType type;
};

constexpr TypeName kTypeNames[] = {
    {"char", PlyType::kInt8},      {"int8", PlyType::kInt8},
    {"uchar", PlyType::kUint8},    {"uint8", PlyType::kUint8},
    {"short", PlyType::kInt16},    {"int16", PlyType::kInt16},
    {"ushort", PlyType::kUint16},  {"uint16", PlyType::kUint16},
    {"int", PlyType::kInt32},      {"int32", PlyType::kInt32},
    {"uint", PlyType::kUint32},    {"uint32", PlyType::kUint32},
    {"float", PlyType::kFloat32},  {"float32", PlyType::kFloat32},
    {"double", PlyType::kFloat64}, {"float64", PlyType::kFloat64},
};

bool ParseType(std::string_view name, PlyType* type) {
  for (const TypeName& t : kTypeNames) {
    if (t.name == name) {
      *type = t.type;
      return true;
    }
  }
  return false;
}

// The words of one header line (blanks, including a CR, separate them).
std::vector<std::string_view> Words(std::string_view line) {
  std::vector<std::string_view> words;
  for (size_t i = 0; i < line.size();) {
    while (i < line.size() && IsSpaceInLine(line[i])) ++i;
    const size_t begin = i;
    while (i < line.size() && !IsSpaceInLine(line[i])) ++i;
    if (i > begin) words.push_back(line.substr(begin, i - begin));
  }
  return words;
}

// Iterates over the lines of `bytes` from `pos`, numbering them from 1.
class HeaderLines {
 public:
  explicit HeaderLines(std::string_view bytes) : bytes_(bytes) {}
  bool Next(std::string_view* line) {
    if (pos_ >= bytes_.size()) return false;
    size_t eol = bytes_.find('\n', pos_);
    if (eol == std::string_view::npos) eol = bytes_.size();
    *line = bytes_.substr(pos_, eol - pos_);
    pos_ = eol + 1;
    ++number_;
    return true;
  }
  size_t number() const { return number_; }
  size_t end() const { return std::min(pos_, bytes_.size()); }

 private:
  std::string_view bytes_;
  size_t pos_ = 0;
  size_t number_ = 0;
};

bool IsEndHeader(std::string_view line) {
  const std::vector<std::string_view> words = Words(line);
  return !words.empty() && words[0] == "end_header";
}

}  // namespace

size_t PlyTypeSize(PlyType type) {
  switch (type) {
    case PlyType::kInt8:
    case PlyType::kUint8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUint16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 0;
}

bool PlyTypeIsInteger(PlyType type) {
  return type != PlyType::kFloat32 && type != PlyType::kFloat64;
}

absl::StatusOr<PlyHeader> ParsePlyHeader(std::string_view bytes) {
  {
    // First find the end, so that a cut header says so whatever it holds.
    HeaderLines lines(bytes);
    std::string_view line;
    bool found = false;
    while (!found && lines.Next(&line)) found = IsEndHeader(line);
    if (!found) {
      return absl::InvalidArgumentError(
          "PLY header has no end_header line (truncated?)");
    }
  }
  HeaderLines lines(bytes);
  std::string_view line;
  lines.Next(&line);
  if (Words(line) != std::vector<std::string_view>{"ply"}) {
    return absl::InvalidArgumentError(
        "PLY file does not start with a \"ply\" line");
  }
  PlyHeader header;
  bool have_format = false;
  while (lines.Next(&line)) {
    const std::vector<std::string_view> words = Words(line);
    const size_t number = lines.number();
    const auto bad = [number](absl::string_view what) {
      return absl::InvalidArgumentError(
          absl::StrCat("PLY header line ", number, ": ", what));
    };
    if (words.empty() || words[0] == "comment" || words[0] == "obj_info") {
      continue;
    }
    const std::string_view keyword = words[0];
    if (keyword == "end_header") {
      if (!have_format) return bad("end_header before any format line");
      header.body_start = lines.end();
      header.body_line = number + 1;
      return header;
    }
    if (keyword == "format") {
      if (have_format) return bad("a second format line");
      if (words.size() != 3 ||
          (words[1] != "ascii" && words[1] != "binary_little_endian" &&
           words[1] != "binary_big_endian")) {
        return bad(absl::StrCat(
            "format is not ascii, binary_little_endian or binary_big_endian "
            "with a version (\"",
            absl::CHexEscape(AsAbsl(line.substr(0, 64))), "\")"));
      }
      if (words[2] != "1.0" && words[2] != "1") {
        return bad(absl::StrCat("PLY version \"", AsAbsl(words[2]),
                                "\" is not supported (only 1.0)"));
      }
      header.format = words[1] == "ascii" ? PlyFormat::kAscii
                      : words[1] == "binary_little_endian"
                          ? PlyFormat::kBinaryLittleEndian
                          : PlyFormat::kBinaryBigEndian;
      have_format = true;
    } else if (keyword == "element") {
      PlyElement element;
      if (words.size() != 3) return bad("expected \"element <name> <count>\"");
      element.name = std::string(words[1]);
      const std::string_view count = words[2];
      const auto [end, ec] = std::from_chars(
          count.data(), count.data() + count.size(), element.count);
      if (ec != std::errc() || end != count.data() + count.size()) {
        return bad(absl::StrCat("element \"", element.name, "\" count \"",
                                absl::CHexEscape(AsAbsl(count.substr(0, 24))),
                                "\" is not a non-negative integer"));
      }
      element.line = number;
      header.elements.push_back(std::move(element));
    } else if (keyword == "property") {
      if (header.elements.empty()) return bad("property before any element");
      PlyProperty property;
      bool types_ok;
      if (words.size() >= 2 && words[1] == "list") {
        if (words.size() != 5) {
          return bad(
              "expected \"property list <count type> <item type> <name>\"");
        }
        property.is_list = true;
        types_ok = ParseType(words[2], &property.count_type) &&
                   ParseType(words[3], &property.type);
        property.name = std::string(words[4]);
      } else {
        if (words.size() != 3)
          return bad("expected \"property <type> <name>\"");
        types_ok = ParseType(words[1], &property.type);
        property.name = std::string(words[2]);
      }
      if (!types_ok) {
        return bad(absl::StrCat(
            "unknown type in \"", absl::CHexEscape(AsAbsl(line.substr(0, 64))),
            "\" (expected char, uchar, short, ushort, int, uint, float, "
            "double or their sized names int8 ... float64)"));
      }
      if (property.is_list && !PlyTypeIsInteger(property.count_type)) {
        return bad(absl::StrCat("list \"", property.name,
                                "\" has a count of a floating-point type"));
      }
      header.elements.back().properties.push_back(std::move(property));
    } else {
      return bad(absl::StrCat("unknown keyword \"",
                              absl::CHexEscape(AsAbsl(keyword.substr(0, 24))),
                              "\""));
    }
  }
  return absl::InternalError("PLY header: end_header vanished");
}

}  // namespace radish::mesh_internal
