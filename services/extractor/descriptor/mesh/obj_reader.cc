#include "services/extractor/descriptor/mesh/obj_reader.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "services/extractor/descriptor/mesh/parse_number.h"
#include "services/extractor/descriptor/mesh/text_scan.h"

namespace radish {
namespace {

using mesh_internal::ParseDouble;
using mesh_internal::ParseInt64;

// Splits one line into whitespace-separated tokens, lazily.
class Tokens {
 public:
  explicit Tokens(std::string_view line) : line_(line) {}
  std::string_view Next() {
    while (pos_ < line_.size() && IsSpaceInLine(line_[pos_])) ++pos_;
    const size_t begin = pos_;
    while (pos_ < line_.size() && !IsSpaceInLine(line_[pos_])) ++pos_;
    return line_.substr(begin, pos_ - begin);
  }

 private:
  std::string_view line_;
  size_t pos_ = 0;
};

// `line` without trailing '\r', spaces and tabs, and whether it then ends
// with the continuation mark '\' (which is cut too).
bool CutContinuation(std::string_view* line) {
  std::string_view l = *line;
  while (!l.empty() &&
         (l.back() == '\r' || l.back() == ' ' || l.back() == '\t')) {
    l.remove_suffix(1);
  }
  if (l.empty() || l.back() != '\\') return false;
  l.remove_suffix(1);
  *line = l;
  return true;
}

absl::Status LineError(size_t line, absl::string_view what) {
  return absl::InvalidArgumentError(
      absl::StrCat("OBJ line ", line, ": ", what));
}

std::string Quoted(std::string_view token) {
  return absl::StrCat("\"", absl::CHexEscape(AsAbsl(token.substr(0, 32))),
                      "\"");
}

// A positive index that points past the vertices read so far: legal if the
// vertex comes later, checked once the whole file is read.
struct ForwardReference {
  uint64_t face;
  size_t line;
  int64_t index;  // as written (1-based)
};

}  // namespace

absl::StatusOr<Mesh> ReadObj(std::string_view bytes, const MeshLimits& limits) {
  if (const void* nul = std::memchr(bytes.data(), '\0', bytes.size())) {
    const size_t offset = static_cast<const char*>(nul) - bytes.data();
    const size_t line =
        1 + std::count(bytes.begin(), bytes.begin() + offset, '\n');
    return LineError(line, "contains a NUL byte; OBJ is text (binary data?)");
  }
  Mesh mesh;
  std::vector<uint32_t> corners;
  std::vector<ForwardReference> forward;
  uint64_t triangle_count = 0;
  size_t line_number = 0;
  size_t pos = bytes.substr(0, 3) == "\xEF\xBB\xBF" ? 3 : 0;
  // The next physical line; errors name the last one of a logical line.
  auto next_line = [&]() {
    size_t eol = bytes.find('\n', pos);
    if (eol == std::string_view::npos) eol = bytes.size();
    const std::string_view line = bytes.substr(pos, eol - pos);
    pos = eol + 1;
    ++line_number;
    return line;
  };
  std::string joined;  // a logical line continued with '\' over several
  while (pos < bytes.size()) {
    std::string_view line = next_line();
    if (CutContinuation(&line)) {
      joined.assign(line);
      while (pos < bytes.size()) {
        std::string_view more = next_line();
        const bool again = CutContinuation(&more);
        joined += ' ';
        joined.append(more);
        if (!again) break;
      }
      line = joined;
    }
    Tokens tokens(line);
    const std::string_view keyword = tokens.Next();

    if (keyword == "v") {
      double xyz[3];
      for (double& c : xyz) {
        const std::string_view token = tokens.Next();
        if (!ParseDouble(token, &c)) {
          return LineError(
              line_number,
              token.empty() ? std::string("vertex has fewer than 3 coordinates")
                            : absl::StrCat("vertex coordinate ", Quoted(token),
                                           " is not a number"));
        }
      }
      if (mesh.vertices.size() >= std::numeric_limits<uint32_t>::max()) {
        return LineError(line_number, "more vertices than radish can index");
      }
      mesh.vertices.push_back({xyz[0], xyz[1], xyz[2]});
    } else if (keyword == "f") {
      const uint64_t face = mesh.source_faces;
      const int64_t defined = static_cast<int64_t>(mesh.vertices.size());
      corners.clear();
      for (std::string_view token = tokens.Next(); !token.empty();
           token = tokens.Next()) {
        // "i", "i/t", "i//n", "i/t/n": only the position index matters.
        const std::string_view index_text = token.substr(0, token.find('/'));
        int64_t index;
        if (!ParseInt64(index_text, &index)) {
          return LineError(line_number,
                           absl::StrCat("face corner ", Quoted(token),
                                        " does not start with a vertex index"));
        }
        int64_t resolved;
        if (index > 0) {
          resolved = index - 1;
          if (resolved >= defined) {
            forward.push_back({face, line_number, index});
          }
        } else if (index < 0) {
          resolved = defined + index;
          if (resolved < 0) {
            return LineError(line_number,
                             absl::StrCat("face ", face, " refers to vertex ",
                                          index, ", before the first of the ",
                                          defined, " vertices defined so far"));
          }
        } else {
          return LineError(line_number,
                           absl::StrCat("face ", face,
                                        " refers to vertex 0; OBJ indices "
                                        "start at 1"));
        }
        if (resolved >= std::numeric_limits<uint32_t>::max()) {
          return LineError(
              line_number,
              absl::StrCat("face ", face, " refers to vertex ", index,
                           ", beyond what radish can "
                           "index"));
        }
        corners.push_back(static_cast<uint32_t>(resolved));
      }
      if (corners.size() < 3) {
        return LineError(line_number,
                         absl::StrCat("face ", face, " has ", corners.size(),
                                      " vertices; a face needs at least 3"));
      }
      triangle_count += corners.size() - 2;
      // Past the limit, only count: the final message gives the total.
      if (triangle_count <= limits.max_faces) {
        for (size_t i = 1; i + 1 < corners.size(); ++i) {
          mesh.triangles.push_back({corners[0], corners[i], corners[i + 1]});
        }
      }
      ++mesh.source_faces;
    }
    // Anything else (comments, vt, vn, o, g, s, usemtl, mtllib, ...) carries
    // nothing radish uses.
  }
  for (const ForwardReference& ref : forward) {
    if (ref.index > static_cast<int64_t>(mesh.vertices.size())) {
      return LineError(ref.line,
                       absl::StrCat("face ", ref.face, " refers to vertex ",
                                    ref.index, " of ", mesh.vertices.size(),
                                    " (OBJ indices start at 1)"));
    }
  }
  if (triangle_count > limits.max_faces) {
    return absl::InvalidArgumentError(absl::StrCat(
        triangle_count, " triangles, over the limit of ", limits.max_faces));
  }
  return mesh;
}

}  // namespace radish
