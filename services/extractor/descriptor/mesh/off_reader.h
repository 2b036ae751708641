// Reads ASCII OFF into radish's triangle soup, with a parser of radish's own
// (spec §1.1 allows one where OpenMesh cannot read a format as users write
// it; it is also several times faster than OpenMesh's stream reader).
//
// OFF as users meet it: header keyword [ST][C][N]OFF, '#' comments anywhere
// (whole lines, and "# ..." after the values of a line, the counts line
// included), counts on the keyword line ("OFF 8 12 0", "OFF8 12 0") or
// after it, the edge count optional. A vertex line is read for its first
// three numbers (colours, normals and texture coordinates after them are
// ignored); a face line for its vertex count k and k indices (face colours,
// integer or float, after them are ignored). Polygons are fan-triangulated
// (a k-gon gives k - 2 triangles); coordinates are read as double.
//
// The header's counts are trusted: text after the announced vertices and
// faces (one public collection appends an editor's filter script) is
// ignored with one spdlog warning per file naming the line where it starts;
// it is an error only when that line reads as another vertex or face, which
// means the header's count is wrong.
//
// Refused, with a reason naming the line: OFF BINARY, 4OFF and nOFF, fewer
// elements than announced, a vertex line with fewer than three numbers or a
// NaN/Inf/text coordinate, a face with fewer than 3 vertices or an index out
// of range. Thread-safe.
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_OFF_READER_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_OFF_READER_H_

#include <string_view>

#include "absl/status/statusor.h"
#include "services/extractor/descriptor/mesh/mesh.h"
#include "services/extractor/descriptor/mesh/reader.h"

namespace radish {

// InvalidArgumentError for the refusals above; the message does not name the
// file (the caller adds that). `subject` names the input in the warning
// about ignored trailing text. Over limits.max_faces it still counts to the
// end (no storage) so the message gives the file's total.
absl::StatusOr<Mesh> ReadOff(std::string_view bytes, const MeshLimits& limits,
                             std::string_view subject = "mesh");

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_OFF_READER_H_
