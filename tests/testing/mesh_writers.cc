#include "tests/testing/mesh_writers.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "tests/testing/append_bytes.h"

namespace radish::testing {
namespace {

Vec3 FaceNormal(const Mesh& m, const Triangle& t) {
  Vec3 n = Cross(m.vertices[t[1]] - m.vertices[t[0]],
                 m.vertices[t[2]] - m.vertices[t[0]]);
  double len = Norm(n);
  return len > 0 ? (1.0 / len) * n : Vec3{0, 0, 1};
}

// One value of the PLY type `type` (either of its names).
void AppendPlyValue(std::string& out, const std::string& type, double value,
                    const std::string& format) {
  const bool ascii = format == "ascii";
  const bool swap = format == "binary_big_endian";
  const auto binary = [&](auto v) {
    char buf[sizeof(v)];
    std::memcpy(buf, &v, sizeof(v));
    if (swap) std::reverse(buf, buf + sizeof(v));
    out.append(buf, sizeof(v));
  };
  const auto integer = [&](auto v) {
    if (ascii) {
      absl::StrAppend(&out, static_cast<int64_t>(v), " ");
    } else {
      binary(v);
    }
  };
  if (type == "char" || type == "int8") return integer(int8_t(value));
  if (type == "uchar" || type == "uint8") return integer(uint8_t(value));
  if (type == "short" || type == "int16") return integer(int16_t(value));
  if (type == "ushort" || type == "uint16") return integer(uint16_t(value));
  if (type == "int" || type == "int32") return integer(int32_t(value));
  if (type == "uint" || type == "uint32") return integer(uint32_t(value));
  if (type == "float" || type == "float32") {
    if (!ascii) return binary(float(value));
    absl::StrAppendFormat(&out, "%.9g ", float(value));
    return;
  }
  if (!ascii) return binary(value);
  absl::StrAppendFormat(&out, "%.17g ", value);
}

}  // namespace

std::string WritePly(const Mesh& m, const PlyLayout& layout) {
  const std::string& c = layout.coordinate_type;
  std::string out = absl::StrFormat(
      "ply\nformat %s 1.0\ncomment written by radish tests\nelement vertex "
      "%d\nproperty %s x\nproperty %s y\nproperty %s z\nelement face %d\n"
      "property list %s %s vertex_indices\nend_header\n",
      layout.format, m.vertices.size(), c, c, c, m.triangles.size(),
      layout.count_type, layout.index_type);
  const bool ascii = layout.format == "ascii";
  const bool integral = c.find("int") != std::string::npos ||
                        c.find("char") != std::string::npos ||
                        c.find("short") != std::string::npos;
  for (const Vec3& v : m.vertices) {
    for (int i = 0; i < 3; ++i) {
      AppendPlyValue(out, c, integral ? std::round(v[i]) : v[i], layout.format);
    }
    if (ascii) out.back() = '\n';
  }
  for (const Triangle& t : m.triangles) {
    AppendPlyValue(out, layout.count_type, 3, layout.format);
    for (uint32_t i : t)
      AppendPlyValue(out, layout.index_type, i, layout.format);
    if (ascii) out.back() = '\n';
  }
  return out;
}

std::string WriteObj(const Mesh& m) {
  std::string out = "# written by radish tests\n";
  for (const Vec3& v : m.vertices)
    absl::StrAppendFormat(&out, "v %.17g %.17g %.17g\n", v.x, v.y, v.z);
  for (const Triangle& t : m.triangles)
    absl::StrAppendFormat(&out, "f %d %d %d\n", t[0] + 1, t[1] + 1, t[2] + 1);
  return out;
}

std::string WriteDae(const Mesh& m) {
  std::string positions, indices;
  for (const Vec3& v : m.vertices)
    absl::StrAppendFormat(&positions, "%.9g %.9g %.9g ", v.x, v.y, v.z);
  for (const Triangle& t : m.triangles)
    absl::StrAppendFormat(&indices, "%d %d %d ", t[0], t[1], t[2]);
  return absl::StrFormat(
      R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
<asset><unit name="meter" meter="1"/><up_axis>Z_UP</up_axis></asset>
<library_geometries><geometry id="g"><mesh>
<source id="p"><float_array id="pa" count="%d">%s</float_array>
<technique_common><accessor source="#pa" count="%d" stride="3">
<param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
</accessor></technique_common></source>
<vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
<triangles count="%d"><input semantic="VERTEX" source="#v" offset="0"/><p>%s</p></triangles>
</mesh></geometry></library_geometries>
<library_visual_scenes><visual_scene id="s"><node id="n"><instance_geometry url="#g"/></node></visual_scene></library_visual_scenes>
<scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
)",
      3 * m.vertices.size(), positions, m.vertices.size(), m.triangles.size(),
      indices);
}

std::string WriteOff(const Mesh& m) {
  std::string out =
      absl::StrFormat("OFF\n%d %d 0\n", m.vertices.size(), m.triangles.size());
  for (const Vec3& v : m.vertices)
    absl::StrAppendFormat(&out, "%.17g %.17g %.17g\n", v.x, v.y, v.z);
  for (const Triangle& t : m.triangles)
    absl::StrAppendFormat(&out, "3 %d %d %d\n", t[0], t[1], t[2]);
  return out;
}

