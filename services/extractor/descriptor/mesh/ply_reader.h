// Reads PLY 1.0 (ascii, binary_little_endian, binary_big_endian) into
// radish's triangle soup, with a parser of radish's own (spec §1.1 allows
// one where OpenMesh cannot read a format as users write it). It scans the
// bytes in memory, as the OBJ and OFF readers do, and is several times
// faster than OpenMesh's stream reader (docs/descriptor.md).
//
// The header (ply_header.h) may list any elements in any order with any
// properties of any PLY type. What is kept:
// - vertex: x, y, z of any numeric type, as double (ASCII text as written,
//   whatever type the header declares). There must be exactly one vertex
//   element and it must have scalar x, y and z.
// - face: the list vertex_indices (or vertex_index), any count and index
//   types; polygons are fan-triangulated (a k-gon gives k - 2 triangles) and
//   every face is kept as listed (repeated indices included).
// - tristrips: the list vertex_indices, strips separated by -1; each strip
//   gives triangles of alternating winding, and the degenerate ones (two
//   equal corners, which strips use to stitch) are dropped. Each triangle
//   counts as a source face.
// What is dropped: every other property of these elements (colours,
// normals, texture coordinates, face texcoord lists, flags) silently, as the
// OBJ and OFF readers drop them; lists are skipped by their count. Whole
// other elements (edge, material, ...) are skipped too, named with their
// counts in one spdlog warning per file, since they may hold what a user
// thinks is part of the shape. Data after the last element is ignored with
// one warning naming where it starts, and is an error when it reads as one
// more record of that element (the header's count is wrong), as off_reader.h
// treats it.
//
// Refused (InvalidArgumentError, the element and record named, with the line
// in ASCII or the byte offset in binary): what ParsePlyHeader refuses, no
// vertex element or no x, y, z, two vertex elements, a face element without
// vertex indices, counts the input cannot hold (checked before anything is
// allocated), more faces than limits.max_faces in the header, truncated data,
// text that is not a number (NaN and Inf in ASCII included: binary NaN goes
// on to ValidateMesh), a negative list count, a face of fewer than 3
// vertices, an index out of range. Over limits.max_faces triangles it still
// counts to the end (no storage) so the message gives the file's total.
// Thread-safe.
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_PLY_READER_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_PLY_READER_H_

#include <string_view>

#include "absl/status/statusor.h"
#include "services/extractor/descriptor/mesh/mesh.h"
#include "services/extractor/descriptor/mesh/reader.h"

namespace radish {

// The message does not name the file (the caller adds that); `subject`
// names the input in warnings.
absl::StatusOr<Mesh> ReadPly(std::string_view bytes, const MeshLimits& limits,
                             std::string_view subject = "mesh");

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_PLY_READER_H_
