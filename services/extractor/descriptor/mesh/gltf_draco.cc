#include "services/extractor/descriptor/mesh/gltf_draco.h"

#include <memory>
#include <string>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "draco/compression/decode.h"
#include "draco/core/decoder_buffer.h"
#include "nlohmann/json.hpp"

namespace radish {

std::optional<std::string> WithoutDracoIndexAccessors(
    std::string_view json_text) {
  if (json_text.find(kDracoExtension) == std::string_view::npos) {
    return std::nullopt;
  }
  nlohmann::json json = nlohmann::json::parse(json_text, nullptr, false);
  if (json.is_discarded() || !json.is_object()) return std::nullopt;
  const auto meshes = json.find("meshes");
  if (meshes == json.end() || !meshes->is_array()) return std::nullopt;
  bool changed = false;
  for (nlohmann::json& mesh : *meshes) {
    if (!mesh.is_object() || !mesh.contains("primitives") ||
        !mesh["primitives"].is_array()) {
      continue;
    }
    for (nlohmann::json& prim : mesh["primitives"]) {
      if (prim.is_object() && prim.contains("extensions") &&
          prim["extensions"].is_object() &&
          prim["extensions"].contains(kDracoExtension)) {
        changed |= prim.erase("indices") > 0;
      }
    }
  }
  if (!changed) return std::nullopt;
  return json.dump();
}

bool HasDracoCompression(const tinygltf::Primitive& prim) {
  return prim.extensions.find(kDracoExtension) != prim.extensions.end();
}

absl::StatusOr<DracoPrimitive> DecodeDracoPrimitive(
    const tinygltf::Model& model, const tinygltf::Primitive& prim,
    const std::string& where, const MeshLimits& limits) {
  const auto bad = [&](const std::string& what) {
    return absl::InvalidArgumentError(
        absl::StrCat(where, " (", kDracoExtension, "): ", what));
  };
  const tinygltf::Value& ext = prim.extensions.at(kDracoExtension);
  if (!ext.IsObject() || !ext.Has("bufferView") ||
      !ext.Get("bufferView").IsInt() || !ext.Has("attributes") ||
      !ext.Get("attributes").IsObject()) {
    return bad("needs an integer bufferView and an attributes object");
  }
  const tinygltf::Value& position = ext.Get("attributes").Get("POSITION");
  if (!position.IsInt()) return bad("attributes has no integer POSITION");
  const int view_index = ext.Get("bufferView").GetNumberAsInt();
  if (view_index < 0 ||
      static_cast<size_t>(view_index) >= model.bufferViews.size()) {
    return bad(absl::StrCat("bufferView ", view_index, " is not one of the ",
                            model.bufferViews.size()));
  }
  const tinygltf::BufferView& view = model.bufferViews[view_index];
  if (view.buffer < 0 ||
      static_cast<size_t>(view.buffer) >= model.buffers.size()) {
    return bad(absl::StrCat("bufferView ", view_index, " names buffer ",
                            view.buffer, " of ", model.buffers.size()));
  }
  const std::vector<unsigned char>& buffer = model.buffers[view.buffer].data;
  if (view.byteOffset > buffer.size() ||
      view.byteLength > buffer.size() - view.byteOffset) {
    return bad(absl::StrCat("bufferView ", view_index, " (", view.byteOffset,
                            " + ", view.byteLength, " bytes) runs past its ",
                            buffer.size(), "-byte buffer"));
  }
  if (prim.mode != TINYGLTF_MODE_TRIANGLES) {
    return bad(absl::StrCat("mode ", prim.mode,
                            ": Draco primitives are triangles (mode 4)"));
  }

  draco::DecoderBuffer in;
  in.Init(reinterpret_cast<const char*>(buffer.data() + view.byteOffset),
          view.byteLength);
  // The header says what the buffer holds; a point cloud is no mesh.
  draco::StatusOr<draco::EncodedGeometryType> type =
      draco::Decoder::GetEncodedGeometryType(&in);
  if (!type.ok()) return bad(type.status().error_msg_string());
  if (type.value() != draco::TRIANGULAR_MESH) {
    return bad("the buffer holds no triangle mesh");
  }
  draco::Decoder decoder;
  draco::StatusOr<std::unique_ptr<draco::Mesh>> decoded =
      decoder.DecodeMeshFromBuffer(&in);
  if (!decoded.ok()) return bad(decoded.status().error_msg_string());
  const std::unique_ptr<draco::Mesh> mesh = std::move(decoded).value();
  if (mesh->num_faces() > limits.max_faces) {
    return bad(absl::StrCat(mesh->num_faces(), " triangles, over the limit of ",
                            limits.max_faces));
  }
  const draco::PointAttribute* att =
      mesh->GetAttributeByUniqueId(position.GetNumberAsInt());
  if (att == nullptr || att->num_components() != 3) {
    return bad(absl::StrCat("POSITION is Draco attribute ",
                            position.GetNumberAsInt(),
                            ", which the buffer has not with 3 components"));
  }
  DracoPrimitive out;
  out.positions.resize(mesh->num_points());
  for (draco::PointIndex i(0); i < mesh->num_points(); ++i) {
    if (!att->ConvertValue<float, 3>(att->mapped_index(i),
                                     out.positions[i.value()].data())) {
      return bad(absl::StrCat("point ", i.value(), " has no position"));
    }
  }
  out.corners.reserve(3 * size_t{mesh->num_faces()});
  for (draco::FaceIndex f(0); f < mesh->num_faces(); ++f) {
    for (const draco::PointIndex& p : mesh->face(f)) {
      if (p.value() >= mesh->num_points()) {
        return bad(absl::StrCat("triangle ", f.value(), " names point ",
                                p.value(), " of ", mesh->num_points()));
      }
      out.corners.push_back(p.value());
    }
  }
  return out;
}

}  // namespace radish
