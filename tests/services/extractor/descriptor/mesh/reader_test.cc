#include "services/extractor/descriptor/mesh/reader.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/services/extractor/descriptor/mesh/mesh_test_util.h"
#include "tests/testing/mesh_factory.h"
#include "tests/testing/mesh_writers.h"

namespace radish {
namespace {

using ::testing::HasSubstr;
using testing::Named;

// --- Helpers -----------------------------------------------------------------

ReadOptions Hinted(std::string hint) {
  ReadOptions o;
  o.format_hint = std::move(hint);
  return o;
}

absl::Status StatusOf(const std::string& bytes, const ReadOptions& options) {
  return ReadMesh(bytes, options).status();
}

// INVALID_ARGUMENT whose message contains `part`.
::testing::AssertionResult IsInvalid(const absl::Status& s,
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

std::vector<Writer> AllWriters() {
  return {{"a.obj", testing::WriteObj, false},
          {"a.off", testing::WriteOff, true},
          {"a.ply", testing::WritePlyAscii, true},
          {"b.ply", testing::WritePlyBinary, true},
          {"a.stl", testing::WriteStlAscii, false},
          {"b.stl", testing::WriteStlBinary, true}};
}

// Same triangle count and, corner by corner, the same positions: exactly, or
// within one float rounding when `float_precision`.
void ExpectSameTriangles(const Mesh& expected, const Mesh& actual,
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
Mesh RoundedToFloat(Mesh mesh) {
  for (Vec3& v : mesh.vertices) {
    for (int i = 0; i < 3; ++i) {
      volatile float f = static_cast<float>(v[i]);
      v[i] = f;
    }
  }
  return mesh;
}

std::vector<std::pair<std::string, Mesh>> Shapes() {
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

std::string PolygonsObj(const Polygons& p) {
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

std::string PolygonsOff(const Polygons& p) {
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

std::string PlyHeader(const char* format, size_t vertices, size_t faces,
                      const char* extra_vertex_props = "") {
  return absl::StrCat(
      "ply\nformat ", format, " 1.0\ncomment test\nelement vertex ", vertices,
      "\nproperty float x\nproperty float y\nproperty float z\n",
      extra_vertex_props, "element face ", faces,
      "\nproperty list uchar int vertex_indices\nend_header\n");
}

std::string PolygonsPlyAscii(const Polygons& p) {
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

template <typename T>
void Append(std::string& out, T value) {
  char buf[sizeof(T)];
  std::memcpy(buf, &value, sizeof(T));
  out.append(buf, sizeof(T));
}

std::string PolygonsPlyBinary(const Polygons& p) {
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
std::string PolygonsStlAscii(const Polygons& p) {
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
std::string StlBinary(const std::vector<std::array<Vec3, 3>>& triangles) {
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

std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "/radish_mesh_reader_" + name;
}

std::string WriteTempFile(const std::string& name, const std::string& bytes) {
  const std::string path = TempPath(name);
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

// --- Every format reads the same triangles -----------------------------------

TEST(ReadMesh, EveryFormatGivesTheSameTrianglesAsObj) {
  for (const auto& [shape, original] : Shapes()) {
    // Rounded to float, every format can carry the coordinates exactly.
    const Mesh mesh = RoundedToFloat(original);
    absl::StatusOr<Mesh> obj =
        ReadMesh(testing::WriteObj(mesh), Named("ref.obj"));
    ASSERT_TRUE(obj.ok()) << shape << ": " << obj.status();
    ExpectSameTriangles(mesh, *obj, false, shape + " obj");
    for (const Writer& w : AllWriters()) {
      const std::string what = absl::StrCat(shape, " ", w.filename);
      absl::StatusOr<Mesh> m = ReadMesh(w.write(mesh), Named(w.filename));
      ASSERT_TRUE(m.ok()) << what << ": " << m.status();
      ExpectSameTriangles(*obj, *m, false, what);
      EXPECT_EQ(m->source_faces, mesh.triangles.size()) << what;
    }
  }
}

TEST(ReadMesh, DoublePrecisionSurvivesObjAndAsciiStlFloatElsewhere) {
  for (const auto& [shape, mesh] : Shapes()) {
    for (const Writer& w : AllWriters()) {
      const std::string what = absl::StrCat(shape, " ", w.filename);
      absl::StatusOr<Mesh> m = ReadMesh(w.write(mesh), Named(w.filename));
      ASSERT_TRUE(m.ok()) << what << ": " << m.status();
      ExpectSameTriangles(mesh, *m, w.float_precision, what);
    }
  }
}

TEST(ReadMesh, KeepsEveryVertexOfIndexedFormatsAndMergesStlCorners) {
  const Mesh mesh = RoundedToFloat(testing::Icosphere(2));
  for (const Writer& w : AllWriters()) {
    absl::StatusOr<Mesh> m = ReadMesh(w.write(mesh), Named(w.filename));
    ASSERT_TRUE(m.ok()) << w.filename << ": " << m.status();
    // STL repeats each corner; equal positions become one vertex again.
    EXPECT_EQ(m->vertices.size(), mesh.vertices.size()) << w.filename;
  }
}

TEST(ReadMesh, FanTriangulatesPolygons) {
  const Polygons p;
  const std::vector<std::pair<std::string, std::string>> files = {
      {"p.obj", PolygonsObj(p)},
      {"p.off", PolygonsOff(p)},
      {"p.ply", PolygonsPlyAscii(p)},
      {"b.ply", PolygonsPlyBinary(p)},
      {"p.stl", PolygonsStlAscii(p)}};
  for (const auto& [name, bytes] : files) {
    absl::StatusOr<Mesh> m = ReadMesh(bytes, Named(name));
    ASSERT_TRUE(m.ok()) << name << ": " << m.status();
    EXPECT_EQ(m->source_faces, 3u) << name;
    // k-gon -> k - 2 triangles: 1 + 2 + 3.
    ASSERT_EQ(m->triangles.size(), 6u) << name;
    // Fan around each face's first vertex, in the file's order.
    size_t t = 0;
    for (const auto& f : p.faces) {
      for (size_t i = 1; i + 1 < f.size(); ++i, ++t) {
        const uint32_t expected[3] = {f[0], f[i], f[i + 1]};
        for (int c = 0; c < 3; ++c) {
          const Vec3& e = p.vertices[expected[c]];
          const Vec3& a = m->vertices[m->triangles[t][c]];
          EXPECT_NEAR(a.x, e.x, 1e-6) << name << " triangle " << t;
          EXPECT_NEAR(a.y, e.y, 1e-6) << name << " triangle " << t;
          EXPECT_NEAR(a.z, e.z, 1e-6) << name << " triangle " << t;
        }
      }
    }
  }
}

TEST(ReadMesh, KeepsZeroAreaTrianglesAndRepeatedIndices) {
  // "f 3 3 3" occurs in shapes-dev; OpenMesh's OBJ reader would drop it.
  const std::string obj =
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 3 3 3\nf 1 1 2\n";
  absl::StatusOr<Mesh> m = ReadMesh(obj, Named("z.obj"));
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->triangles.size(), 3u);
  EXPECT_EQ(m->triangles[1], (Triangle{2, 2, 2}));

  const std::string off =
      "OFF\n3 3 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 2 2 2\n3 0 0 1\n";
  m = ReadMesh(off, Named("z.off"));
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->triangles.size(), 3u);

  std::string ply = PlyHeader("ascii", 3, 3) +
                    "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 2 2 2\n3 0 0 1\n";
  m = ReadMesh(ply, Named("z.ply"));
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->triangles.size(), 3u);

  // Degenerate facets: OpenMesh's STL reader would drop both.
  const Vec3 a{0, 0, 0}, b{1, 0, 0}, c{0, 1, 0};
  m = ReadMesh(StlBinary({{a, b, c}, {a, a, c}, {b, b, b}}), Named("z.stl"));
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->triangles.size(), 3u);
  EXPECT_EQ(m->vertices.size(), 3u);
  EXPECT_EQ(TriangleArea(*m, m->triangles[1]), 0.0);
}

TEST(ReadMesh, KeepsNonManifoldDuplicatedAndFlippedFaces) {
  // Three triangles on one edge, a duplicate and a flipped copy: a half-edge
  // mesh refuses several of these ("complex edge"); the face list keeps all.
  const std::string off =
      "OFF\n5 6 0\n0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0 0 1\n"
      "3 0 1 2\n3 0 1 3\n3 0 1 4\n3 0 1 2\n3 2 1 0\n3 1 0 4\n";
  absl::StatusOr<Mesh> m = ReadMesh(off, Named("nm.off"));
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->triangles.size(), 6u);
  const std::string ply =
      PlyHeader("ascii", 5, 6) +
      "0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0 0 1\n"
      "3 0 1 2\n3 0 1 3\n3 0 1 4\n3 0 1 2\n3 2 1 0\n3 1 0 4\n";
  m = ReadMesh(ply, Named("nm.ply"));
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->triangles.size(), 6u);
}

TEST(ReadMesh, ReadsOffHeaderVariants) {
  const std::string body = "0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n3 0 1 3\n";
  for (const std::string& header :
       {std::string("OFF\n4 2 0\n"), std::string("OFF 4 2 0\n"),
        std::string("OFF4 2 0\n"),
        std::string("# comment\nOFF\n# more\n4 2 0\n"),
        std::string("OFF\n4 2\n"), std::string("OFF\r\n4 2 0\r\n")}) {
    absl::StatusOr<Mesh> m = ReadMesh(header + body, Named("h.off"));
    ASSERT_TRUE(m.ok()) << header << ": " << m.status();
    EXPECT_EQ(m->triangles.size(), 2u) << header;
    EXPECT_EQ(m->vertices[3].z, 1.0) << header;
  }
  // Extra per-vertex values (colours, normals) are skipped.
  absl::StatusOr<Mesh> m = ReadMesh(
      "COFF\n3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n0 1 0 0 0 255 255\n3 "
      "0 1 2\n",
      Named("c.off"));
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->vertices[1].x, 1.0);
  m = ReadMesh("NOFF\n3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n",
               Named("n.off"));
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->vertices[2].y, 1.0);
  // Variants OpenMesh cannot read from memory are refused by name.
  EXPECT_INVALID(StatusOf("OFF BINARY\n", Named("b.off")), "binary OFF");
  EXPECT_INVALID(StatusOf("4OFF\n3 1 0\n0 0 0 1\n1 0 0 1\n0 1 0 1\n3 0 1 2\n",
                          Named("4.off")),
                 "only 3-D");
}

TEST(ReadMesh, ReadsPlyWithExtraPropertiesTypesAndByteOrders) {
  const std::string ascii =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\n"
      "property double y\nproperty double z\nproperty float nx\nproperty uchar "
      "red\n"
      "property float quality\nelement face 1\nproperty list uchar uint "
      "vertex_index\n"
      "property uchar flags\nelement edge 1\nproperty int vertex1\nproperty "
      "int vertex2\n"
      "end_header\n0 0 0 1 255 0.5\n1 0 0 1 255 0.5\n0 1 0 1 255 0.5\n3 0 1 2 "
      "7\n0 1\n";
  absl::StatusOr<Mesh> m = ReadMesh(ascii, Named("x.ply"));
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->triangles.size(), 1u);
  EXPECT_EQ(m->vertices[2].y, 1.0);

  // Big-endian doubles.
  std::string be =
      "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty double x\n"
      "property double y\nproperty double z\nelement face 1\n"
      "property list uchar int vertex_indices\nend_header\n";
  auto put_be = [&be](auto value) {
    char buf[sizeof(value)];
    std::memcpy(buf, &value, sizeof(value));
    for (size_t i = sizeof(value); i-- > 0;) be.push_back(buf[i]);
  };
  for (double v : {0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.5}) put_be(v);
  be.push_back(3);
  for (int32_t i : {0, 1, 2}) put_be(i);
  m = ReadMesh(be, Named("be.ply"));
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->vertices[1].x, 1.0);
  EXPECT_EQ(m->vertices[2].z, 0.5);
}

TEST(ReadMesh, RefusesPlyLayoutsOpenMeshWouldMisread) {
  const std::string vertices =
      "element vertex 3\nproperty float x\nproperty float y\nproperty float "
      "z\n";
  // A second face list (texture coordinates): OpenMesh skips it as a scalar.
  EXPECT_INVALID(
      StatusOf("ply\nformat ascii 1.0\n" + vertices +
                   "element face 1\nproperty list uchar int vertex_indices\n"
                   "property list uchar float texcoord\nend_header\n"
                   "0 0 0\n1 0 0\n0 1 0\n3 0 1 2 6 0 0 1 0 0 1\n",
               Named("t.ply")),
      "PLY list property \"texcoord\" of element \"face\" is not supported");
  // Integer coordinates in binary: OpenMesh reads them as 0.
  EXPECT_INVALID(
      StatusOf("ply\nformat binary_little_endian 1.0\nelement vertex 3\n"
               "property int x\nproperty int y\nproperty int z\nend_header\n",
               Named("i.ply")),
      "binary coordinate \"x\" of type \"int\" is not supported");
  EXPECT_INVALID(
      StatusOf("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
               "property float y\nend_header\n0 0\n1 0\n0 1\n",
               Named("2d.ply")),
      "no vertex element with x, y and z");
  EXPECT_INVALID(StatusOf("ply\nformat ascii 2.0\n" + vertices, Named("h.ply")),
                 "no end_header line");
  EXPECT_INVALID(StatusOf("ply\nformat utf8 1.0\n" + vertices + "end_header\n",
                          Named("f.ply")),
                 "format is not ascii");
}

TEST(ReadMesh, ReadsAsciiStlWithSeveralSolidsAndAnyCase) {
  const std::string stl =
      "solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
      "vertex 0 1 0\nendloop\nendfacet\nendsolid a\n"
      "SOLID B\nFACET NORMAL nan nan nan\nOUTER LOOP\nVERTEX 0 0 0\nVERTEX 1 0 "
      "0\n"
      "VERTEX 0 0 1\nENDLOOP\nENDFACET\nENDSOLID B\n";
  absl::StatusOr<Mesh> m = ReadMesh(stl, Named("s.stl"));
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->triangles.size(), 2u);
  EXPECT_EQ(m->vertices.size(), 4u);
}

