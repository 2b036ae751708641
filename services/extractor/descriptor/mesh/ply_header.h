// The header of a PLY file (format 1.0): its format, its elements in order
// and their properties. ply_reader.h reads the body it describes.
//
// Accepted: "ply" then lines of format (ascii, binary_little_endian,
// binary_big_endian; version 1.0), comment, obj_info, element <name>
// <count>, property <type> <name> and property list <count type> <item
// type> <name>, up to end_header. Lines may end with CRLF; blank lines are
// skipped. Every scalar type has both its names (char/int8, uchar/uint8,
// short/int16, ushort/uint16, int/int32, uint/uint32, float/float32,
// double/float64). Thread-safe (no state).
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_PLY_HEADER_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_PLY_HEADER_H_

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"

namespace radish::mesh_internal {

enum class PlyFormat { kAscii, kBinaryLittleEndian, kBinaryBigEndian };

enum class PlyType {
  kInt8,
  kUint8,
  kInt16,
  kUint16,
  kInt32,
  kUint32,
  kFloat32,
  kFloat64,
};

// Bytes of one value in a binary file.
size_t PlyTypeSize(PlyType type);
bool PlyTypeIsInteger(PlyType type);

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;  // a list's item type
  bool is_list = false;
  PlyType count_type = PlyType::kUint8;  // lists only
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> properties;
  size_t line = 0;  // of its "element" line, for messages
};

struct PlyHeader {
  PlyFormat format = PlyFormat::kAscii;
  std::vector<PlyElement> elements;
  size_t body_start = 0;  // offset of the first byte after end_header's line
  size_t body_line = 0;   // 1-based line number of body_start
};

// InvalidArgumentError naming the header line for: no "ply" magic, no
// end_header line, an unknown keyword, format or type, a version other than
// 1.0, a property before any element, a count that is not a number, a
// format line missing or repeated. The element contents (x, y, z, faces)
// are the reader's to judge.
absl::StatusOr<PlyHeader> ParsePlyHeader(std::string_view bytes);

}  // namespace radish::mesh_internal

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_PLY_HEADER_H_
