// ReadPly on what it must read: every format, scalar type (both names),
// extra properties and elements in any order, tristrips; checked against the
// mesh written, against OpenMesh's reader, and on shapes-dev written as PLY
// against the OBJ reader. Bad input: ply_reader_errors_test.cc.
#include "services/extractor/descriptor/mesh/ply_reader.h"

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "services/extractor/descriptor/mesh/openmesh_reader.h"
#include "services/extractor/descriptor/mesh/reader.h"
#include "tests/services/extractor/descriptor/mesh/mesh_test_util.h"
#include "tests/services/extractor/descriptor/mesh/ply_test_inputs.h"
#include "tests/services/extractor/descriptor/mesh/reader_test_inputs.h"
#include "tests/testing/mesh_factory.h"
#include "tests/testing/mesh_writers.h"
#include "tests/testing/shared_data.h"

namespace radish {
namespace {

using testing::CapturedLog;
using testing::ExpectSameTriangles;
using ::testing::HasSubstr;
using testing::IsInvalid;
using testing::kXyzFloat;
using testing::PlyBytes;
using testing::PlyHead;
using testing::PlyLayout;
using testing::RoundedToFloat;
using testing::WritePly;

constexpr const char* kFormats[] = {"ascii", "binary_little_endian",
                                    "binary_big_endian"};

Mesh ReadOk(const std::string& bytes, const std::string& what) {
  absl::StatusOr<Mesh> m = ReadPly(bytes, MeshLimits{});
  EXPECT_TRUE(m.ok()) << what << ": " << m.status();
  return m.ok() ? *std::move(m) : Mesh{};
}

TEST(ReadPly, EveryFormatGivesTheMeshWrittenDoubleInDouble) {
  for (const auto& [name, shape] : testing::Shapes()) {
    // Thirds have no short decimal or binary form: precision shows.
    Mesh mesh = shape;
    for (Vec3& v : mesh.vertices) v = (1.0 / 3.0) * v;
    for (const char* format : kFormats) {
      for (const char* type : {"float", "double", "float32", "float64"}) {
        const std::string what = absl::StrCat(name, " ", format, " ", type);
        const Mesh m =
            ReadOk(WritePly(mesh, {format, type, "uchar", "int"}), what);
        EXPECT_EQ(m.triangles, mesh.triangles) << what;
        EXPECT_EQ(m.source_faces, mesh.triangles.size()) << what;
        ASSERT_EQ(m.vertices.size(), mesh.vertices.size()) << what;
        const bool is_float =
            std::string(type) == "float" || std::string(type) == "float32";
        if (!is_float) {
          EXPECT_EQ(m.vertices, mesh.vertices) << what;  // exactly
        } else if (std::string(format) == "ascii") {
          // "%.9g" of a float, read as the double it spells.
          ExpectSameTriangles(RoundedToFloat(mesh), m, true, what);
        } else {
          EXPECT_EQ(m.vertices, RoundedToFloat(mesh).vertices) << what;
        }
      }
    }
  }
}

TEST(ReadPly, AsciiAndBinaryOfTheSameMeshGiveTheSameTriangles) {
  const Mesh mesh = testing::AsymmetricBlob(2);
  const Mesh ascii = ReadOk(WritePly(mesh, {"ascii", "double"}), "ascii");
  for (const char* format : {"binary_little_endian", "binary_big_endian"}) {
    const Mesh binary = ReadOk(WritePly(mesh, {format, "double"}), format);
    EXPECT_EQ(binary.triangles, ascii.triangles) << format;
    EXPECT_EQ(binary.vertices, ascii.vertices) << format;
  }
}

TEST(ReadPly, ReadsEveryScalarTypeByBothNames) {
  // Integer corners that fit every type, signed ones negative too.
  const Mesh unsigned_box = testing::Box({50, 60, 70}, {60, 65, 80});
  const Mesh signed_box = testing::Box({50, 60, 70}, {-10, 20, 5});
  const std::vector<std::pair<std::string, std::string>> names = {
      {"char", "int8"},     {"uchar", "uint8"},   {"short", "int16"},
      {"ushort", "uint16"}, {"int", "int32"},     {"uint", "uint32"},
      {"float", "float32"}, {"double", "float64"}};
  for (const auto& [old_name, sized_name] : names) {
    for (const std::string& type : {old_name, sized_name}) {
      const bool is_signed = type[0] != 'u';
      const Mesh& mesh = is_signed ? signed_box : unsigned_box;
      const bool integer =
          type.find("float") == std::string::npos && type != "double";
      for (const char* format : kFormats) {
        const std::string what = absl::StrCat(type, " ", format);
        // As coordinates, as list indices, and (integers) as list counts.
        Mesh m = ReadOk(WritePly(mesh, {format, type, "uchar", "int"}), what);
        EXPECT_EQ(m.vertices, mesh.vertices) << what;
        m = ReadOk(WritePly(mesh, {format, "double", "uchar", type}), what);
        EXPECT_EQ(m.triangles, mesh.triangles) << what;
        if (integer) {
          m = ReadOk(WritePly(mesh, {format, "double", type, "uint"}), what);
          EXPECT_EQ(m.triangles, mesh.triangles) << what;
        }
      }
    }
  }
}

// One tetrahedron face of each kind: vertex normals and colours, a
// per-vertex list, face texcoord lists before the indices, face flags.
const char* kRichHeader =
    "comment made by hand\nobj_info some tool\nelement vertex 4\n"
    "property float x\nproperty float y\nproperty float z\n"
    "property float nx\nproperty float ny\nproperty float nz\n"
    "property uchar red\nproperty uchar green\nproperty uchar blue\n"
    "property list uchar float vertex_texcoords\n"
    "element face 4\nproperty list uchar float texcoord\n"
    "property list uint8 uint32 vertex_index\nproperty int flags\n";
const Triangle kTetrahedronFaces[4] = {
    {0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};

std::string RichAscii() {
  std::string out = PlyHead("ascii", kRichHeader);
  for (const auto& p : testing::kTetrahedron) {
    absl::StrAppend(&out, p[0], " ", p[1], " ", p[2],
                    " 0 0 1 255 128 0 2 0.5 0.25\n");
  }
  for (const Triangle& t : kTetrahedronFaces) {
    absl::StrAppend(&out, "6 0 0 1 0 0 1 3 ", t[0], " ", t[1], " ", t[2],
                    " 7\n");
  }
  return out;
}

std::string RichBinary(bool big_endian) {
  PlyBytes out(big_endian, PlyHead(big_endian ? "binary_big_endian"
                                              : "binary_little_endian",
                                   kRichHeader));
  for (const auto& p : testing::kTetrahedron) {
    out.Add(float(p[0]), float(p[1]), float(p[2]), 0.f, 0.f, 1.f);
    out.Add(uint8_t{255}, uint8_t{128}, uint8_t{0}, uint8_t{2}, 0.5f, 0.25f);
  }
  for (const Triangle& t : kTetrahedronFaces) {
    out.Add(uint8_t{6}, 0.f, 0.f, 1.f, 0.f, 0.f, 1.f, uint8_t{3});
    out.Add(t[0], t[1], t[2], int32_t{7});
  }
  return out.str();
}

TEST(ReadPly, SkipsColoursNormalsAndTexcoordListsWithoutAWord) {
  for (const auto& [what, bytes] :
       {std::pair<std::string, std::string>{"ascii", RichAscii()},
        {"little", RichBinary(false)},
        {"big", RichBinary(true)}}) {
    CapturedLog log;
    const Mesh m = ReadOk(bytes, what);
    ASSERT_EQ(m.triangles.size(), 4u) << what;
    for (int t = 0; t < 4; ++t) {
      EXPECT_EQ(m.triangles[t], kTetrahedronFaces[t]) << what;
    }
    ASSERT_EQ(m.vertices.size(), 4u) << what;
    EXPECT_EQ(m.vertices[3], (Vec3{0, 0, 1})) << what;
    EXPECT_EQ(log.Count("warn"), 0) << log.text();
  }
}

TEST(ReadPly, ReadsTristripsWithRestartsAndAlternateWinding) {
  // A unit square as the strip 0 1 2 3, a restart, then 4 5 6 6 7 whose
  // last two triangles are degenerate (stitching) and dropped.
  const std::string head =
      PlyHead("ascii", absl::StrCat("element vertex 8\n", kXyzFloat,
                                    "element tristrips 1\n"
                                    "property list int int vertex_indices\n"));
  const std::string vertices =
      "0 0 0\n1 0 0\n0 1 0\n1 1 0\n0 0 1\n1 0 1\n0 1 1\n1 1 1\n";
  const std::vector<Triangle> expected = {{0, 1, 2}, {2, 1, 3}, {4, 5, 6}};
  Mesh m = ReadOk(head + vertices + "11 0 1 2 3 -1 4 5 6 6 7 -1\n", "ascii");
  EXPECT_EQ(m.triangles, expected);
  EXPECT_EQ(m.source_faces, 3u);
  // The second triangle turned keeps the first one's normal (+z).
  for (int t = 0; t < 2; ++t) {
    const Triangle& tri = m.triangles[t];
    const Vec3 n = Cross(m.vertices[tri[1]] - m.vertices[tri[0]],
                         m.vertices[tri[2]] - m.vertices[tri[0]]);
    EXPECT_GT(n.z, 0) << "triangle " << t;
  }

  PlyBytes bin(true, PlyHead("binary_big_endian",
                             absl::StrCat("element vertex 8\n", kXyzFloat,
                                          "element tristrips 2\n"
                                          "property list uchar short "
                                          "vertex_indices\n")));
  for (int v = 0; v < 8; ++v) {
    bin.Add(float(v & 1), float((v >> 1) & 1), float(v >> 2));
  }
  bin.Add(uint8_t{4}, int16_t{0}, int16_t{1}, int16_t{2}, int16_t{3});
  bin.Add(uint8_t{6}, int16_t{-1}, int16_t{4}, int16_t{5}, int16_t{6},
          int16_t{6}, int16_t{7});
  m = ReadOk(bin.str(), "binary");
  EXPECT_EQ(m.triangles, expected);
}

TEST(ReadPly, ReadsElementsInAnyOrderAndWarnsOfThoseItSkips) {
  const std::string head = PlyHead(
      "ascii",
      absl::StrCat("element material 1\nproperty uchar red\n"
                   "element face 2\nproperty list uchar int vertex_indices\n"
                   "element edge 1\nproperty int vertex1\nproperty int "
                   "vertex2\n",
                   "element vertex 4\n", kXyzFloat,
                   "element extra 2\nproperty list uchar double values\n"
                   "property short s\n"));
  const std::string body =
      "200\n3 0 1 2\n4 0 1 3 2\n0 1\n0 0 0\n1 0 0\n0 1 0\n1 1 1\n"
      "2 0.5 0.5 -1\n0 9\n";
  CapturedLog log;
  const Mesh m = ReadOk(head + body, "any order");
  EXPECT_EQ(m.triangles,
            (std::vector<Triangle>{{0, 1, 2}, {0, 1, 3}, {0, 3, 2}}));
  EXPECT_EQ(m.source_faces, 2u);
  EXPECT_EQ(m.vertices[3], (Vec3{1, 1, 1}));
  EXPECT_EQ(log.Count("warning"), 1) << log.text();
  EXPECT_THAT(log.text(), HasSubstr("material (1), edge (1), extra (2)"));
}

TEST(ReadPly, ReadsCrlfLinesSignedNumbersAndIntegralFloatsAsIndices) {
  const std::string ply =
      "ply\r\nformat ascii 1.0\r\nelement vertex 3\r\nproperty double x\r\n"
      "property double y\r\nproperty double z\r\nelement face 1\r\n"
      "property list uchar int vertex_indices\r\nend_header\r\n"
      "+0 -0 0\r\n+1.5 0 0\r\n0 1e0 0\r\n3.0 0 +1 2\r\n";
  const Mesh m = ReadOk(ply, "crlf");
  EXPECT_EQ(m.triangles, (std::vector<Triangle>{{0, 1, 2}}));
  EXPECT_EQ(m.vertices[1].x, 1.5);
  EXPECT_EQ(m.vertices[2].y, 1.0);
}

TEST(ReadPly, IgnoresTrailingDataThatIsNoRecordWithOneWarning) {
  const Mesh mesh = testing::Icosphere(1);
  {
    CapturedLog log;
    const std::string ply =
        WritePly(mesh, {"ascii", "double"}) + "# written by a filter\n";
    absl::StatusOr<Mesh> m = ReadPly(ply, MeshLimits{}, "\"x.ply\"");
    ASSERT_TRUE(m.ok()) << m.status();
    EXPECT_EQ(m->triangles.size(), 80u);
    EXPECT_EQ(log.Count("warning"), 1) << log.text();
    EXPECT_THAT(log.text(),
                HasSubstr("\"x.ply\": PLY data after the 42 vertices and 80 "
                          "faces its header announces is ignored, from line "
                          "133 on"));
  }
  CapturedLog log;
  const Mesh m = ReadOk(WritePly(mesh, {}) + "\n", "binary");
  EXPECT_EQ(m.triangles, mesh.triangles);
  EXPECT_THAT(log.text(), HasSubstr("from byte"));
}

TEST(ReadPly, ReadMeshUsesItAndPrefixesItsMessages) {
  const std::string ply = WritePly(testing::Box({1, 1, 1}), {});
  absl::StatusOr<Mesh> m = ReadMesh(ply, testing::Named("box.ply"));
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->triangles.size(), 12u);
  EXPECT_INVALID(
      ReadMesh(ply.substr(0, ply.size() - 5), testing::Named("box.ply"))
          .status(),
      "\"box.ply\" read as PLY by radish (extension of \"box.ply\"): "
      "PLY header announces 12 faces, file ends after 11");
  m = ReadMesh(ply, {});  // by content
  ASSERT_TRUE(m.ok()) << m.status();
}

// OpenMesh's reader (kept as the benchmark's peer) agrees where it reads
// correctly: float coordinates in every format, uchar/int face lists.
TEST(ReadPly, AgreesWithOpenMeshWhereOpenMeshReadsCorrectly) {
  for (const auto& [name, mesh] : testing::Shapes()) {
    for (const char* format : kFormats) {
      const std::string what = absl::StrCat(name, " ", format);
      const std::string ply = WritePly(mesh, {format, "float"});
      const Mesh ours = ReadOk(ply, what);
      absl::StatusOr<Mesh> theirs =
          ReadMeshWithOpenMesh(ply, MeshFormat::kPly, MeshLimits{});
      ASSERT_TRUE(theirs.ok()) << what << ": " << theirs.status();
      EXPECT_EQ(ours.triangles, theirs->triangles) << what;
      ExpectSameTriangles(*theirs, ours, true, what);
    }
  }
}

TEST(ReadPly, DevMeshesWrittenAsPlyGiveTheirObjTriangles) {
  RADISH_REQUIRE_SHARED_DATA(dir);
  const std::vector<std::string> models = testing::ShapesDevModels(dir);
  ASSERT_EQ(models.size(), 300u);
  const std::vector<PlyLayout> layouts = {
      {"ascii", "double"},
      {"binary_little_endian", "double", "uchar", "uint"},
      {"binary_big_endian", "float", "int", "int"}};
  for (const std::string& id : models) {
    absl::StatusOr<Mesh> obj = ReadMeshFile(dir + "/meshes/" + id + ".obj");
    ASSERT_TRUE(obj.ok()) << id << ": " << obj.status();
    for (const PlyLayout& layout : layouts) {
      const std::string what = absl::StrCat(id, " ", layout.format);
      absl::StatusOr<Mesh> ply =
          ReadMesh(WritePly(*obj, layout), testing::Named(id + ".ply"));
      ASSERT_TRUE(ply.ok()) << what << ": " << ply.status();
      ASSERT_EQ(ply->triangles, obj->triangles) << what;
      if (layout.coordinate_type == "double") {
        ASSERT_EQ(ply->vertices, obj->vertices) << what;
      } else {
        ASSERT_EQ(ply->vertices, RoundedToFloat(*obj).vertices) << what;
      }
    }
  }
}

}  // namespace
}  // namespace radish