TEST(ReadMesh, ObjIgnoresMaterialsAndNeverOpensTheirFiles) {
  // OpenMesh's OBJ reader would open /dev/zero and read it forever.
  const std::string obj =
      "mtllib /dev/zero\nusemtl red\no thing\ng part\ns 1\nvt 0 0\nvn 0 0 1\n"
      "v 0 0 0\nv 1 0 0 1\nv 0 1 0 0.5 0.5 0.5\nf 1/1/1 2//1 3/1\nl 1 2\np 3\n";
  absl::StatusOr<Mesh> m = ReadMesh(obj, Named("m.obj"));
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->triangles.size(), 1u);
}

TEST(ReadMesh, ObjResolvesNegativeAndForwardIndices) {
  const std::string obj =
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nf 1 2 4\nv 0 0 1\n";
  absl::StatusOr<Mesh> m = ReadMesh(obj, Named("n.obj"));
  ASSERT_TRUE(m.ok()) << m.status();
  ASSERT_EQ(m->triangles.size(), 2u);
  EXPECT_EQ(m->triangles[0], (Triangle{0, 1, 2}));
  EXPECT_EQ(m->triangles[1], (Triangle{0, 1, 3}));
}

// --- Bad input ---------------------------------------------------------------

TEST(ReadMesh, RejectsTruncatedOff) {
  const std::string off = testing::WriteOff(testing::Icosphere(1));
  for (size_t cut : {off.size() / 10, off.size() / 2, off.size() * 9 / 10}) {
    EXPECT_INVALID(StatusOf(off.substr(0, cut), Named("t.off")), "truncated");
  }
  // A whole index missing from the last face.
  EXPECT_INVALID(StatusOf(off.substr(0, off.find_last_of(' ')), Named("t.off")),
                 "file ends after 79");
  EXPECT_INVALID(StatusOf("OFF\n", Named("t.off")), "vertex count");
}

