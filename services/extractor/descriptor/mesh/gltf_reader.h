// Reads glTF 2.0 (.gltf JSON and .glb binary) into radish's triangle soup,
// through tinygltf (Debian's libtinygltf-dev, header-only, compiled into
// gltf_reader.cc with no image decoding and no file access of its own).
//
// The scene is flattened: the default scene (else the first, else every root
// node, else every mesh untransformed), each node's matrix or T * R * S
// applied down the hierarchy, every mesh instance's triangle primitives
// (TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN; indexed or not) merged into one
// mesh, vertices in double. POINTS and LINES primitives are ignored with one
// spdlog warning per file; materials, normals, textures, skins, morph
// targets and animations play no part.
//
// Buffers: the GLB's BIN chunk, data: URIs (base64), and external files
// read through `resolve` (see ResourceResolver in reader.h) once the URI is
// checked to stay in the file's folder: a URI that is absolute, has a ".."
// segment, a scheme ("http:", "file:") or a NUL byte is refused. External
// bytes count against limits.max_bytes together with the file itself.
//
// Refused with a reason (InvalidArgumentError; the caller names the file):
// a GLB without the "glTF" magic, of a version other than 2, whose length
// or chunks overrun the data (truncated); JSON tinygltf cannot parse; a
// missing or unreadable buffer; POSITION that is not float VEC3 or sparse;
// indices that are not unsigned scalars; accessors or buffer views past their
// data; an index past its primitive's positions; a node cycle. Thread-safe.
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_GLTF_READER_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_GLTF_READER_H_

#include <string_view>

#include "absl/status/statusor.h"
#include "services/extractor/descriptor/mesh/mesh.h"
#include "services/extractor/descriptor/mesh/reader.h"

namespace radish {

enum class GltfContainer { kJson, kBinary };

absl::StatusOr<Mesh> ReadGltf(std::string_view bytes, GltfContainer container,
                              const MeshLimits& limits,
                              const ResourceResolver& resolve,
                              std::string_view subject = "mesh");

// The URI check above: OkStatus, or InvalidArgumentError saying why.
absl::Status CheckRelativeUri(std::string_view uri);

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_GLTF_READER_H_
