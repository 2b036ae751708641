// Reads PLY through OpenMesh's IO layer into radish's triangle soup.
// ReadMesh no longer uses it (ply_reader.h reads PLY); it stays as the peer
// that tests/bench/mesh_read_bench measures radish's PLY reader against and
// the reference ply_reader_test compares it with.
//
// The target is an OpenMesh::IO::BaseImporter of radish's own that only
// collects a face list: it never builds a half-edge mesh, so the faces such a
// mesh refuses ("complex edge": non-manifold, duplicated, inconsistently
// oriented) all survive. Polygons are fan-triangulated (a k-gon gives k - 2
// triangles). OpenMesh parses coordinates into float, so vertices carry
// float32 precision (stored as double).
//
// OpenMesh's readers do not stop at bad data: past the end of the input or at
// a non-number they keep delivering the counts their header announced, with
// stale or uninitialised values. So the stream throws at the first failed
// extraction (which stops the reader, and says where), the importer compares
// the delivered counts with the announced ones (reserve()) and refuses
// counts the input cannot hold, and data after the last element the reader
// consumes means a wrong count. Layouts OpenMesh 9 would misread silently are
// refused by name (see ReadMeshWithOpenMesh).
//
// Thread-safe: OpenMesh's reader modules are process-wide singletons with
// per-read state, so reads are serialised on one mutex. OpenMesh's omerr,
// omlog and omout streams are disabled for the process (radish reports errors
// as Status instead).
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_OPENMESH_READER_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_OPENMESH_READER_H_

#include <string_view>

#include "absl/status/statusor.h"
#include "services/extractor/descriptor/mesh/mesh.h"
#include "services/extractor/descriptor/mesh/reader.h"

namespace radish {

// `format` is kPly (OFF has radish's own reader, off_reader.h; anything
// else is an InternalError). Errors are InvalidArgumentError; the message
// does not name the file (the caller adds that).
//
// PLY: ASCII and binary, either byte order. Refused: list properties other
// than the face's vertex_indices/vertex_index in the elements up to the faces
// (OpenMesh skips a list as one value), integer coordinates in binary files
// (read as 0), list counts other than uint8, uint16, uchar and int. Elements
// after the face element are not read, so extra faces cannot be detected
// when such elements follow.
absl::StatusOr<Mesh> ReadMeshWithOpenMesh(std::string_view bytes,
                                          MeshFormat format,
                                          const MeshLimits& limits);

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_OPENMESH_READER_H_
