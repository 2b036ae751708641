#include "services/extractor/descriptor/mesh/openmesh_headers.h"

#include <charconv>
#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "services/extractor/descriptor/mesh/sniff.h"
#include "services/extractor/descriptor/mesh/text_scan.h"

namespace radish {

absl::StatusOr<OffHeader> ParseOffHeader(std::string_view bytes,
                                         const MeshLimits& limits) {
  const size_t start = SkipBlankAndCommentLines(bytes);
  const OffKeyword keyword = ParseOffKeyword(bytes.substr(start));
  if (!keyword.valid) {
    return absl::InvalidArgumentError(
        "OFF file does not start with an OFF header keyword ([ST][C][N]OFF)");
  }
  if (keyword.binary) {
    return absl::InvalidArgumentError(
        "binary OFF is not supported (OpenMesh cannot read it from memory); "
        "convert it to ASCII OFF, PLY or STL");
  }
  if (keyword.four_d || keyword.n_dim) {
    return absl::InvalidArgumentError(absl::StrCat(
        "OFF variant \"", AsAbsl(bytes.substr(start, keyword.length)),
        "\" is not supported: only 3-D coordinates"));
  }
  // Counts: vertices and faces, then edges (ignored) if on the same line.
  size_t pos = start + keyword.length;
  uint64_t counts[3] = {0, 0, 0};
  static constexpr const char* kCountNames[3] = {"vertex", "face", "edge"};
  for (int i = 0; i < 3; ++i) {
    if (i < 2) {
      pos = SkipBlankAndCommentLines(bytes, pos);
    } else {
      while (pos < bytes.size() && (bytes[pos] == ' ' || bytes[pos] == '\t')) {
        ++pos;
      }
      if (pos >= bytes.size() || !absl::ascii_isdigit(bytes[pos])) break;
    }
    const char* first = bytes.data() + pos;
    const char* last = bytes.data() + bytes.size();
    const auto [end, ec] = std::from_chars(first, last, counts[i]);
    if (ec != std::errc() || (end != last && !IsBlank(*end))) {
      return absl::InvalidArgumentError(absl::StrCat(
          "OFF header: expected the ", kCountNames[i], " count, found \"",
          TokenAt(bytes, pos), "\" on line ", LineOf(bytes, pos)));
    }
    pos = end - bytes.data();
  }
  const uint64_t vertices = counts[0];
  const uint64_t faces = counts[1];
  if (faces > limits.max_faces) {
    return absl::InvalidArgumentError(absl::StrCat(
        "OFF header announces ", faces, " faces, over the limit of ",
        limits.max_faces, " triangles"));
  }
  // "0 0 0\n" and "3 0 0 0\n" are the shortest vertex and face lines.
  const uint64_t remaining = bytes.size() - pos;
  if (vertices > remaining || faces > remaining ||
      6 * vertices + 8 * faces > remaining + 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("OFF header announces ", vertices, " vertices and ", faces,
                     " faces, more than the remaining ", remaining,
                     " bytes can hold (truncated?)"));
  }
  // The edge count means nothing to a reader; 0 keeps OpenMesh's unsigned
  // parse from failing on a huge one.
  return OffHeader{absl::StrCat("OFF\n", vertices, " ", faces, " 0\n"), pos};
}

absl::StatusOr<bool> CheckPlyHeader(std::string_view bytes) {
  const size_t end = bytes.find("end_header");
  if (end == std::string_view::npos) {
    return absl::InvalidArgumentError(
        "PLY header has no end_header line (truncated?)");
  }
  struct Element {
    std::string name;
    std::vector<std::string> lists;  // names of its list properties
    int coordinates = 0;             // x, y and z seen
  };
  std::vector<Element> elements;
  bool binary = false;
  size_t pos = 0;
  for (size_t line = 1; pos < end; ++line) {
    size_t eol = bytes.find('\n', pos);
    if (eol == std::string_view::npos || eol > end) eol = end;
    std::vector<std::string_view> words;
    for (size_t i = pos; i < eol;) {
      while (i < eol && IsBlank(bytes[i])) ++i;
      const size_t begin = i;
      while (i < eol && !IsBlank(bytes[i])) ++i;
      if (i > begin) words.push_back(bytes.substr(begin, i - begin));
    }
    pos = eol + 1;
    if (words.empty()) continue;
    auto bad = [&](absl::string_view what) {
      return absl::InvalidArgumentError(
          absl::StrCat("PLY header line ", line, ": ", what));
    };
    if (words[0] == "format") {
      if (words.size() < 2 ||
          (words[1] != "ascii" && words[1] != "binary_little_endian" &&
           words[1] != "binary_big_endian")) {
        return bad(
            "format is not ascii, binary_little_endian or "
            "binary_big_endian");
      }
      binary = words[1] != "ascii";
    } else if (words[0] == "element") {
      if (words.size() < 3) return bad("element without a name and count");
      elements.push_back({std::string(words[1]), {}});
    } else if (words[0] == "property") {
      if (elements.empty()) return bad("property before any element");
      Element& element = elements.back();
      if (words.size() >= 5 && words[1] == "list") {
        static constexpr std::string_view kCountTypes[] = {"uint8", "uint16",
                                                           "uchar", "int"};
        if (std::find(std::begin(kCountTypes), std::end(kCountTypes),
                      words[2]) == std::end(kCountTypes)) {
          return bad(absl::StrCat("list count type \"", AsAbsl(words[2]),
                                  "\" is not one OpenMesh reads (uint8, "
                                  "uint16, uchar, int)"));
        }
        element.lists.emplace_back(words[4]);
      } else if (words.size() >= 3 && element.name == "vertex" &&
                 (words[2] == "x" || words[2] == "y" || words[2] == "z")) {
        ++element.coordinates;
        const std::string_view type = words[1];
        if (binary && type != "float" && type != "float32" &&
            type != "double" && type != "float64") {
          return bad(absl::StrCat("binary coordinate \"", AsAbsl(words[2]),
                                  "\" of type \"", AsAbsl(type),
                                  "\" is not supported (OpenMesh reads it as "
                                  "0); use float or double"));
        }
      }
    }
  }
  size_t face = elements.size();
  for (size_t i = 0; i < elements.size(); ++i) {
    if (elements[i].name == "face") {
      face = i;
      break;
    }
  }
  const auto vertex =
      std::find_if(elements.begin(), elements.end(),
                   [](const Element& e) { return e.name == "vertex"; });
  if (vertex == elements.end() || vertex->coordinates != 3) {
    return absl::InvalidArgumentError(
        "PLY header has no vertex element with x, y and z properties");
  }
  // OpenMesh reads every element up to the faces and stops there.
  for (size_t i = 0; i < elements.size() && i <= face; ++i) {
    for (const std::string& list : elements[i].lists) {
      if (i == face && (list == "vertex_indices" || list == "vertex_index")) {
        continue;
      }
      return absl::InvalidArgumentError(absl::StrCat(
          "PLY list property \"", list, "\" of element \"", elements[i].name,
          "\" is not supported (OpenMesh would misread everything after "
          "it)"));
    }
  }
  return face + 1 >= elements.size();
}

}  // namespace radish
