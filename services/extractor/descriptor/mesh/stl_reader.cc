#include "services/extractor/descriptor/mesh/stl_reader.h"

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/status/status.h"
#include "absl/strings/escaping.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "services/extractor/descriptor/mesh/parse_number.h"
#include "services/extractor/descriptor/mesh/sniff.h"
#include "services/extractor/descriptor/mesh/text_scan.h"

namespace radish {
namespace {

using mesh_internal::ParseDouble;

constexpr size_t kHeaderBytes = 84;  // 80-byte header + uint32 count
constexpr size_t kFacetBytes = 50;   // normal, 3 corners, uint16 attribute

// Merges corners with equal positions into one vertex (see the header).
class VertexMerger {
 public:
  explicit VertexMerger(std::vector<Vec3>& vertices) : vertices_(vertices) {}

  uint32_t Add(double x, double y, double z) {
    const uint32_t next = static_cast<uint32_t>(vertices_.size());
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
      vertices_.push_back({x, y, z});
      return next;
    }
    // Adding +0.0 turns -0.0 into +0.0, so both find the same key.
    const auto [it, inserted] = index_.try_emplace(
        std::array<double, 3>{x + 0.0, y + 0.0, z + 0.0}, next);
    if (inserted) vertices_.push_back({x, y, z});
    return it->second;
  }

 private:
  std::vector<Vec3>& vertices_;
  absl::flat_hash_map<std::array<double, 3>, uint32_t> index_;
};

bool IsAsciiSpace(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' ||
         c == '\f';
}

// Whitespace-separated tokens of the whole input, with their line numbers.
class Tokens {
 public:
  explicit Tokens(std::string_view bytes) : bytes_(bytes) {}

  std::string_view Next() {
    while (pos_ < bytes_.size() && IsAsciiSpace(bytes_[pos_])) {
      if (bytes_[pos_] == '\n') ++line_;
      ++pos_;
    }
    token_line_ = line_;
    const size_t begin = pos_;
    while (pos_ < bytes_.size() && !IsAsciiSpace(bytes_[pos_])) ++pos_;
    return bytes_.substr(begin, pos_ - begin);
  }

  // Skips the rest of the current line (a solid's name).
  void SkipLine() {
    while (pos_ < bytes_.size() && bytes_[pos_] != '\n') ++pos_;
  }

  size_t line() const { return token_line_; }  // of the last token

 private:
  std::string_view bytes_;
  size_t pos_ = 0;
  size_t line_ = 1;
  size_t token_line_ = 1;
};

bool LooksLikeText(std::string_view bytes) {
  for (const char c : bytes) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x09 || (u > 0x0D && u < 0x20) || u == 0x7F) return false;
  }
  return true;
}

bool Is(std::string_view token, std::string_view keyword) {
  return absl::EqualsIgnoreCase(AsAbsl(token), AsAbsl(keyword));
}

std::string Quoted(std::string_view token) {
  return absl::StrCat("\"", absl::CHexEscape(AsAbsl(token.substr(0, 32))),
                      "\"");
}

absl::Status TooManyTriangles(uint64_t count, const MeshLimits& limits) {
  return absl::InvalidArgumentError(
      absl::StrCat(count, " triangles, over the limit of ", limits.max_faces));
}

