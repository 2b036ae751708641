// ReadMesh on bad input: truncated, miscounted, non-finite, degenerate,
// out of range, over a limit, garbage.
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
#include "services/extractor/descriptor/mesh/reader.h"
#include "tests/services/extractor/descriptor/mesh/mesh_test_util.h"
#include "tests/services/extractor/descriptor/mesh/reader_test_inputs.h"
#include "tests/testing/mesh_factory.h"
#include "tests/testing/mesh_writers.h"

namespace radish {
namespace {

using testing::AllWriters;
using ::testing::HasSubstr;
using testing::Hinted;
using testing::IsInvalid;
using testing::Named;
using testing::PlyHeader;
using testing::Polygons;
using testing::PolygonsObj;
using testing::PolygonsPlyAscii;
using testing::PolygonsPlyBinary;
using testing::StatusOf;
using testing::StlBinary;
using testing::Writer;
using testing::WriteTempFile;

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
  // spec §1.1: unreferenced vertices are ignored everywhere, checks included.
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

}  // namespace
}  // namespace radish
