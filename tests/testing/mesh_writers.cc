#include "tests/testing/mesh_writers.h"

#include <cstdint>
#include <cstring>

#include "absl/strings/str_format.h"

namespace radish::testing {
namespace {

template <typename T>
void Append(std::string& out, T value) {
  char buf[sizeof(T)];
  std::memcpy(buf, &value, sizeof(T));
  out.append(buf, sizeof(T));
}

Vec3 FaceNormal(const Mesh& m, const Triangle& t) {
  Vec3 n = Cross(m.vertices[t[1]] - m.vertices[t[0]],
                 m.vertices[t[2]] - m.vertices[t[0]]);
  double len = Norm(n);
  return len > 0 ? (1.0 / len) * n : Vec3{0, 0, 1};
}

}  // namespace

std::string WriteObj(const Mesh& m) {
  std::string out = "# written by radish tests\n";
  for (const Vec3& v : m.vertices)
    absl::StrAppendFormat(&out, "v %.17g %.17g %.17g\n", v.x, v.y, v.z);
  for (const Triangle& t : m.triangles)
    absl::StrAppendFormat(&out, "f %d %d %d\n", t[0] + 1, t[1] + 1, t[2] + 1);
  return out;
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

}  // namespace radish::testing