TEST(ReadMesh, RejectsTruncatedPly) {
  for (const auto& [name, ply] :
       {std::pair<std::string, std::string>{
            "a.ply", testing::WritePlyAscii(testing::Icosphere(1))},
        {"b.ply", testing::WritePlyBinary(testing::Icosphere(1))}}) {
    for (size_t cut : {size_t{40}, ply.size() / 10, ply.size() / 2,
                       ply.size() * 9 / 10, ply.size() - 3}) {
      const absl::Status s = StatusOf(ply.substr(0, cut), Named(name));
      EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument)
          << name << " " << cut;
      if (cut > 200) {
        EXPECT_THAT(std::string(s.message()), HasSubstr("truncated"))
            << name << " " << cut;
      }
    }
  }
}

TEST(ReadMesh, RejectsTruncatedStl) {
  const std::string ascii = testing::WriteStlAscii(testing::Icosphere(1));
  EXPECT_INVALID(StatusOf(ascii.substr(0, ascii.size() / 2), Named("a.stl")),
                 "ends inside facet");
  EXPECT_INVALID(
      StatusOf(ascii.substr(0, ascii.rfind("endsolid")), Named("a.stl")),
      "without \"endsolid\"");
  EXPECT_INVALID(StatusOf("solid x\n", Named("a.stl")), "without \"endsolid\"");
  const std::string binary = testing::WriteStlBinary(testing::Icosphere(1));
  EXPECT_INVALID(
      StatusOf(binary.substr(0, binary.size() - 1), Named("b.stl")),
      "binary STL header announces 80 triangles (4084 bytes), file has "
      "4083 bytes (truncated?)");
  EXPECT_INVALID(StatusOf(binary.substr(0, 50), Named("b.stl")),
                 "84-byte header");
  EXPECT_INVALID(StatusOf(binary + "xx", Named("b.stl")), "wrong count");
}

