// Tells a mesh format from the bytes alone: the last rule of the format table
// in reader.cc, used when there is neither a hint nor a known extension.
// Conservative: kUnknown unless the content clearly matches one format, so a
// wrong guess never turns into a misleading parse error. Thread-safe.
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_SNIFF_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_SNIFF_H_

#include <cstddef>
#include <string_view>

#include "services/extractor/descriptor/mesh/reader.h"

namespace radish {

struct SniffResult {
  MeshFormat format = MeshFormat::kUnknown;
  // What matched, for messages: e.g. "starts with \"ply\"". Static storage.
  std::string_view evidence;
};

// Rules, first match wins:
//   GLB         "glTF" magic;
//   glTF        a JSON object naming "asset" and "version" in its first 4 KiB;
//   PLY         "ply" magic line;
//   OFF         a [ST][C][N][4][n]OFF[ BINARY] keyword, after blank and '#'
//               lines (counts may follow on the same line);
//   ASCII STL   "solid" and a next line starting "facet" or "endsolid"
//               (binary headers may start with "solid" too, but their next
//               "line" is not text);
//   binary STL  size == 84 + 50 * (uint32 at offset 80);
//   OBJ         text whose first lines are all comments or OBJ statements,
//               at least one of them a "v" line.
SniffResult SniffMeshFormat(std::string_view bytes);

// The OFF header keyword at the start of `text`: [ST][C][N][4][n]OFF, then
// optionally " BINARY" on the same line. Counts may be glued to the keyword
// ("OFF490 518 0", as some collections write), so only letters are consumed.
struct OffKeyword {
  bool valid = false;
  bool four_d = false;  // "4OFF": homogeneous coordinates
  bool n_dim = false;   // "nOFF": dimension given in the header
  bool binary = false;  // "OFF BINARY"
  size_t length = 0;    // bytes of `text` consumed, BINARY included
};
OffKeyword ParseOffKeyword(std::string_view text);

// Skips blank lines, '#' comment lines and a UTF-8 byte-order mark; returns
// the offset of the first other byte (bytes.size() when there is none).
size_t SkipBlankAndCommentLines(std::string_view bytes, size_t pos = 0);

// The ASCII STL rule above (keywords in any case); ReadStl uses it to choose
// between ASCII and binary.
bool LooksLikeAsciiStl(std::string_view bytes);

// True when `bytes` is a binary STL by size: 84 + 50 * triangle count.
bool HasBinaryStlSize(std::string_view bytes);

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_SNIFF_H_
