#include "services/extractor/descriptor/mesh/gltf_scene.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "services/extractor/descriptor/mesh/gltf_draco.h"

namespace radish {
namespace {

// Column-major 4x4, as glTF stores node matrices.
using Mat4 = std::array<double, 16>;

constexpr Mat4 kIdentity = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

Mat4 Multiply(const Mat4& a, const Mat4& b) {
  Mat4 c{};
  for (int col = 0; col < 4; ++col) {
    for (int row = 0; row < 4; ++row) {
      double sum = 0;
      for (int k = 0; k < 4; ++k) sum += a[k * 4 + row] * b[col * 4 + k];
      c[col * 4 + row] = sum;
    }
  }
  return c;
}

// The node's local transform: its matrix, else T * R * S.
absl::StatusOr<Mat4> LocalTransform(const tinygltf::Node& node, int index) {
  if (!node.matrix.empty()) {
    if (node.matrix.size() != 16) {
      return absl::InvalidArgumentError(
          absl::StrCat("node ", index, " has a matrix of ", node.matrix.size(),
                       " numbers, not 16"));
    }
    Mat4 m;
    for (int i = 0; i < 16; ++i) m[i] = node.matrix[i];
    return m;
  }
  const auto sized = [&](const std::vector<double>& v, size_t n,
                         const char* what) {
    return v.empty() || v.size() == n
               ? absl::OkStatus()
               : absl::InvalidArgumentError(
                     absl::StrCat("node ", index, " has a ", what, " of ",
                                  v.size(), " numbers, not ", n));
  };
  if (absl::Status s = sized(node.translation, 3, "translation"); !s.ok()) {
    return s;
  }
  if (absl::Status s = sized(node.rotation, 4, "rotation"); !s.ok()) return s;
  if (absl::Status s = sized(node.scale, 3, "scale"); !s.ok()) return s;
  const double t[3] = {node.translation.empty() ? 0 : node.translation[0],
                       node.translation.empty() ? 0 : node.translation[1],
                       node.translation.empty() ? 0 : node.translation[2]};
  const double s[3] = {node.scale.empty() ? 1 : node.scale[0],
                       node.scale.empty() ? 1 : node.scale[1],
                       node.scale.empty() ? 1 : node.scale[2]};
  double x = 0, y = 0, z = 0, w = 1;  // unit quaternion (x, y, z, w)
  if (!node.rotation.empty()) {
    x = node.rotation[0], y = node.rotation[1], z = node.rotation[2],
    w = node.rotation[3];
  }
  // R's columns, each scaled by S; T in the last column.
  const double r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y + z * w),
                       2 * (x * z - y * w),     2 * (x * y - z * w),
                       1 - 2 * (x * x + z * z), 2 * (y * z + x * w),
                       2 * (x * z + y * w),     2 * (y * z - x * w),
                       1 - 2 * (x * x + y * y)};
  Mat4 m = kIdentity;
  for (int col = 0; col < 3; ++col) {
    for (int row = 0; row < 3; ++row) {
      m[col * 4 + row] = r[col * 3 + row] * s[col];
    }
  }
  m[12] = t[0], m[13] = t[1], m[14] = t[2];
  return m;
}

// Where an accessor's elements lie in its buffer, checked against the data.
struct Span {
  const unsigned char* data = nullptr;
  size_t count = 0;
  size_t stride = 0;
};