static std::string PlyHeader(const Mesh& m, const char* format,
                             const char* coord_type) {
  return absl::StrFormat(
      "ply\nformat %s 1.0\nelement vertex %d\nproperty %s x\nproperty %s y\n"
      "property %s z\nelement face %d\nproperty list uchar int vertex_indices\n"
      "end_header\n",
      format, m.vertices.size(), coord_type, coord_type, coord_type,
      m.triangles.size());
}

std::string WritePlyAscii(const Mesh& m) {
  std::string out = PlyHeader(m, "ascii", "double");
  for (const Vec3& v : m.vertices)
    absl::StrAppendFormat(&out, "%.17g %.17g %.17g\n", v.x, v.y, v.z);
  for (const Triangle& t : m.triangles)
    absl::StrAppendFormat(&out, "3 %d %d %d\n", t[0], t[1], t[2]);
  return out;
}

std::string WritePlyBinary(const Mesh& m) {
  std::string out = PlyHeader(m, "binary_little_endian", "float");
  for (const Vec3& v : m.vertices) {
    Append(out, static_cast<float>(v.x));
    Append(out, static_cast<float>(v.y));
    Append(out, static_cast<float>(v.z));
  }
  for (const Triangle& t : m.triangles) {
    Append(out, static_cast<uint8_t>(3));
    for (uint32_t i : t) Append(out, static_cast<int32_t>(i));
  }
  return out;
}

std::string WriteStlAscii(const Mesh& m) {
  std::string out = "solid radish\n";
  for (const Triangle& t : m.triangles) {
    Vec3 n = FaceNormal(m, t);
    absl::StrAppendFormat(
        &out, "  facet normal %.9g %.9g %.9g\n    outer loop\n", n.x, n.y, n.z);
    for (uint32_t i : t) {
      const Vec3& v = m.vertices[i];
      absl::StrAppendFormat(&out, "      vertex %.17g %.17g %.17g\n", v.x, v.y,
                            v.z);
    }
    out += "    endloop\n  endfacet\n";
  }
  out += "endsolid radish\n";
  return out;
}

std::string WriteStlBinary(const Mesh& m) {
  std::string out(80, ' ');
  std::memcpy(out.data(), "radish binary stl", 17);
  Append(out, static_cast<uint32_t>(m.triangles.size()));
  for (const Triangle& t : m.triangles) {
    Vec3 n = FaceNormal(m, t);
    Append(out, static_cast<float>(n.x));
    Append(out, static_cast<float>(n.y));
    Append(out, static_cast<float>(n.z));
    for (uint32_t i : t) {
      Append(out, static_cast<float>(m.vertices[i].x));
      Append(out, static_cast<float>(m.vertices[i].y));
      Append(out, static_cast<float>(m.vertices[i].z));
    }
    Append(out, static_cast<uint16_t>(0));
  }
  return out;
}

Mesh RoundToFloat(Mesh m) {
  // Through a volatile: GCC 12 at -O2 was seen dropping the round trip for
  // some coordinates of this loop.
  auto round = [](double d) {
    volatile float f = static_cast<float>(d);
    return static_cast<double>(f);
  };
  for (Vec3& v : m.vertices) v = {round(v.x), round(v.y), round(v.z)};
  return m;
}

// --- glTF 2.0 ---

namespace {

std::string Numbers(const std::vector<double>& v) {
  return absl::StrCat("[",
                      absl::StrJoin(v, ",",
                                    [](std::string* out, double x) {
                                      absl::StrAppendFormat(out, "%.17g", x);
                                    }),
                      "]");
}

// Byte offsets of each mesh's positions and indices in the buffer.
struct Layout {
  std::vector<size_t> positions, indices;
  size_t size = 0;
};

Layout LayoutOf(const GltfScene& scene) {
  Layout l;
  for (const GltfMesh& m : scene.meshes) {
    l.positions.push_back(l.size);
    l.size += 12 * m.mesh.vertices.size();
  }
  for (const GltfMesh& m : scene.meshes) {
    l.indices.push_back(l.size);
    if (m.indexed) l.size += 12 * m.mesh.triangles.size();
  }
  return l;
}

}  // namespace

std::string GltfBufferOf(const GltfScene& scene) {
  std::string out;
  for (const GltfMesh& m : scene.meshes) {
    for (const Vec3& v : m.mesh.vertices) {
      for (int i = 0; i < 3; ++i) Append(out, static_cast<float>(v[i]));
    }
  }
  for (const GltfMesh& m : scene.meshes) {
    if (!m.indexed) continue;
    for (const Triangle& t : m.mesh.triangles) {
      for (uint32_t i : t) Append(out, i);
    }
  }
  return out;
}

