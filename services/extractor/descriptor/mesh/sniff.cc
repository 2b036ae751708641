#include "services/extractor/descriptor/mesh/sniff.h"

#include <algorithm>
#include <array>
#include <cstdint>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "services/extractor/descriptor/mesh/text_scan.h"

namespace radish {
namespace {

// OBJ looks at up to kObjMaxLines statements, on whole lines inside this
// window only: enough for any header of comments, small enough that sniffing
// a large file stays cheap.
constexpr size_t kObjWindow = 64 << 10;
constexpr int kObjMaxLines = 64;

std::string_view FirstToken(std::string_view line) {
  size_t begin = 0;
  while (begin < line.size() && IsBlank(line[begin])) ++begin;
  size_t end = begin;
  while (end < line.size() && !IsBlank(line[end])) ++end;
  return line.substr(begin, end - begin);
}

// Statement keywords of the OBJ specification (plus "vc", a common vertex
// colour extension). Anything else on a leading line means "not OBJ".
bool IsObjKeyword(std::string_view word) {
  static constexpr std::array<std::string_view, 37> kKeywords = {
      "v",          "vt",        "vn",    "vp",    "vc",   "f",
      "l",          "p",         "o",     "g",     "s",    "usemtl",
      "mtllib",     "cstype",    "deg",   "bmat",  "step", "curv",
      "curv2",      "surf",      "parm",  "trim",  "hole", "scrv",
      "sp",         "end",       "con",   "mg",    "call", "csh",
      "shadow_obj", "trace_obj", "ctech", "stech", "lod",  "maplib",
      "usemap"};
  return std::find(kKeywords.begin(), kKeywords.end(), word) != kKeywords.end();
}

bool LooksLikeObj(std::string_view bytes) {
  if (bytes.substr(0, kObjWindow).find('\0') != std::string_view::npos) {
    return false;
  }
  const size_t window = std::min(bytes.size(), kObjWindow);
  bool geometry = false;
  int lines = 0;
  size_t pos = absl::StartsWith(AsAbsl(bytes), "\xEF\xBB\xBF") ? 3 : 0;
  while (pos < window && lines < kObjMaxLines) {
    size_t eol = bytes.find('\n', pos);
    // A line cut by the window could end inside its keyword: stop before it.
    if (eol == std::string_view::npos) {
      if (bytes.size() > window) break;
      eol = bytes.size();
    } else if (eol >= window) {
      break;
    }
    const std::string_view word = FirstToken(bytes.substr(pos, eol - pos));
    pos = eol + 1;
    if (word.empty() || word[0] == '#') continue;
    if (!IsObjKeyword(word)) return false;
    geometry |= word == "v" || word == "vt" || word == "vn" || word == "f";
    ++lines;
  }
  return geometry;
}

// A JSON object whose first member (after blanks) is "asset", or that names
// "asset" and "version" in its first kilobytes: what glTF writers produce.
bool LooksLikeGltfJson(std::string_view bytes) {
  size_t pos = absl::StartsWith(AsAbsl(bytes), "\xEF\xBB\xBF") ? 3 : 0;
  while (pos < bytes.size() && IsBlank(bytes[pos])) ++pos;
  if (pos >= bytes.size() || bytes[pos] != '{') return false;
  const std::string_view head = bytes.substr(pos, 4096);
  return head.find("\"asset\"") != std::string_view::npos &&
         head.find("\"version\"") != std::string_view::npos;
}

}  // namespace

size_t SkipBlankAndCommentLines(std::string_view bytes, size_t pos) {
  if (pos == 0 && absl::StartsWith(AsAbsl(bytes), "\xEF\xBB\xBF")) pos = 3;
  while (pos < bytes.size()) {
    if (IsBlank(bytes[pos])) {
      ++pos;
    } else if (bytes[pos] == '#') {
      const size_t eol = bytes.find('\n', pos);
      pos = eol == std::string_view::npos ? bytes.size() : eol + 1;
    } else {
      break;
    }
  }
  return pos;
}

OffKeyword ParseOffKeyword(std::string_view text) {
  OffKeyword k;
  size_t i = 0;
  if (absl::StartsWith(AsAbsl(text), "ST")) i += 2;
  if (i < text.size() && text[i] == 'C') ++i;
  if (i < text.size() && text[i] == 'N') ++i;
  if (i < text.size() && text[i] == '4') {
    k.four_d = true;
    ++i;
  }
  if (i < text.size() && text[i] == 'n') {
    k.n_dim = true;
    ++i;
  }
  if (text.substr(i, 3) != "OFF") return {};
  i += 3;
  // "OFFSET" is not OFF; "OFF490 518 0" is (counts glued to the keyword).
  if (i < text.size() && !IsBlank(text[i]) && !absl::ascii_isdigit(text[i])) {
    return {};
  }
  k.valid = true;
  k.length = i;
  size_t j = i;
  while (j < text.size() && (text[j] == ' ' || text[j] == '\t')) ++j;
  if (text.substr(j, 6) == "BINARY" &&
      (j + 6 == text.size() || IsBlank(text[j + 6]))) {
    k.binary = true;
    k.length = j + 6;
  }
  return k;
}

bool LooksLikeAsciiStl(std::string_view bytes) {
  size_t pos = 0;
  while (pos < bytes.size() && IsBlank(bytes[pos])) ++pos;
  const std::string_view rest = bytes.substr(pos);
  if (!absl::StartsWithIgnoreCase(AsAbsl(rest), "solid")) return false;
  if (rest.size() > 5 && !IsBlank(rest[5])) return false;
  const size_t eol = rest.find('\n');
  if (eol == std::string_view::npos) return false;
  const std::string_view next = FirstToken(rest.substr(eol + 1, 4096));
  return absl::EqualsIgnoreCase(AsAbsl(next), "facet") ||
         absl::EqualsIgnoreCase(AsAbsl(next), "endsolid");
}

bool HasBinaryStlSize(std::string_view bytes) {
  if (bytes.size() < 84) return false;
  // The count is little-endian whatever the host is.
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data() + 80);
  const uint32_t count = uint32_t{p[0]} | uint32_t{p[1]} << 8 |
                         uint32_t{p[2]} << 16 | uint32_t{p[3]} << 24;
  return bytes.size() - 84 == 50 * static_cast<uint64_t>(count);
}

