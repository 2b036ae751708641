// Inputs and checks the ReadMesh tests share (reader_test.cc and
// reader_errors_test.cc): files of every format written by hand, polygon
// soups, and EXPECT_INVALID.
#ifndef RADISH_TESTS_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_READER_TEST_INPUTS_H_
#define RADISH_TESTS_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_READER_TEST_INPUTS_H_

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "gtest/gtest.h"
#include "services/extractor/descriptor/mesh/reader.h"
#include "tests/testing/append_bytes.h"
#include "tests/testing/mesh_factory.h"
#include "tests/testing/mesh_writers.h"

namespace radish::testing {

inline ReadOptions Hinted(std::string hint) {
  ReadOptions o;
  o.format_hint = std::move(hint);
  return o;
}

inline absl::Status StatusOf(const std::string& bytes,
                             const ReadOptions& options) {
  return ReadMesh(bytes, options).status();
}

// INVALID_ARGUMENT whose message contains `part`.
inline ::testing::AssertionResult IsInvalid(const absl::Status& s,
                                            const std::string& part) {
  if (s.code() != absl::StatusCode::kInvalidArgument) {
    return ::testing::AssertionFailure()
           << "expected INVALID_ARGUMENT, got " << s;
  }
  if (std::string(s.message()).find(part) == std::string::npos) {
    return ::testing::AssertionFailure()
           << "message \"" << s.message() << "\" lacks \"" << part << "\"";
  }
  return ::testing::AssertionSuccess();
}
#define EXPECT_INVALID(status, part) EXPECT_TRUE(IsInvalid((status), (part)))

struct Writer {
  const char* filename;  // the extension picks the reader
  std::function<std::string(const Mesh&)> write;
  bool float_precision;  // the format (or OpenMesh's reader) carries float32
};

inline std::vector<Writer> AllWriters() {
  return {{"a.obj", testing::WriteObj, false},
          {"a.off", testing::WriteOff, true},
          {"a.ply", testing::WritePlyAscii, true},
          {"b.ply", testing::WritePlyBinary, true},
          {"a.stl", testing::WriteStlAscii, false},
          {"b.stl", testing::WriteStlBinary, true}};
}

// Same triangle count and, corner by corner, the same positions: exactly, or
// within one float rounding when `float_precision`.
inline void ExpectSameTriangles(const Mesh& expected, const Mesh& actual,
                                bool float_precision, const std::string& what) {
  ASSERT_EQ(actual.triangles.size(), expected.triangles.size()) << what;
  for (size_t t = 0; t < expected.triangles.size(); ++t) {
    for (int c = 0; c < 3; ++c) {
      const Vec3& e = expected.vertices[expected.triangles[t][c]];
      const Vec3& a = actual.vertices[actual.triangles[t][c]];
      for (int i = 0; i < 3; ++i) {
        const double tolerance =
            float_precision ? 0x1p-23 * std::max(std::abs(e[i]), 0x1p-126)
                            : 0.0;
        ASSERT_LE(std::abs(a[i] - e[i]), tolerance)
            << what << ": triangle " << t << " corner " << c << " axis " << i;
      }
    }
  }
}

// Every coordinate rounded to float32. Not testing::RoundToFloat: GCC 12.2 at
// -O2 and above (SLP vectorisation) folds its (double)(float) round trip for
// two of the three members, leaving x and y unrounded; the volatile stops it.
inline Mesh RoundedToFloat(Mesh mesh) {
  for (Vec3& v : mesh.vertices) {
    for (int i = 0; i < 3; ++i) {
      volatile float f = static_cast<float>(v[i]);
      v[i] = f;
    }
  }
  return mesh;
}

inline std::vector<std::pair<std::string, Mesh>> Shapes() {
  return {{"icosphere", testing::Icosphere(2, 1.5, {0.25, -1, 3})},
          {"box", testing::Box({1, 2, 3}, {-0.5, 0, 0.5})},
          {"torus", testing::Torus(2, 0.5, 16, 8)},
          {"blob", testing::AsymmetricBlob(2)}};
}

// A polygon soup: one triangle, one quad, one pentagon (6 triangles).
struct Polygons {
  std::vector<Vec3> vertices = {{0, 0, 0},   {1, 0, 0},   {1, 1, 0},
                                {0, 1, 0},   {2, 0, 0},   {3, 1, 0},
                                {2.5, 2, 1}, {1.5, 2, 1}, {1.2, 1, 0.5}};
  std::vector<std::vector<uint32_t>> faces = {
      {0, 1, 2}, {0, 1, 2, 3}, {4, 5, 6, 7, 8}};
};

inline std::string PolygonsObj(const Polygons& p) {
  std::string out;
  for (const Vec3& v : p.vertices)
    absl::StrAppendFormat(&out, "v %.17g %.17g %.17g\n", v.x, v.y, v.z);
  for (const auto& f : p.faces) {
    out += "f";
    for (uint32_t i : f) absl::StrAppend(&out, " ", i + 1, "/", i + 1, "/1");
    out += "\n";
  }
  return out;
}

inline std::string PolygonsOff(const Polygons& p) {
  std::string out =
      absl::StrFormat("OFF\n%d %d 0\n", p.vertices.size(), p.faces.size());
  for (const Vec3& v : p.vertices)
    absl::StrAppendFormat(&out, "%.17g %.17g %.17g\n", v.x, v.y, v.z);
  for (const auto& f : p.faces) {
    absl::StrAppend(&out, f.size());
    for (uint32_t i : f) absl::StrAppend(&out, " ", i);
    out += "\n";
  }
  return out;
}

inline std::string PlyHeader(const char* format, size_t vertices, size_t faces,
                             const char* extra_vertex_props = "") {
  return absl::StrCat(
      "ply\nformat ", format, " 1.0\ncomment test\nelement vertex ", vertices,
      "\nproperty float x\nproperty float y\nproperty float z\n",
      extra_vertex_props, "element face ", faces,
      "\nproperty list uchar int vertex_indices\nend_header\n");
}

inline std::string PolygonsPlyAscii(const Polygons& p) {
  std::string out = PlyHeader("ascii", p.vertices.size(), p.faces.size());
  for (const Vec3& v : p.vertices)
    absl::StrAppendFormat(&out, "%.9g %.9g %.9g\n", v.x, v.y, v.z);
  for (const auto& f : p.faces) {
    absl::StrAppend(&out, f.size());
    for (uint32_t i : f) absl::StrAppend(&out, " ", i);
    out += "\n";
  }
  return out;
}

inline std::string PolygonsPlyBinary(const Polygons& p) {
  std::string out =
      PlyHeader("binary_little_endian", p.vertices.size(), p.faces.size());
  for (const Vec3& v : p.vertices) {
    Append(out, static_cast<float>(v.x));
    Append(out, static_cast<float>(v.y));
    Append(out, static_cast<float>(v.z));
  }
  for (const auto& f : p.faces) {
    Append(out, static_cast<uint8_t>(f.size()));
    for (uint32_t i : f) Append(out, static_cast<int32_t>(i));
  }
  return out;
}

// ASCII STL allows only triangles, but some writers emit polygon loops.
inline std::string PolygonsStlAscii(const Polygons& p) {
  std::string out = "solid polygons\n";
  for (const auto& f : p.faces) {
    out += "facet normal 0 0 1\nouter loop\n";
    for (uint32_t i : f) {
      const Vec3& v = p.vertices[i];
      absl::StrAppendFormat(&out, "vertex %.17g %.17g %.17g\n", v.x, v.y, v.z);
    }
    out += "endloop\nendfacet\n";
  }
  return out + "endsolid polygons\n";
}

// A binary STL of `triangles` given as corner positions.
inline std::string StlBinary(
    const std::vector<std::array<Vec3, 3>>& triangles) {
  std::string out(80, ' ');
  Append(out, static_cast<uint32_t>(triangles.size()));
  for (const auto& t : triangles) {
    for (int i = 0; i < 3; ++i) Append(out, 0.0f);
    for (const Vec3& v : t) {
      Append(out, static_cast<float>(v.x));
      Append(out, static_cast<float>(v.y));
      Append(out, static_cast<float>(v.z));
    }
    Append(out, static_cast<uint16_t>(0));
  }
  return out;
}

inline std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "/radish_mesh_reader_" + name;
}

inline std::string WriteTempFile(const std::string& name,
                                 const std::string& bytes) {
  const std::string path = TempPath(name);
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

}  // namespace radish::testing

#endif  // RADISH_TESTS_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_READER_TEST_INPUTS_H_
