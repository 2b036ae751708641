#include "services/extractor/descriptor/mesh/off_reader.h"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "services/extractor/descriptor/mesh/parse_number.h"
#include "services/extractor/descriptor/mesh/sniff.h"
#include "services/extractor/descriptor/mesh/text_scan.h"
#include "spdlog/spdlog.h"

namespace radish {
namespace {

using mesh_internal::ParseDouble;
using mesh_internal::ParseInt64;

struct Counts {
  uint64_t vertices = 0;
  uint64_t faces = 0;
  size_t body_start = 0;  // offset just after the last count
};

// The keyword and the counts: vertices and faces, then edges (ignored) if on
// the same line. Comments may come between and after them.
absl::StatusOr<Counts> ParseHeader(std::string_view bytes,
                                   const MeshLimits& limits) {
  const size_t start = SkipBlankAndCommentLines(bytes);
  const OffKeyword keyword = ParseOffKeyword(bytes.substr(start));
  if (!keyword.valid) {
    return absl::InvalidArgumentError(
        "OFF file does not start with an OFF header keyword ([ST][C][N]OFF)");
  }
  if (keyword.binary) {
    return absl::InvalidArgumentError(
        "binary OFF is not supported; convert it to ASCII OFF, PLY or STL");
  }
  if (keyword.four_d || keyword.n_dim) {
    return absl::InvalidArgumentError(absl::StrCat(
        "OFF variant \"", AsAbsl(bytes.substr(start, keyword.length)),
        "\" is not supported: only 3-D coordinates"));
  }
  size_t pos = start + keyword.length;
  uint64_t counts[3] = {0, 0, 0};
  static constexpr const char* kCountNames[3] = {"vertex", "face", "edge"};
  for (int i = 0; i < 3; ++i) {
    if (i < 2) {
      pos = SkipBlankAndCommentLines(bytes, pos);
    } else {
      while (pos < bytes.size() && IsSpaceInLine(bytes[pos])) ++pos;
      if (pos >= bytes.size() || !absl::ascii_isdigit(bytes[pos])) break;
    }
    const char* first = bytes.data() + pos;
    const char* last = bytes.data() + bytes.size();
    const auto [end, ec] = std::from_chars(first, last, counts[i]);
    if (ec != std::errc() || (end != last && !IsBlank(*end) && *end != '#')) {
      return absl::InvalidArgumentError(absl::StrCat(
          "OFF header: expected the ", kCountNames[i], " count, found \"",
          TokenAt(bytes, pos), "\" on line ", LineOf(bytes, pos)));
    }
    pos = end - bytes.data();
  }
  const Counts c{counts[0], counts[1], pos};
  if (c.faces > limits.max_faces) {
    return absl::InvalidArgumentError(absl::StrCat(
        "OFF header announces ", c.faces, " faces, over the limit of ",
        limits.max_faces, " triangles"));
  }
  // "0 0 0\n" and "3 0 0 0\n" are the shortest vertex and face lines.
  const uint64_t remaining = bytes.size() - pos;
  if (c.vertices > remaining || c.faces > remaining ||
      6 * c.vertices + 8 * c.faces > remaining + 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("OFF header announces ", c.vertices, " vertices and ",
                     c.faces, " faces, more than the remaining ", remaining,
                     " bytes can hold (truncated?)"));
  }
  return c;
}

// The data lines of the body, comments and blank lines skipped.
class Lines {
 public:
  Lines(std::string_view bytes, size_t pos)
      : bytes_(bytes), pos_(pos), next_number_(LineOf(bytes, pos)) {}

  // The next line with data (comment cut off), or false at the end.
  bool Next() {
    while (pos_ < bytes_.size()) {
      const char* begin = bytes_.data() + pos_;
      const void* nl = std::memchr(begin, '\n', bytes_.size() - pos_);
      const size_t eol =
          nl ? static_cast<const char*>(nl) - bytes_.data() : bytes_.size();
      start_ = pos_;
      number_ = next_number_++;
      std::string_view line = bytes_.substr(pos_, eol - pos_);
      pos_ = eol + 1;
      if (const size_t hash = line.find('#'); hash != line.npos) {
        line = line.substr(0, hash);
      }
      size_t b = 0;
      while (b < line.size() && IsSpaceInLine(line[b])) ++b;
      if (b == line.size()) continue;
      line_ = line.substr(b);
      token_ = 0;
      return true;
    }
    return false;
  }
  // Whether another data line follows the current one.
  bool AnyMore() const {
    Lines copy = *this;
    return copy.Next();
  }
  // The next token of the current line; empty at its end.
  std::string_view Token() {
    while (token_ < line_.size() && IsSpaceInLine(line_[token_])) ++token_;
    const size_t begin = token_;
    while (token_ < line_.size() && !IsSpaceInLine(line_[token_])) ++token_;
    return line_.substr(begin, token_ - begin);
  }
  size_t number() const { return number_; }
  size_t start() const { return start_; }
  std::string_view line() const { return line_; }

