// Reads Wavefront OBJ into radish's triangle soup, with a parser of radish's
// own (spec §1.1 allows one where OpenMesh cannot read a format correctly).
//
// OpenMesh 9's OBJ reader loses data without a word: it removes repeated
// vertices from a face and then drops the face ("f 7 7 7" occurs 405 times in
// four shapes-dev files), skips "v" lines it cannot parse (which shifts every
// later index), parses coordinates as float, and opens the "mtllib" paths the
// data names (a request could make it read /dev/zero). This reader keeps
// every face, reads coordinates as double and never touches the file system.
//
// Accepted: "v x y z [w | r g b]", "f" with i, i/t, i//n or i/t/n corners,
// negative (relative) indices, faces of any size >= 3 (fan-triangulated),
// forward references. Every other statement (vt, vn, o, g, s, usemtl,
// mtllib, l, p, ...) is ignored. A line ending with '\' continues on the
// next (as other OBJ readers take it).
// Thread-safe.
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_OBJ_READER_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_OBJ_READER_H_

#include <string_view>

#include "absl/status/statusor.h"
#include "services/extractor/descriptor/mesh/mesh.h"
#include "services/extractor/descriptor/mesh/reader.h"

namespace radish {

// InvalidArgumentError, naming the line, for unparsable statements and for
// indices that are zero or out of range; over limits.max_faces it still
// counts to the end (no storage) so the message gives the file's total.
absl::StatusOr<Mesh> ReadObj(std::string_view bytes, const MeshLimits& limits);

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_OBJ_READER_H_
