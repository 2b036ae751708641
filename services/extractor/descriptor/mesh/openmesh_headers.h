// The OFF and PLY headers, checked before OpenMesh reads the data: OpenMesh
// from a stream understands less than the formats allow and misreads some
// layouts silently, so radish reads the header itself and either rewrites it
// (OFF) or refuses what would be misread (PLY), with a reason.
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_OPENMESH_HEADERS_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_OPENMESH_HEADERS_H_

#include <cstddef>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"
#include "services/extractor/descriptor/mesh/reader.h"

namespace radish {

// An OFF header rewritten for OpenMesh, which from a stream only understands
// "OFF" on a line of its own followed by the counts: its header flags (C, N,
// ST, BINARY) are set only when it opens a file by name, which radish never
// does, so it reads the plain layout and skips the rest of each vertex line.
struct OffHeader {
  std::string head;   // "OFF\n<nv> <nf> 0\n"
  size_t body_start;  // offset of the first vertex's data in the input
};

// InvalidArgumentError naming the line for a header radish cannot read, or
// one whose counts the remaining bytes cannot hold or over limits.max_faces.
absl::StatusOr<OffHeader> ParseOffHeader(std::string_view bytes,
                                         const MeshLimits& limits);

// Refuses, with a reason, the PLY layouts OpenMesh 9 misreads without a word:
// list properties other than the face's vertex indices (it skips a list as
// one scalar and reads everything after it misaligned), binary coordinates of
// an integer type (it reads them as 0) and list counts of a type it cannot
// read. Returns whether the face element is the last one (or there is none),
// i.e. whether the reader consumes the data to its end.
absl::StatusOr<bool> CheckPlyHeader(std::string_view bytes);

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_OPENMESH_HEADERS_H_