TEST(ReadMesh, RejectsTruncatedObj) {
  const std::string obj = testing::WriteObj(testing::Icosphere(1));
  // Cut among the vertices at a line end: the faces are gone.
  EXPECT_INVALID(
      StatusOf(obj.substr(0, obj.rfind('\n', obj.find("\nf ") / 2) + 1),
               Named("t.obj")),
      "no faces");
  // Cut among the faces inside an index: a face cannot be completed.
  EXPECT_INVALID(StatusOf(obj.substr(0, obj.find(' ', obj.rfind("\nf ") + 3)),
                          Named("t.obj")),
                 "has 1 vertices");
  // Cut inside a line.
  EXPECT_INVALID(StatusOf("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2", Named("t.obj")),
                 "face 0 has 2 vertices");
  EXPECT_INVALID(StatusOf("v 0 0 0\nv 1 0", Named("t.obj")),
                 "OBJ line 2: vertex has fewer than 3 coordinates");
}

TEST(ReadMesh, RejectsOffAndPlyCountsThatDisagreeWithTheBody) {
  const Mesh mesh = testing::Icosphere(1);  // 42 vertices, 80 faces
  const std::string off = testing::WriteOff(mesh);
  const std::string body = off.substr(off.find('\n', 4) + 1);
  EXPECT_INVALID(
      StatusOf("OFF\n42 79 0\n" + body, Named("c.off")),
      "data after the 42 vertices and 79 faces its header announces");
  EXPECT_INVALID(StatusOf("OFF\n42 81 0\n" + body, Named("c.off")),
                 "OFF header announces 81 faces, file ends after 80");
  EXPECT_INVALID(StatusOf("OFF\n41 80 0\n" + body, Named("c.off")), "OFF");
  EXPECT_INVALID(StatusOf("OFF\n100 80 0\n" + body, Named("c.off")),
                 "announces");

  const std::string ply = testing::WritePlyAscii(mesh);
  std::string fewer = ply;
  fewer.replace(fewer.find("element face 80"), 15, "element face 79");
  EXPECT_INVALID(StatusOf(fewer, Named("c.ply")),
                 "data after the 42 vertices and 79 faces");
  std::string more = ply;
  more.replace(more.find("element face 80"), 15, "element face 81");
  EXPECT_INVALID(StatusOf(more, Named("c.ply")),
                 "PLY header announces 81 faces");
  std::string more_vertices = ply;
  more_vertices.replace(more_vertices.find("element vertex 42"), 17,
                        "element vertex 43");
  EXPECT_INVALID(StatusOf(more_vertices, Named("c.ply")), "PLY");

  const std::string bin = testing::WritePlyBinary(mesh);
  std::string bin_fewer = bin;
  bin_fewer.replace(bin_fewer.find("element face 80"), 15, "element face 79");
  EXPECT_INVALID(StatusOf(bin_fewer, Named("c.ply")), "data after");
  std::string bin_more = bin;
  bin_more.replace(bin_more.find("element face 80"), 15, "element face 81");
  EXPECT_INVALID(StatusOf(bin_more, Named("c.ply")),
                 "PLY header announces 81 faces");
}