absl::StatusOr<Span> AccessorSpan(const tinygltf::Model& model, int index,
                                  size_t element_size, const char* role) {
  if (index < 0 || static_cast<size_t>(index) >= model.accessors.size()) {
    return absl::InvalidArgumentError(absl::StrCat(
        role, " accessor ", index, " does not exist (the file has ",
        model.accessors.size(), ")"));
  }
  const tinygltf::Accessor& a = model.accessors[index];
  if (a.sparse.isSparse) {
    return absl::InvalidArgumentError(absl::StrCat(
        role, " accessor ", index, " is sparse, which radish does not read"));
  }
  if (a.bufferView < 0 ||
      static_cast<size_t>(a.bufferView) >= model.bufferViews.size()) {
    return absl::InvalidArgumentError(absl::StrCat(
        role, " accessor ", index, " has no buffer view (", a.bufferView, ")"));
  }
  const tinygltf::BufferView& view = model.bufferViews[a.bufferView];
  if (view.buffer < 0 ||
      static_cast<size_t>(view.buffer) >= model.buffers.size()) {
    return absl::InvalidArgumentError(
        absl::StrCat("buffer view ", a.bufferView, " refers to buffer ",
                     view.buffer, ", which does not exist"));
  }
  const tinygltf::Buffer& buffer = model.buffers[view.buffer];
  if (view.byteOffset > buffer.data.size() ||
      view.byteLength > buffer.data.size() - view.byteOffset) {
    return absl::InvalidArgumentError(
        absl::StrCat("buffer view ", a.bufferView, " (bytes ", view.byteOffset,
                     " + ", view.byteLength, ") lies past the end of buffer ",
                     view.buffer, " (", buffer.data.size(), " bytes)"));
  }
  Span span;
  span.count = a.count;
  span.stride = view.byteStride ? view.byteStride : element_size;
  if (a.count > 0) {
    const uint64_t need = uint64_t{a.byteOffset} +
                          uint64_t{span.stride} * (a.count - 1) + element_size;
    if (a.count > view.byteLength || need > view.byteLength) {
      return absl::InvalidArgumentError(absl::StrCat(
          role, " accessor ", index, " (", a.count, " elements from byte ",
          a.byteOffset, ") lies past the end of its buffer view (",
          view.byteLength, " bytes)"));
    }
  }
  span.data = buffer.data.data() + view.byteOffset + a.byteOffset;
  return span;
}

class Flattener {
 public:
  Flattener(const tinygltf::Model& model, const MeshLimits& limits)
      : model_(model), limits_(limits) {}

  absl::Status Node(int index, const Mat4& parent, size_t depth) {
    if (index < 0 || static_cast<size_t>(index) >= model_.nodes.size()) {
      return absl::InvalidArgumentError(
          absl::StrCat("node ", index, " does not exist (the file has ",
                       model_.nodes.size(), ")"));
    }
    // glTF nodes form disjoint trees: a node reached twice is a cycle or a
    // shared child, which could multiply the work without bound.
    if (visited_.empty()) visited_.assign(model_.nodes.size(), false);
    if (visited_[index]) {
      return absl::InvalidArgumentError(
          absl::StrCat("node ", index, " is reached twice",
                       depth > 0 ? " (a cycle, or a "
                                   "child of two parents)"
                                 : " (listed twice as a root)",
                       "; glTF nodes form trees"));
    }
    visited_[index] = true;
    const tinygltf::Node& node = model_.nodes[index];
    absl::StatusOr<Mat4> local = LocalTransform(node, index);
    if (!local.ok()) return local.status();
    const Mat4 world = Multiply(parent, *local);
    if (node.mesh >= 0) {
      if (absl::Status s = MeshInstance(node.mesh, world); !s.ok()) return s;
    }
    for (const int child : node.children) {
      if (absl::Status s = Node(child, world, depth + 1); !s.ok()) return s;
    }
    return absl::OkStatus();
  }

  absl::Status MeshInstance(int index, const Mat4& m) {
    if (static_cast<size_t>(index) >= model_.meshes.size()) {
      return absl::InvalidArgumentError(
          absl::StrCat("mesh ", index, " does not exist (the file has ",
                       model_.meshes.size(), ")"));
    }
    const tinygltf::Mesh& mesh = model_.meshes[index];
    for (size_t p = 0; p < mesh.primitives.size(); ++p) {
      if (absl::Status s = Primitive(mesh.primitives[p], index, p, m);
          !s.ok()) {
        return s;
      }
    }
    return absl::OkStatus();
  }

  FlatScene Take() { return std::move(out_); }