 private:
  std::string_view bytes_;
  size_t pos_;
  size_t next_number_;
  size_t number_ = 0;
  size_t start_ = 0;
  std::string_view line_;
  size_t token_ = 0;
};

std::string Shown(std::string_view token) {
  return absl::CHexEscape(AsAbsl(token.substr(0, 16)));
}

absl::Status Truncated(uint64_t announced, const char* what, uint64_t read) {
  return absl::InvalidArgumentError(
      absl::StrCat("OFF header announces ", announced, " ", what,
                   ", file ends after ", read, " (truncated?)"));
}

// What a line after the announced data reads as: "" (neither), "face" or
// "vertex".
const char* ReadsAs(Lines line, uint64_t vertices) {
  int64_t k;
  std::string_view token = line.Token();
  std::vector<std::string_view> rest;
  for (std::string_view t = line.Token(); !t.empty(); t = line.Token()) {
    rest.push_back(t);
  }
  if (ParseInt64(token, &k) && k >= 3 &&
      rest.size() >= static_cast<uint64_t>(k)) {
    bool indices = true;
    for (int64_t i = 0; i < k && indices; ++i) {
      int64_t v;
      indices = ParseInt64(rest[i], &v) && v >= 0 &&
                static_cast<uint64_t>(v) < vertices;
    }
    if (indices) return "face";
  }
  double x;
  if (rest.size() >= 2 && ParseDouble(token, &x) && ParseDouble(rest[0], &x) &&
      ParseDouble(rest[1], &x)) {
    return "vertex";
  }
  return "";
}

}  // namespace

absl::StatusOr<Mesh> ReadOff(std::string_view bytes, const MeshLimits& limits,
                             std::string_view subject) {
  absl::StatusOr<Counts> counts = ParseHeader(bytes, limits);
  if (!counts.ok()) return counts.status();
  const uint64_t nv = counts->vertices;
  const uint64_t nf = counts->faces;
  Mesh mesh;
  mesh.vertices.reserve(nv);
  mesh.triangles.reserve(nf);
  Lines lines(bytes, counts->body_start);

  for (uint64_t v = 0; v < nv; ++v) {
    if (!lines.Next()) return Truncated(nv, "vertices", v);
    double xyz[3];
    for (int i = 0; i < 3; ++i) {
      const std::string_view token = lines.Token();
      if (token.empty()) {
        if (!lines.AnyMore()) return Truncated(nv, "vertices", v);
        return absl::InvalidArgumentError(absl::StrCat(
            "OFF vertex ", v, " on line ", lines.number(), " has ", i,
            " coordinates; a vertex needs 3 (is the header's vertex count "
            "right?)"));
      }
      if (!ParseDouble(token, &xyz[i]) || !std::isfinite(xyz[i])) {
        return absl::InvalidArgumentError(
            absl::StrCat("OFF vertex ", v, ": expected a number, found \"",
                         Shown(token), "\" on line ", lines.number(),
                         " (NaN, Inf and text are not numbers here)"));
      }
    }
    mesh.vertices.push_back({xyz[0], xyz[1], xyz[2]});
  }

  std::vector<uint32_t> corners;
  uint64_t triangle_count = 0;
  for (uint64_t f = 0; f < nf; ++f) {
    if (!lines.Next()) return Truncated(nf, "faces", f);
    const std::string_view size_token = lines.Token();
    int64_t k;
    if (!ParseInt64(size_token, &k)) {
      return absl::InvalidArgumentError(absl::StrCat(
          "OFF face ", f, ": expected its vertex count (an integer), found \"",
          Shown(size_token), "\" on line ", lines.number(),
          " (is the header's vertex count right?)"));
    }
    if (k < 3) {
      return absl::InvalidArgumentError(
          absl::StrCat("OFF face ", f, " on line ", lines.number(), " has ", k,
                       " vertices; a face needs at least 3"));
    }
    corners.clear();
    for (int64_t i = 0; i < k; ++i) {
      const std::string_view token = lines.Token();
      if (token.empty()) {
        if (!lines.AnyMore()) return Truncated(nf, "faces", f);
        return absl::InvalidArgumentError(
            absl::StrCat("OFF face ", f, " on line ", lines.number(),
                         " announces ", k, " vertices, the line has ", i));
      }
      int64_t index;
      if (!ParseInt64(token, &index)) {
        return absl::InvalidArgumentError(
            absl::StrCat("OFF face ", f, ": expected a number, found \"",
                         Shown(token), "\" on line ", lines.number()));
      }
      if (index < 0 || static_cast<uint64_t>(index) >= nv) {
        return absl::InvalidArgumentError(
            absl::StrCat("OFF line ", lines.number(), ": face ", f,
                         " refers to vertex ", index, " of ", nv));
      }
      corners.push_back(static_cast<uint32_t>(index));
    }
    // Anything after the k indices (a face colour) is ignored.
    triangle_count += corners.size() - 2;
    if (triangle_count <= limits.max_faces) {
      for (size_t i = 1; i + 1 < corners.size(); ++i) {
        mesh.triangles.push_back({corners[0], corners[i], corners[i + 1]});
      }
    }
    ++mesh.source_faces;
  }

  if (lines.Next()) {
    const char* as = ReadsAs(lines, nv);
    if (*as != '\0') {
      return absl::InvalidArgumentError(
          absl::StrCat("OFF file has data after the ", nv, " vertices and ", nf,
                       " faces its header announces: line ", lines.number(),
                       " reads as another ", as, ", so the header's ",
                       *as == 'f' ? "face count is" : "counts are",
                       " wrong (\"", Shown(lines.line()), "\")"));
    }
    spdlog::warn(
        "{}: OFF text after the {} vertices and {} faces its header "
        "announces is ignored, from line {} on (\"{}\")",
        std::string(subject), nv, nf, lines.number(), Shown(lines.line()));
  }
  if (triangle_count > limits.max_faces) {
    return absl::InvalidArgumentError(absl::StrCat(
        triangle_count, " triangles, over the limit of ", limits.max_faces));
  }
  return mesh;
}

}  // namespace radish