TEST(ReadMesh, StopsOpenMeshAtTheFirstUnreadableNumber) {
  // A face "of 4e9 vertices" in a tiny file: OpenMesh alone would try to read
  // (and store) 4e9 indices from the failed stream.
  const std::string vertices = "0 0 0\n1 0 0\n0 1 0\n";
  EXPECT_INVALID(
      StatusOf("OFF\n3 1 0\n" + vertices + "4000000000 0 1 2\n",
               Named("d.off")),
      "OFF header announces 1 faces, file ends after 0 (truncated?)");
  EXPECT_INVALID(
      StatusOf(PlyHeader("ascii", 3, 1) + vertices + "4000000000 0 1 2\n",
               Named("d.ply")),
      "PLY header announces 1 faces, file ends after 0 (truncated?)");
  EXPECT_INVALID(StatusOf("OFF\n3 2 0\n" + vertices + "3 0 1 x\n3 0 1 2\n",
                          Named("x.off")),
                 "OFF face 0: expected a number, found \"x\" on line 6");
}

TEST(ReadMesh, RejectsNanAndInfCoordinates) {
  const std::string faces = "f 1 2 3\n";
  EXPECT_INVALID(
      StatusOf("v 0 0 0\nv nan 0 0\nv 0 1 0\n" + faces, Named("n.obj")),
      "vertex 1 has a NaN coordinate");
  EXPECT_INVALID(
      StatusOf("v 0 0 0\nv 1 0 0\nv 0 -inf 0\n" + faces, Named("n.obj")),
      "vertex 2 has an infinite coordinate");
  EXPECT_INVALID(
      StatusOf("v 0 0 1e999\nv 1 0 0\nv 0 1 0\n" + faces, Named("n.obj")),
      "vertex 0 has an infinite coordinate");
  const Vec3 a{0, 0, 0}, b{1, 0, 0}, nan{std::nan(""), 0, 0};
  EXPECT_INVALID(StatusOf(StlBinary({{a, b, nan}}), Named("n.stl")),
                 "has a NaN coordinate");
  EXPECT_INVALID(
      StatusOf(
          "solid\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
          "vertex 0 inf 0\nendloop\nendfacet\nendsolid\n",
          Named("n.stl")),
      "vertex 2 has an infinite coordinate");
  Mesh mesh = testing::Box({1, 1, 1});
  mesh.vertices[5].y = std::numeric_limits<double>::quiet_NaN();
  EXPECT_INVALID(StatusOf(testing::WritePlyBinary(mesh), Named("n.ply")),
                 "vertex 5 has a NaN coordinate");
  // OpenMesh parses text into float and cannot read "nan": the stream fails
  // and the importer says where.
  EXPECT_INVALID(
      StatusOf("OFF\n3 1 0\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n", Named("n.off")),
      "OFF vertex 1: expected a number, found \"nan\" on line 4");
  EXPECT_INVALID(
      StatusOf(PlyHeader("ascii", 3, 1) + "0 0 0\n1 0 0\ninf 1 0\n3 0 1 2\n",
               Named("n.ply")),
      "PLY vertex 2: expected a number, found \"inf\"");
}

TEST(ReadMesh, IgnoresNanInUnreferencedVertices) {
  // SPEC §1.1: unreferenced vertices are ignored everywhere, checks included.
  absl::StatusOr<Mesh> m = ReadMesh(
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv nan nan nan\nf 1 2 3\n", Named("u.obj"));
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->vertices.size(), 4u);
}

TEST(ReadMesh, RejectsMeshesWithoutFaces) {
  EXPECT_INVALID(StatusOf("v 0 0 0\nv 1 0 0\nv 0 1 0\n", Named("e.obj")),
                 "mesh has no faces");
  EXPECT_INVALID(StatusOf("OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n", Named("e.off")),
                 "mesh has no faces");
  EXPECT_INVALID(StatusOf(PlyHeader("ascii", 3, 0) + "0 0 0\n1 0 0\n0 1 0\n",
                          Named("e.ply")),
                 "mesh has no faces");
  EXPECT_INVALID(StatusOf("solid e\nendsolid e\n", Named("e.stl")),
                 "mesh has no faces");
  EXPECT_INVALID(StatusOf(StlBinary({}), Named("e.stl")), "mesh has no faces");
}

TEST(ReadMesh, RejectsAllReferencedVerticesEqual) {
  EXPECT_INVALID(
      StatusOf("v 1 2 3\nv 1 2 3\nv 1 2 3\nv 5 5 5\nf 1 2 3\n", Named("z.obj")),
      "all 3 referenced vertices are equal (zero radius)");
  EXPECT_INVALID(StatusOf("v 1 2 3\nv 0 0 0\nf 1 1 1\n", Named("z.obj")),
                 "all 1 referenced vertices are equal (zero radius)");
  const Vec3 p{1, 1, 1};
  EXPECT_INVALID(StatusOf(StlBinary({{p, p, p}, {p, p, p}}), Named("z.stl")),
                 "zero radius");
}