 private:
  absl::Status Primitive(const tinygltf::Primitive& prim, int mesh, size_t p,
                         const Mat4& m) {
    const std::string where = absl::StrCat("mesh ", mesh, " primitive ", p);
    if (prim.mode >= TINYGLTF_MODE_POINTS &&
        prim.mode <= TINYGLTF_MODE_LINE_STRIP) {
      ++out_.ignored_primitives;
      return absl::OkStatus();
    }
    if (prim.mode < TINYGLTF_MODE_TRIANGLES ||
        prim.mode > TINYGLTF_MODE_TRIANGLE_FAN) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, " has mode ", prim.mode, ", which is not 0-6"));
    }
    // Positions and corners: from the Draco buffer (gltf_draco.h), or from
    // the accessors.
    std::optional<DracoPrimitive> draco;
    std::optional<Span> pos;
    if (HasDracoCompression(prim)) {
      absl::StatusOr<DracoPrimitive> d =
          DecodeDracoPrimitive(model_, prim, where, limits_);
      if (!d.ok()) return d.status();
      draco = *std::move(d);
    } else {
      absl::StatusOr<Span> span = Positions(prim, where);
      if (!span.ok()) return span.status();
      pos = *span;
    }
    const size_t count = draco ? draco->positions.size() : pos->count;
    const size_t base = out_.mesh.vertices.size();
    if (base + count > 3 * uint64_t{limits_.max_faces} + 3 ||
        base + count > std::numeric_limits<uint32_t>::max()) {
      return absl::InvalidArgumentError(
          absl::StrCat("the scene has over ", base + count - 1,
                       " vertices, more than 3 per triangle of the limit of ",
                       limits_.max_faces));
    }
    for (size_t i = 0; i < count; ++i) {
      float v[3];
      if (draco) {
        std::memcpy(v, draco->positions[i].data(), sizeof v);
      } else {
        std::memcpy(v, pos->data + i * pos->stride, sizeof v);
      }
      Vec3 q;
      for (int r = 0; r < 3; ++r) {
        q[r] = m[r] * v[0] + m[4 + r] * v[1] + m[8 + r] * v[2] + m[12 + r];
      }
      out_.mesh.vertices.push_back(q);
    }
    // Corner indices: the index accessor's, or 0, 1, 2, ...
    std::vector<uint32_t> corners;
    if (draco) {
      corners = std::move(draco->corners);
    } else if (prim.indices >= 0) {
      absl::Status s = Indices(prim.indices, where, &corners);
      if (!s.ok()) return s;
    } else {
      corners.resize(count);
      for (size_t i = 0; i < count; ++i) corners[i] = i;
    }
    for (const uint32_t c : corners) {
      if (c >= count) {
        return absl::InvalidArgumentError(
            absl::StrCat(where, " refers to vertex ", c, " of ", count));
      }
    }
    const auto add = [&](uint32_t a, uint32_t b, uint32_t c) {
      out_.mesh.triangles.push_back({static_cast<uint32_t>(base + a),
                                     static_cast<uint32_t>(base + b),
                                     static_cast<uint32_t>(base + c)});
      ++out_.mesh.source_faces;
    };
    const size_t n = corners.size();
    const uint64_t triangles = prim.mode == TINYGLTF_MODE_TRIANGLES ? n / 3
                               : n >= 3                             ? n - 2
                                                                    : 0;
    if (out_.mesh.triangles.size() + triangles > limits_.max_faces) {
      return absl::InvalidArgumentError(absl::StrCat(
          out_.mesh.triangles.size() + triangles,
          " triangles or more, over the limit of ", limits_.max_faces));
    }
    if (prim.mode == TINYGLTF_MODE_TRIANGLES) {
      if (n % 3 != 0) {
        return absl::InvalidArgumentError(absl::StrCat(
            where, " has ", n, " corners, not a multiple of 3 (TRIANGLES)"));
      }
      for (size_t i = 0; i < n; i += 3) {
        add(corners[i], corners[i + 1], corners[i + 2]);
      }
    } else if (prim.mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
      // The glTF 2.0 specification's order: {v_i, v_(i+1+i%2), v_(i+2-i%2)}.
      for (size_t i = 0; i + 2 < n; ++i) {
        add(corners[i], corners[i + 1 + i % 2], corners[i + 2 - i % 2]);
      }
    } else {
      for (size_t i = 1; i + 1 < n; ++i) {
        add(corners[0], corners[i], corners[i + 1]);
      }
    }
    return absl::OkStatus();
  }

  // The POSITION accessor of a primitive without Draco compression.
  absl::StatusOr<Span> Positions(const tinygltf::Primitive& prim,
                                 const std::string& where) {
    const auto position = prim.attributes.find("POSITION");
    if (position == prim.attributes.end()) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, " has no POSITION attribute"));
    }
    const tinygltf::Accessor* pa =
        position->second >= 0 &&
                static_cast<size_t>(position->second) < model_.accessors.size()
            ? &model_.accessors[position->second]
            : nullptr;
    if (pa && (pa->componentType != TINYGLTF_COMPONENT_TYPE_FLOAT ||
               pa->type != TINYGLTF_TYPE_VEC3)) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, ": POSITION is not float VEC3 (component type ",
                       pa->componentType, ", type ", pa->type, ")"));
    }
    absl::StatusOr<Span> span =
        AccessorSpan(model_, position->second, 12, "POSITION");
    if (!span.ok()) return span.status();
    return *span;
  }

  absl::Status Indices(int index, const std::string& where,
                       std::vector<uint32_t>* out) {
    if (static_cast<size_t>(index) >= model_.accessors.size()) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, ": indices accessor ", index, " does not exist"));
    }
    const tinygltf::Accessor& a = model_.accessors[index];
    size_t size = 0;
    switch (a.componentType) {
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        size = 1;
        break;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
        size = 2;
        break;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
        size = 4;
        break;
      default:
        break;
    }
    if (size == 0 || a.type != TINYGLTF_TYPE_SCALAR) {
      return absl::InvalidArgumentError(
          absl::StrCat(where,
                       ": indices are not unsigned byte, short or int scalars "
                       "(component type ",
                       a.componentType, ", type ", a.type, ")"));
    }
    absl::StatusOr<Span> span = AccessorSpan(model_, index, size, "indices");
    if (!span.ok()) return span.status();
    out->resize(span->count);
    for (size_t i = 0; i < span->count; ++i) {
      const unsigned char* p = span->data + i * span->stride;
      uint32_t v = 0;
      for (size_t b = 0; b < size; ++b) v |= uint32_t{p[b]} << (8 * b);
      (*out)[i] = v;
    }
    return absl::OkStatus();
  }

  const tinygltf::Model& model_;
  MeshLimits limits_;
  FlatScene out_;
  std::vector<bool> visited_;  // nodes, once the walk starts
};

}  // namespace

