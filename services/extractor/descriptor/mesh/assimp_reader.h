// Reads the formats radish has no reader of its own for (COLLADA .dae, 3MF,
// FBX, 3DS, DirectX .x, DXF) through assimp (Debian's libassimp-dev), from
// memory: assimp opens no file of its own, so a scene that names other
// files (textures, external references) is read without them.
//
// The scene is flattened as glTF's is (gltf_reader.h): every node's
// transform applied down the hierarchy, every mesh instance's polygons
// triangulated (assimp's Triangulate step) and merged, vertices in double.
// Point and line primitives are ignored with one spdlog warning per file;
// materials, normals, textures, bones and animations play no part. No other
// post-processing: vertices are not joined or reordered, so the surface is
// the file's.
//
// Refused with a reason (InvalidArgumentError; the caller names the file):
// what assimp cannot import (its message), a scene with no triangles, a
// scene over limits.max_faces triangles, a DXF that does not end with its
// EOF group (assimp would read a cut one as fewer faces), and a 3MF package
// that fails CheckThreeMfPackage and a COLLADA document that fails
// CheckColladaArrays (assimp_zip_check.h, assimp_collada_check.h: what would
// abort or crash the process inside assimp). Thread-safe: one
// importer a call.
//
// assimp converts to its frame (right-handed, Y up), and radish keeps that:
// COLLADA with up_axis Z_UP, 3DS and DXF (Z up) are turned by
// (x, y, z) -> (x, z, -y); DirectX .x (left-handed) has z negated and every
// face's winding reversed; FBX and 3MF keep the file's coordinates.
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_ASSIMP_READER_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_ASSIMP_READER_H_

#include <string_view>

#include "absl/status/statusor.h"
#include "services/extractor/descriptor/mesh/mesh.h"
#include "services/extractor/descriptor/mesh/reader.h"

namespace radish {

// `extension` ("dae", "3mf", ...) tells assimp the format.
absl::StatusOr<Mesh> ReadWithAssimp(std::string_view bytes,
                                    std::string_view extension,
                                    const MeshLimits& limits,
                                    std::string_view subject);

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_ASSIMP_READER_H_