// Zero-area triangles weigh nothing; a mesh of nothing else has no surface
// (it used to give an all-zero descriptor).
TEST(ReadMesh, RejectsMeshesWhoseTrianglesAllHaveZeroArea) {
  EXPECT_INVALID(StatusOf("v 0 0 0\nv 1 1 1\nv 2 2 2\nv 3 3 3\n"
                          "f 1 2 3\nf 2 3 4\nf 1 2 4\n",
                          Named("line.obj")),
                 "all 3 triangles have zero area");
  EXPECT_INVALID(StatusOf("OFF\n4 2 0\n0 0 0\n1 0 0\n2 0 0\n5 5 5\n"
                          "3 0 1 2\n3 0 0 3\n",
                          Named("line.off")),
                 "no surface to describe");
  // One triangle with area among degenerate ones is a surface.
  EXPECT_TRUE(ReadMesh("v 0 0 0\nv 1 1 1\nv 2 2 2\nv 0 1 0\n"
                       "f 1 2 3\nf 1 2 4\n",
                       Named("ok.obj"))
                  .ok());
}

// Found by tests/fuzz/describe_fuzzer: finite coordinates whose squares
// overflow, or a span whose square underflows, gave NaN descriptors.
TEST(ReadMesh, RejectsCoordinatesTheNormalisationCannotSquare) {
  const std::string faces = "f 1 2 3\n";
  EXPECT_INVALID(StatusOf("v -1.7e308 0 0\nv 1.7e308 0 0\nv 0 1 0\n" + faces,
                          Named("h.obj")),
                 "vertex 0 has coordinate -1.7e+308, beyond the +-1e+100");
  EXPECT_INVALID(
      StatusOf("v 0 0 0\nv 1 0 0\nv 0 2e100 0\n" + faces, Named("h.obj")),
      "vertex 2 has coordinate 2e+100");
  EXPECT_INVALID(
      StatusOf("v 0 0 0\nv 1e-300 0 0\nv 0 1e-300 0\n" + faces, Named("t.obj")),
      "the referenced vertices span only 1e-300, under the 1e-100");
  EXPECT_INVALID(
      StatusOf("v 0 0 0\nv 5e-324 0 0\nv 0 0 0\n" + faces, Named("t.obj")),
      "span only 4.94066e-324");
  // Only referenced vertices count, and the bounds themselves are fine.
  EXPECT_TRUE(ReadMesh("v 1e300 0 0\nv 0 0 0\nv 1e-100 0 0\nv 0 1e100 0\n"
                       "f 2 3 4\n",
                       Named("ok.obj"))
                  .ok());
  Mesh big = testing::Box({1, 1, 1});
  for (Vec3& v : big.vertices) v = 3e100 * v;
  EXPECT_INVALID(ValidateMesh(big, MeshLimits{}), "beyond the +-1e+100");
}

TEST(ReadMesh, RejectsIndicesOutOfRange) {
  EXPECT_INVALID(
      StatusOf("OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n3 0 1 9\n",
               Named("r.off")),
      "face 1 refers to vertex 9 of 4");
  EXPECT_INVALID(
      StatusOf("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 -1\n", Named("r.off")),
      "face 0 refers to vertex -1 of 3");
  EXPECT_INVALID(
      StatusOf(PlyHeader("ascii", 3, 1) + "0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n",
               Named("r.ply")),
      "face 0 refers to vertex 3 of 3");
  Polygons p;
  p.faces.push_back({0, 1, 640});
  EXPECT_INVALID(StatusOf(PolygonsPlyBinary(p), Named("r.ply")),
                 "face 3 refers to vertex 640 of 9");
  const std::string v = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  EXPECT_INVALID(StatusOf(v + "f 1 2 3\nf 1 2 9001\n", Named("r.obj")),
                 "OBJ line 5: face 1 refers to vertex 9001 of 3");
  EXPECT_INVALID(
      StatusOf(v + "f -1 -2 -4\n", Named("r.obj")),
      "OBJ line 4: face 0 refers to vertex -4, before the first of the 3");
  EXPECT_INVALID(StatusOf(v + "f 0 1 2\n", Named("r.obj")),
                 "OBJ indices start at 1");
  EXPECT_INVALID(StatusOf(v + "f 1 2 x\n", Named("r.obj")),
                 "\"x\" does not start with a vertex index");
  EXPECT_INVALID(StatusOf(v + "f 1 2 99999999999999999999\n", Named("r.obj")),
                 "does not start with a vertex index");
}

TEST(ValidateMesh, RejectsIndexOutOfRangeInMemory) {
  Mesh mesh = testing::Box({1, 1, 1});
  mesh.triangles[7][2] = 8;
  EXPECT_INVALID(ValidateMesh(mesh, {}), "triangle 7 refers to vertex 8 of 8");
}

