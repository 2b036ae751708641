// Flattens a parsed glTF model (tinygltf) into one triangle soup: the part
// of gltf_reader that walks the node graph and reads accessors. Internal to
// radish_mesh; see gltf_reader.h for what is kept and refused.
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_GLTF_SCENE_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_GLTF_SCENE_H_

#include <cstdint>

#include "absl/status/statusor.h"
#include "services/extractor/descriptor/mesh/mesh.h"
#include "services/extractor/descriptor/mesh/reader.h"
#include "services/extractor/descriptor/mesh/tinygltf_config.h"

namespace radish {

struct FlatScene {
  Mesh mesh;
  uint64_t ignored_primitives = 0;  // POINTS, LINES, LINE_LOOP, LINE_STRIP
};

absl::StatusOr<FlatScene> FlattenGltfScene(const tinygltf::Model& model,
                                           const MeshLimits& limits);

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_GLTF_SCENE_H_