std::string GltfJson(const GltfScene& scene, const std::string& uri) {
  const Layout l = LayoutOf(scene);
  std::vector<std::string> views, accessors, meshes, nodes;
  for (size_t i = 0; i < scene.meshes.size(); ++i) {
    const GltfMesh& m = scene.meshes[i];
    Vec3 lo = m.mesh.vertices.empty() ? Vec3{} : m.mesh.vertices[0], hi = lo;
    for (const Vec3& v : m.mesh.vertices) {
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], v[k]);
        hi[k] = std::max(hi[k], v[k]);
      }
    }
    const size_t position = accessors.size();
    views.push_back(
        absl::StrCat("{\"buffer\":0,\"byteOffset\":", l.positions[i],
                     ",\"byteLength\":", 12 * m.mesh.vertices.size(), "}"));
    accessors.push_back(absl::StrCat(
        "{\"bufferView\":", views.size() - 1,
        ",\"componentType\":5126,\"count\":", m.mesh.vertices.size(),
        ",\"type\":\"VEC3\",\"min\":[", lo.x, ",", lo.y, ",", lo.z,
        "],\"max\":[", hi.x, ",", hi.y, ",", hi.z, "]}"));
    std::string primitive =
        absl::StrCat("{\"attributes\":{\"POSITION\":", position, "}");
    if (m.indexed) {
      views.push_back(
          absl::StrCat("{\"buffer\":0,\"byteOffset\":", l.indices[i],
                       ",\"byteLength\":", 12 * m.mesh.triangles.size(), "}"));
      accessors.push_back(absl::StrCat(
          "{\"bufferView\":", views.size() - 1,
          ",\"componentType\":5125,\"count\":", 3 * m.mesh.triangles.size(),
          ",\"type\":\"SCALAR\"}"));
      absl::StrAppend(&primitive, ",\"indices\":", accessors.size() - 1);
    }
    absl::StrAppend(&primitive, ",\"mode\":", m.mode, "}");
    meshes.push_back(absl::StrCat("{\"primitives\":[", primitive, "]}"));
  }
  for (const GltfNode& n : scene.nodes) {
    std::vector<std::string> members;
    if (n.mesh >= 0) members.push_back(absl::StrCat("\"mesh\":", n.mesh));
    if (!n.children.empty()) {
      members.push_back(
          absl::StrCat("\"children\":[", absl::StrJoin(n.children, ","), "]"));
    }
    if (!n.translation.empty()) {
      members.push_back("\"translation\":" + Numbers(n.translation));
    }
    if (!n.rotation.empty()) {
      members.push_back("\"rotation\":" + Numbers(n.rotation));
    }
    if (!n.scale.empty()) members.push_back("\"scale\":" + Numbers(n.scale));
    if (!n.matrix.empty()) members.push_back("\"matrix\":" + Numbers(n.matrix));
    nodes.push_back(absl::StrCat("{", absl::StrJoin(members, ","), "}"));
  }
  const std::string buffer =
      uri.empty()
          ? absl::StrCat("{\"byteLength\":", l.size, "}")
          : absl::StrCat("{\"byteLength\":", l.size, ",\"uri\":\"", uri, "\"}");
  return absl::StrCat(
      "{\"asset\":{\"version\":\"2.0\",\"generator\":\"radish tests\"},"
      "\"scene\":0,\"scenes\":[{\"nodes\":[",
      absl::StrJoin(scene.roots, ","), "]}],\"nodes\":[",
      absl::StrJoin(nodes, ","), "],\"meshes\":[", absl::StrJoin(meshes, ","),
      "],\"accessors\":[", absl::StrJoin(accessors, ","), "],\"bufferViews\":[",
      absl::StrJoin(views, ","), "],\"buffers\":[", buffer, "]}");
}

std::string WriteGlb(const GltfScene& scene) {
  return GlbOf(GltfJson(scene, ""), GltfBufferOf(scene));
}

std::string GlbOf(std::string json, std::string bin) {
  while (json.size() % 4 != 0) json.push_back(' ');
  while (bin.size() % 4 != 0) bin.push_back('\0');
  std::string out = "glTF";
  Append(out, uint32_t{2});
  Append(out, static_cast<uint32_t>(12 + 8 + json.size() + 8 + bin.size()));
  Append(out, static_cast<uint32_t>(json.size()));
  out += "JSON";
  out += json;
  Append(out, static_cast<uint32_t>(bin.size()));
  out.append("BIN\0", 4);
  out += bin;
  return out;
}

std::string WriteGltfDataUri(const GltfScene& scene) {
  return GltfJson(scene, "data:application/octet-stream;base64," +
                             absl::Base64Escape(GltfBufferOf(scene)));
}

std::string WriteGltfExternal(const GltfScene& scene,
                              const std::string& bin_uri, std::string* bin) {
  *bin = GltfBufferOf(scene);
  return GltfJson(scene, bin_uri);
}

GltfScene OneMeshScene(const Mesh& mesh) {
  GltfScene scene;
  scene.meshes.push_back({mesh});
  scene.nodes.push_back({});
  scene.nodes[0].mesh = 0;
  scene.roots = {0};
  return scene;
}

}  // namespace radish::testing
