// Checks a 3MF package (a zip archive) before assimp opens it. Debian's
// assimp 5.2 is built with its assertions on, and two of them abort the
// whole process on a bad package: one wraps the close of every zip entry it
// extracts (ZipArchiveIOSystem.cpp: an entry whose data does not match its
// CRC-32), one follows the opening of the part the root relationship names
// (D3MFOpcPackage.cpp: a part the archive does not hold). So every entry of
// the central directory is extracted here first, as assimp's unzip would
// (stored or deflated, to the size the directory declares) and its CRC-32
// compared, and the 3D model part that _rels/.rels names must be a non-empty
// entry. Zip64 sizes and offsets are understood.
//
// InvalidArgumentError naming the entry for a damaged or cut archive, an
// encrypted entry, a compression method other than stored and deflate,
// entries that inflate to over `max_inflated_bytes` in all (a zip bomb), and
// a root relationship that is missing or names no entry.
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_ASSIMP_ZIP_CHECK_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_ASSIMP_ZIP_CHECK_H_

#include <cstdint>
#include <string_view>

#include "absl/status/status.h"

namespace radish {

absl::Status CheckThreeMfPackage(std::string_view bytes,
                                 uint64_t max_inflated_bytes);

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_ASSIMP_ZIP_CHECK_H_
