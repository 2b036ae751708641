#include "tests/testing/draco_glb_writer.h"

#include <cstdint>
#include <memory>
#include <string>
#include <utility>

#include "absl/strings/str_cat.h"
#include "draco/compression/encode.h"
#include "draco/core/encoder_buffer.h"
#include "draco/mesh/triangle_soup_mesh_builder.h"
#include "tests/testing/mesh_writers.h"

namespace radish::testing {

std::string WriteDracoGlb(const Mesh& mesh, const DracoGlbOptions& options) {
  draco::TriangleSoupMeshBuilder builder;
  builder.Start(static_cast<int>(mesh.triangles.size()));
  const int position = builder.AddAttribute(draco::GeometryAttribute::POSITION,
                                            3, draco::DT_FLOAT32);
  for (size_t f = 0; f < mesh.triangles.size(); ++f) {
    float corner[3][3];
    for (int c = 0; c < 3; ++c) {
      for (int k = 0; k < 3; ++k) {
        corner[c][k] =
            static_cast<float>(mesh.vertices[mesh.triangles[f][c]][k]);
      }
    }
    builder.SetAttributeValuesForFace(position, draco::FaceIndex(f), corner[0],
                                      corner[1], corner[2]);
  }
  std::unique_ptr<draco::Mesh> draco_mesh = builder.Finalize();
  draco::Encoder encoder;
  if (options.position_bits > 0) {
    encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION,
                                     options.position_bits);
  } else {
    encoder.SetEncodingMethod(draco::MESH_SEQUENTIAL_ENCODING);
  }
  draco::EncoderBuffer encoded;
  if (draco_mesh == nullptr ||
      !encoder.EncodeMeshToBuffer(*draco_mesh, &encoded).ok()) {
    return "";
  }
  std::string bin(encoded.data(), encoded.size());
  const int attribute_id = draco_mesh->attribute(position)->unique_id() +
                           options.position_attribute_offset;
  const auto& t = options.translation;
  std::string json = absl::StrCat(
      R"({"asset":{"version":"2.0"},)",
      R"("extensionsUsed":["KHR_draco_mesh_compression"],)",
      R"("extensionsRequired":["KHR_draco_mesh_compression"],)",
      R"("scene":0,"scenes":[{"nodes":[0]}],)",
      R"("nodes":[{"mesh":0,"translation":[)", t[0], ",", t[1], ",", t[2],
      R"(]}],"meshes":[{"primitives":[{"mode":4,"attributes":{"POSITION":0},)",
      R"("indices":1,"extensions":{"KHR_draco_mesh_compression":)",
      R"({"bufferView":0,"attributes":{"POSITION":)", attribute_id, "}}}}]}],",
      R"("accessors":[{"componentType":5126,"type":"VEC3","count":)",
      draco_mesh->num_points(),
      R"(},{"componentType":5125,"type":"SCALAR","count":)",
      3 * draco_mesh->num_faces(), "}],",
      R"("bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":)", bin.size(),
      R"(}],"buffers":[{"byteLength":)", bin.size(), "}]}");
  return GlbOf(std::move(json), std::move(bin));
}

}  // namespace radish::testing
