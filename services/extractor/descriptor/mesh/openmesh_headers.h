// The PLY header, checked before OpenMesh reads the data: OpenMesh from a
// stream misreads some layouts silently, so radish reads the header itself
// and refuses what would be misread, with a reason. (OFF has a reader of
// radish's own, off_reader.h.)
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_OPENMESH_HEADERS_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_OPENMESH_HEADERS_H_

#include <cstddef>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"
#include "services/extractor/descriptor/mesh/reader.h"

namespace radish {

// Refuses, with a reason, the PLY layouts OpenMesh 9 misreads without a word:
// list properties other than the face's vertex indices (it skips a list as
// one scalar and reads everything after it misaligned), binary coordinates of
// an integer type (it reads them as 0) and list counts of a type it cannot
// read. Returns whether the face element is the last one (or there is none),
// i.e. whether the reader consumes the data to its end.
absl::StatusOr<bool> CheckPlyHeader(std::string_view bytes);

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_OPENMESH_HEADERS_H_