absl::StatusOr<Mesh> ReadAsciiStl(std::string_view bytes,
                                  const MeshLimits& limits) {
  Mesh mesh;
  VertexMerger merger(mesh.vertices);
  Tokens tokens(bytes);
  std::vector<uint32_t> corners;
  uint64_t triangle_count = 0;

  // A facet's keyword `expected` did not come: truncation or a syntax error.
  auto unexpected = [&](std::string_view token, absl::string_view expected) {
    if (token.empty()) {
      return absl::InvalidArgumentError(absl::StrCat(
          "ASCII STL ends inside facet ", mesh.source_faces, " (truncated?)"));
    }
    return absl::InvalidArgumentError(absl::StrCat(
        "ASCII STL line ", tokens.line(), ", facet ", mesh.source_faces,
        ": expected ", expected, ", found ", Quoted(token)));
  };

  tokens.Next();  // "solid", as LooksLikeAsciiStl checked
  tokens.SkipLine();
  bool open = true;
  for (std::string_view token = tokens.Next();; token = tokens.Next()) {
    if (token.empty()) {
      if (open) {
        return absl::InvalidArgumentError(
            absl::StrCat("ASCII STL ends without \"endsolid\" after ",
                         mesh.source_faces, " facets (truncated?)"));
      }
      break;
    }
    // Several solids may follow each other in one file.
    if (Is(token, "endsolid") && open) {
      open = false;
      tokens.SkipLine();
      continue;
    }
    if (Is(token, "solid") && !open) {
      open = true;
      tokens.SkipLine();
      continue;
    }
    if (!open) {
      return absl::InvalidArgumentError(
          absl::StrCat("ASCII STL line ", tokens.line(), ": ", Quoted(token),
                       " after \"endsolid\""));
    }
    if (!Is(token, "facet")) {
      return absl::InvalidArgumentError(absl::StrCat(
          "ASCII STL line ", tokens.line(),
          ": expected \"facet\" or \"endsolid\", found ", Quoted(token)));
    }
    token = tokens.Next();
    if (Is(token, "normal")) {
      // Normals are recomputed from the corners; some writers put "nan".
      for (int i = 0; i < 3; ++i) {
        if (tokens.Next().empty()) return unexpected("", "");
      }
      token = tokens.Next();
    }
    if (!Is(token, "outer")) return unexpected(token, "\"outer loop\"");
    if (!Is(token = tokens.Next(), "loop")) {
      return unexpected(token, "\"outer loop\"");
    }
    corners.clear();
    while (Is(token = tokens.Next(), "vertex")) {
      double xyz[3];
      for (double& c : xyz) {
        token = tokens.Next();
        if (token.empty()) return unexpected(token, "");
        if (!ParseDouble(token, &c)) {
          return absl::InvalidArgumentError(absl::StrCat(
              "ASCII STL line ", tokens.line(), ", facet ", mesh.source_faces,
              ": vertex coordinate ", Quoted(token), " is not a number"));
        }
      }
      corners.push_back(merger.Add(xyz[0], xyz[1], xyz[2]));
    }
    if (!Is(token, "endloop"))
      return unexpected(token, "\"vertex\" or \"endloop\"");
    if (!Is(token = tokens.Next(), "endfacet")) {
      return unexpected(token, "\"endfacet\"");
    }
    if (corners.size() < 3) {
      return absl::InvalidArgumentError(
          absl::StrCat("ASCII STL facet ", mesh.source_faces, " has ",
                       corners.size(), " vertices; a facet needs at least 3"));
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
  if (triangle_count > limits.max_faces) {
    return TooManyTriangles(triangle_count, limits);
  }
  return mesh;
}

// STL is little-endian whatever the host is.
uint32_t LoadLittleEndian32(const char* p) {
  const auto* u = reinterpret_cast<const unsigned char*>(p);
  return uint32_t{u[0]} | uint32_t{u[1]} << 8 | uint32_t{u[2]} << 16 |
         uint32_t{u[3]} << 24;
}

absl::StatusOr<Mesh> ReadBinaryStl(std::string_view bytes,
                                   const MeshLimits& limits) {
  if (bytes.size() < kHeaderBytes) {
    return absl::InvalidArgumentError(
        absl::StrCat("binary STL needs an 84-byte header, file has ",
                     bytes.size(), " bytes (truncated?)"));
  }
  const uint64_t count = LoadLittleEndian32(bytes.data() + 80);
  const uint64_t expected = kHeaderBytes + kFacetBytes * count;
  if (bytes.size() != expected) {
    return absl::InvalidArgumentError(absl::StrCat(
        "binary STL header announces ", count, " triangles (", expected,
        " bytes), file has ", bytes.size(), " bytes",
        bytes.size() < expected ? " (truncated?)" : " (wrong count?)"));
  }
  if (count > limits.max_faces) return TooManyTriangles(count, limits);
  Mesh mesh;
  mesh.triangles.reserve(count);
  mesh.vertices.reserve(count / 2 + 3);  // closed meshes: V ~ F / 2
  VertexMerger merger(mesh.vertices);
  for (uint64_t f = 0; f < count; ++f) {
    // Skip the normal: it is recomputed from the corners where needed.
    const char* p = bytes.data() + kHeaderBytes + kFacetBytes * f + 12;
    Triangle t;
    for (int c = 0; c < 3; ++c, p += 12) {
      const float x = std::bit_cast<float>(LoadLittleEndian32(p));
      const float y = std::bit_cast<float>(LoadLittleEndian32(p + 4));
      const float z = std::bit_cast<float>(LoadLittleEndian32(p + 8));
      t[c] = merger.Add(x, y, z);
    }
    mesh.triangles.push_back(t);
  }
  mesh.source_faces = count;
  return mesh;
}

}  // namespace

absl::StatusOr<Mesh> ReadStl(std::string_view bytes, const MeshLimits& limits) {
  if (LooksLikeAsciiStl(bytes)) return ReadAsciiStl(bytes, limits);
  if (HasBinaryStlSize(bytes)) return ReadBinaryStl(bytes, limits);
  // Neither: a truncated file. Text that starts with "solid" was ASCII (a
  // binary header seldom lacks control bytes in its first 512), and the ASCII
  // reader says where it ends; anything else gets the binary size message.
  size_t start = 0;
  while (start < bytes.size() && IsAsciiSpace(bytes[start])) ++start;
  if (absl::StartsWithIgnoreCase(AsAbsl(bytes.substr(start)), "solid") &&
      LooksLikeText(bytes.substr(0, 512))) {
    return ReadAsciiStl(bytes, limits);
  }
  return ReadBinaryStl(bytes, limits);
}

}  // namespace radish