TEST(ValidateMesh, AcceptsGoodMeshesAndAppliesTheFaceLimit) {
  const Mesh mesh = testing::Icosphere(1);
  EXPECT_TRUE(ValidateMesh(mesh, {}).ok());
  MeshLimits limits;
  limits.max_faces = 79;
  EXPECT_INVALID(ValidateMesh(mesh, limits),
                 "80 triangles, over the limit of 79");
  EXPECT_INVALID(ValidateMesh(Mesh{}, {}), "mesh has no faces");
}

TEST(ReadMesh, RejectsBinaryGarbage) {
  std::mt19937 rng(42);
  std::string garbage(4096, '\0');
  for (char& c : garbage) c = static_cast<char>(rng());
  EXPECT_INVALID(StatusOf(garbage, {}), "cannot tell the format of mesh");
  EXPECT_INVALID(
      StatusOf(garbage, Named("x.bin")),
      "cannot tell the format of \"x.bin\": no format hint, extension \".bin\" "
      "is not one of .off, .obj, .ply, .stl, .gltf, .glb");
  // Forced through each reader: refused, never a crash or a mesh.
  for (const char* hint : {"off", "obj", "ply", "stl"}) {
    EXPECT_EQ(StatusOf(garbage, Hinted(hint)).code(),
              absl::StatusCode::kInvalidArgument)
        << hint;
    EXPECT_EQ(StatusOf("ply\n" + garbage, Hinted(hint)).code(),
              absl::StatusCode::kInvalidArgument)
        << hint;
    EXPECT_EQ(StatusOf("OFF\n3 1 0\n" + garbage, Hinted(hint)).code(),
              absl::StatusCode::kInvalidArgument)
        << hint;
  }
  EXPECT_INVALID(StatusOf(garbage, Hinted("obj")), "NUL byte");
}

TEST(ReadMesh, RejectsEmptyInput) {
  EXPECT_INVALID(StatusOf("", Named("e.obj")),
                 "\"e.obj\": mesh is empty (0 bytes)");
  const std::string path = WriteTempFile("empty.obj", "");
  EXPECT_INVALID(ReadMeshFile(path).status(), "mesh is empty (0 bytes)");
}

TEST(ReadMesh, RejectsInputOverTheByteLimit) {
  ReadOptions options = Named("big.obj");
  options.limits.max_bytes = 100;
  const std::string obj = testing::WriteObj(testing::Box({1, 1, 1}));
  EXPECT_INVALID(
      StatusOf(obj, options),
      absl::StrCat("mesh is ", obj.size(), " bytes, over the 100-byte limit"));
  options.limits.max_bytes = obj.size();
  EXPECT_TRUE(ReadMesh(obj, options).ok());
}

TEST(ReadMesh, RejectsMoreTrianglesThanTheLimit) {
  const Mesh mesh = testing::Icosphere(1);  // 80 triangles
  for (const Writer& w : AllWriters()) {
    ReadOptions options = Named(w.filename);
    options.limits.max_faces = 10;
    EXPECT_INVALID(StatusOf(w.write(mesh), options), "over the limit of 10")
        << w.filename;
    options.limits.max_faces = 80;
    EXPECT_TRUE(ReadMesh(w.write(mesh), options).ok()) << w.filename;
  }
  // Counted after triangulation: 3 faces, 6 triangles.
  ReadOptions options = Named("p.obj");
  options.limits.max_faces = 5;
  EXPECT_INVALID(StatusOf(PolygonsObj(Polygons()), options),
                 "6 triangles, over the limit of 5");
  options.filename = "p.ply";
  EXPECT_INVALID(StatusOf(PolygonsPlyAscii(Polygons()), options),
                 "6 triangles, over the limit of 5");
  // Announced counts are refused before anything is read or allocated.
  options.filename = "big.off";
  EXPECT_INVALID(
      StatusOf("OFF\n3 4000000000 0\n", options),
      "OFF header announces 4000000000 faces, over the limit of 5 triangles");
  options.filename = "big.ply";
  EXPECT_INVALID(StatusOf(PlyHeader("binary_little_endian", 3, 6), options),
                 "PLY header announces 6 faces, over the limit of 5 triangles");
  options.limits.max_faces = 5'000'000;
  EXPECT_INVALID(
      StatusOf(PlyHeader("binary_little_endian", 4000000000u, 1), options),
      "more than the");
  options.filename = "big.stl";
  std::string stl = StlBinary({});
  const uint32_t huge = 100'000'000;
  std::memcpy(stl.data() + 80, &huge, 4);
  EXPECT_INVALID(StatusOf(stl, options), "truncated");
}

// --- Format selection
// ----------------------------------------------------------

TEST(ReadMesh, FormatHintBeatsExtensionBeatsContent) {
  const std::string obj = testing::WriteObj(testing::Box({1, 1, 1}));
  ReadOptions options;
  options.filename = "cube.off";  // lies
  // Extension beats content: read as OFF, which fails.
  EXPECT_INVALID(StatusOf(obj, options),
                 "read as OFF by radish (extension of \"cube.off\")");
  // Hint beats extension.
  options.format_hint = "OBJ";
  EXPECT_TRUE(ReadMesh(obj, options).ok());
  absl::StatusOr<FormatDecision> d = DecideMeshFormat(obj, options);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->format, MeshFormat::kObj);
  EXPECT_EQ(d->rule, "format hint");
  // Content when there is neither.
  options = Named("");
  d = DecideMeshFormat(obj, options);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->format, MeshFormat::kObj);
  EXPECT_THAT(d->rule, HasSubstr("content"));
  EXPECT_TRUE(ReadMesh(obj, options).ok());
  // An unknown extension also falls through to the content.
  options = Named("dir.v2/cube.mesh");
  d = DecideMeshFormat(obj, options);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->format, MeshFormat::kObj);
  // Extension is case-insensitive.
  d = DecideMeshFormat(obj, Named("CUBE.PLY"));
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->format, MeshFormat::kPly);
}

