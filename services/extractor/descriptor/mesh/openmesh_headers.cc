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