absl::StatusOr<FlatScene> FlattenGltfScene(const tinygltf::Model& model,
                                           const MeshLimits& limits) {
  Flattener flattener(model, limits);
  std::vector<int> roots;
  if (!model.scenes.empty()) {
    const int scene = model.defaultScene >= 0 ? model.defaultScene : 0;
    if (static_cast<size_t>(scene) >= model.scenes.size()) {
      return absl::InvalidArgumentError(absl::StrCat(
          "the default scene ", scene, " does not exist (the file has ",
          model.scenes.size(), ")"));
    }
    roots = model.scenes[scene].nodes;
  } else if (!model.nodes.empty()) {
    // No scene: every node that is no other node's child.
    std::vector<bool> child(model.nodes.size(), false);
    for (const tinygltf::Node& n : model.nodes) {
      for (const int c : n.children) {
        if (c >= 0 && static_cast<size_t>(c) < child.size()) child[c] = true;
      }
    }
    for (size_t i = 0; i < child.size(); ++i) {
      if (!child[i]) roots.push_back(static_cast<int>(i));
    }
  } else {
    for (size_t i = 0; i < model.meshes.size(); ++i) {
      absl::Status s = flattener.MeshInstance(static_cast<int>(i), kIdentity);
      if (!s.ok()) return s;
    }
  }
  for (const int root : roots) {
    if (absl::Status s = flattener.Node(root, kIdentity, 0); !s.ok()) return s;
  }
  return flattener.Take();
}

}  // namespace radish