TEST(ReadMesh, EveryFormatIsFoundFromContentAlone) {
  const Mesh mesh = testing::Icosphere(1);
  for (const Writer& w : AllWriters()) {
    absl::StatusOr<Mesh> m = ReadMesh(w.write(mesh), {});
    ASSERT_TRUE(m.ok()) << w.filename << ": " << m.status();
    EXPECT_EQ(m->triangles.size(), 80u) << w.filename;
  }
}

TEST(ReadMesh, UnknownHintOrFormatIsAClearError) {
  EXPECT_INVALID(
      StatusOf("v 0 0 0\n", Hinted("3ds")),
      "unknown format hint \"3ds\" (expected one of off, obj, ply, stl, "
      "gltf, glb)");
  EXPECT_INVALID(
      StatusOf("hello", Named("notes")),
      "cannot tell the format of \"notes\": no format hint, the "
      "file name has no "
      "extension, and the content is none of OFF, OBJ, PLY, STL, glTF, GLB");
}

TEST(MeshFormat, NamesRoundTrip) {
  for (MeshFormat f : {MeshFormat::kOff, MeshFormat::kObj, MeshFormat::kPly,
                       MeshFormat::kStl}) {
    EXPECT_EQ(MeshFormatFromName(MeshFormatName(f)), f);
  }
  EXPECT_EQ(MeshFormatName(MeshFormat::kUnknown), "");
  EXPECT_EQ(MeshFormatFromName(".OFF"), MeshFormat::kOff);
  EXPECT_EQ(MeshFormatFromName("Stl"), MeshFormat::kStl);
  EXPECT_EQ(MeshFormatFromName(""), MeshFormat::kUnknown);
  EXPECT_EQ(MeshFormatFromName("objx"), MeshFormat::kUnknown);
}

// --- Files
// ---------------------------------------------------------------------

TEST(ReadMeshFile, ReadsAFileUsingItsExtension) {
  const Mesh mesh = testing::Icosphere(1);
  const std::string path =
      WriteTempFile("sphere.stl", testing::WriteStlBinary(mesh));
  absl::StatusOr<Mesh> m = ReadMeshFile(path);
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->triangles.size(), 80u);
}

TEST(ReadMeshFile, NotFoundForAMissingFile) {
  const absl::Status s = ReadMeshFile(TempPath("does_not_exist.obj")).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kNotFound) << s;
  EXPECT_THAT(std::string(s.message()), HasSubstr("does_not_exist.obj"));
}

TEST(ReadMeshFile, RefusesADirectory) {
  EXPECT_INVALID(ReadMeshFile(::testing::TempDir()).status(),
                 "not a regular file");
}

TEST(ReadMeshFile, RefusesAFileOverTheByteLimitBeforeLoadingIt) {
  // Sparse: 300 MB of nothing costs no disk and, refused by size, no reading.
  const std::string path = TempPath("huge.obj");
  {
    const int fd = open(path.c_str(), O_CREAT | O_TRUNC | O_WRONLY, 0644);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(ftruncate(fd, 300'000'000), 0);
    close(fd);
  }
  EXPECT_INVALID(ReadMeshFile(path).status(),
                 "mesh is 300000000 bytes, over the 268435456-byte limit");
  unlink(path.c_str());
}

// --- Concurrency
// -----------------------------------------------------------------

TEST(ReadMesh, IsSafeToCallFromSeveralThreads) {
  // OpenMesh's readers are singletons with per-read state; reads must not mix.
  const Mesh a = RoundedToFloat(testing::Icosphere(2));
  const Mesh b = RoundedToFloat(testing::Torus(2, 0.5, 12, 6));
  const std::vector<std::pair<std::string, const Mesh*>> files = {
      {testing::WritePlyAscii(a), &a}, {testing::WritePlyBinary(b), &b},
      {testing::WriteOff(b), &b},      {testing::WriteOff(a), &a},
      {testing::WriteObj(a), &a},      {testing::WriteStlBinary(b), &b}};
  std::vector<std::thread> threads;
  std::vector<int> failures(4, 0);
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < 30; ++i) {
        const auto& [bytes, mesh] = files[(t + i) % files.size()];
        absl::StatusOr<Mesh> m = ReadMesh(bytes, {});
        if (!m.ok() || m->triangles.size() != mesh->triangles.size() ||
            m->vertices[m->triangles.back()[2]] !=
                mesh->vertices[mesh->triangles.back()[2]]) {
          ++failures[t];
        }
      }
    });
  }
  for (std::thread& th : threads) th.join();
  for (int t = 0; t < 4; ++t) EXPECT_EQ(failures[t], 0) << "thread " << t;
}

}  // namespace
}  // namespace radish