SniffResult SniffMeshFormat(std::string_view bytes) {
  if (bytes.empty()) return {};
  if (absl::StartsWith(AsAbsl(bytes), "glTF")) {
    return {MeshFormat::kGlb, "starts with the \"glTF\" magic (GLB)"};
  }
  if (LooksLikeGltfJson(bytes)) {
    return {MeshFormat::kGltf, "a JSON object with an \"asset\" member (glTF)"};
  }
  if (absl::StartsWith(AsAbsl(bytes), "ply\n") ||
      absl::StartsWith(AsAbsl(bytes), "ply\r\n")) {
    return {MeshFormat::kPly, "starts with the \"ply\" magic line"};
  }
  const size_t start = SkipBlankAndCommentLines(bytes);
  if (ParseOffKeyword(bytes.substr(start)).valid) {
    return {MeshFormat::kOff, "starts with an OFF header keyword"};
  }
  if (LooksLikeAsciiStl(bytes)) {
    return {MeshFormat::kStl, "starts with \"solid\" and a facet (ASCII STL)"};
  }
  if (HasBinaryStlSize(bytes)) {
    return {MeshFormat::kStl,
            "size is 84 + 50 * its triangle count (binary STL)"};
  }
  if (LooksLikeObj(bytes)) {
    return {MeshFormat::kObj, "its first lines are OBJ statements"};
  }
  return {};
}

}  // namespace radish
