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
#include "tests/services/extractor/descriptor/mesh/reader_test_inputs.h"
#include "tests/testing/mesh_factory.h"
#include "tests/testing/mesh_writers.h"

namespace radish {
namespace {

using testing::AllWriters;
using testing::ExpectSameTriangles;
using ::testing::HasSubstr;
using testing::Hinted;
using testing::IsInvalid;
using testing::Named;
using testing::PlyHeader;
using testing::Polygons;
using testing::PolygonsObj;
using testing::PolygonsOff;
using testing::PolygonsPlyAscii;
using testing::PolygonsPlyBinary;
using testing::PolygonsStlAscii;
using testing::RoundedToFloat;
using testing::Shapes;
using testing::StatusOf;
using testing::StlBinary;
using testing::TempPath;
using testing::Writer;
using testing::WriteTempFile;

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

// Face texcoord lists and binary integer coordinates, which OpenMesh misread,
// are read now (ply_reader_test.cc).
TEST(ReadMesh, RefusesPlyHeadersWithoutWhatTheReaderNeeds) {
  const std::string vertices =
      "element vertex 3\nproperty float x\nproperty float y\nproperty float "
      "z\n";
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

// A line ending with '\' goes on on the next (CRLF and trailing blanks
// too); a continuation at the end of the file ends the line.
TEST(ReadMesh, ObjLinesContinueAfterABackslash) {
  const std::string obj =
      "v 0 0 \\\n2\nv 1 0 0\nv 0 1 0 \\  \r\n\nv 0 0 1\nf 1 2 \\\r\n 3\n"
      "f 1 \\\n 3 \\\n 4\nf 2 3 4 \\";
  absl::StatusOr<Mesh> m = ReadMesh(obj, Named("c.obj"));
  ASSERT_TRUE(m.ok()) << m.status();
  ASSERT_EQ(m->vertices.size(), 4u);
  EXPECT_EQ(m->vertices[0].z, 2);  // "v 0 0 \" + "2"
  // The third vertex's continuation took the blank line: its z is 0.
  EXPECT_EQ(m->vertices[3].z, 1);
  ASSERT_EQ(m->triangles.size(), 3u);
  EXPECT_EQ(m->triangles[0], (Triangle{0, 1, 2}));
  EXPECT_EQ(m->triangles[1], (Triangle{0, 2, 3}));
  EXPECT_EQ(m->triangles[2], (Triangle{1, 2, 3}));
  // An error names the last physical line of its logical line.
  EXPECT_INVALID(StatusOf("v 0 0 \\\nbad\n", Named("e.obj")), "OBJ line 2");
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
      StatusOf("v 0 0 0\n", Hinted("step")),
      "unknown format hint \"step\" (expected one of off, obj, ply, stl, "
      "gltf, glb, dae, 3mf, fbx, 3ds, x, dxf)");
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
