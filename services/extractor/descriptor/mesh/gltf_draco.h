// glTF's KHR_draco_mesh_compression: a primitive whose geometry is one
// Draco-compressed buffer view (Debian's libdraco) instead of accessors.
// Decoded here with Draco's own decoder rather than tinygltf's optional
// path, so every count is checked against radish's limits before the
// triangles are used.
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_GLTF_DRACO_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_GLTF_DRACO_H_

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "services/extractor/descriptor/mesh/mesh.h"
#include "services/extractor/descriptor/mesh/reader.h"
#include "services/extractor/descriptor/mesh/tinygltf_config.h"

namespace radish {

inline constexpr char kDracoExtension[] = "KHR_draco_mesh_compression";

// A decoded primitive: float positions (before the node's transform) and
// three corners a triangle, indices into `positions`.
struct DracoPrimitive {
  std::vector<std::array<float, 3>> positions;
  std::vector<uint32_t> corners;
};

// tinygltf (built without its own Draco decoding) refuses a primitive whose
// `indices` accessor has no buffer view, which is how Draco primitives come.
// Their indices are Draco's, so the JSON's are dropped before tinygltf
// parses: the glTF JSON `json_text` rewritten, or nullopt when it has no
// Draco primitive (or does not parse: tinygltf says why).
std::optional<std::string> WithoutDracoIndexAccessors(
    std::string_view json_text);

// Whether `prim` carries the extension.
bool HasDracoCompression(const tinygltf::Primitive& prim);

// Decodes `prim`'s compressed buffer view; `where` names the primitive in
// messages ("mesh 0 primitive 1"). InvalidArgument for a broken extension
// object, a buffer view out of range, data Draco cannot decode, a POSITION
// attribute that is missing or not 3 components, or more triangles than
// `limits` allow.
absl::StatusOr<DracoPrimitive> DecodeDracoPrimitive(
    const tinygltf::Model& model, const tinygltf::Primitive& prim,
    const std::string& where, const MeshLimits& limits);

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_GLTF_DRACO_H_
