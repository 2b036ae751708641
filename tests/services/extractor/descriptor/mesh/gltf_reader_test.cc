// glTF 2.0 input (issue 20 item 1): .glb and .gltf (data: URIs and external
// buffers), the scene flattened with every node's transform, bad input.
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>

#include "absl/status/status.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "services/extractor/descriptor/mesh/reader.h"
#include "services/extractor/descriptor/mesh/sniff.h"
#include "tests/services/extractor/descriptor/mesh/mesh_test_util.h"
#include "tests/testing/mesh_factory.h"
#include "tests/testing/mesh_writers.h"

namespace radish {
namespace {

using testing::GltfNode;
using testing::GltfScene;
using ::testing::HasSubstr;

using testing::Named;

std::string MessageOf(const absl::StatusOr<Mesh>& m) {
  return std::string(m.status().message());
}

// The unit cube [-1, 1]^3 (8 vertices, 12 triangles).
Mesh UnitCube() { return testing::Box({1, 1, 1}); }

// Vertex first + i of `actual` is `expected(source vertex i)`, within
// `tolerance` (exact for the cube: its values and transforms are exact in
// float and double).
template <typename F>
void ExpectVertices(const Mesh& actual, size_t first, const Mesh& source,
                    F expected, const std::string& what,
                    double tolerance = 1e-12) {
  ASSERT_GE(actual.vertices.size(), first + source.vertices.size()) << what;
  for (size_t i = 0; i < source.vertices.size(); ++i) {
    const Vec3 e = expected(source.vertices[i]);
    const Vec3& a = actual.vertices[first + i];
    EXPECT_NEAR(a.x, e.x, tolerance) << what << " vertex " << i;
    EXPECT_NEAR(a.y, e.y, tolerance) << what << " vertex " << i;
    EXPECT_NEAR(a.z, e.z, tolerance) << what << " vertex " << i;
  }
}

GltfScene ScaledAndTranslatedCube() {
  GltfScene scene = testing::OneMeshScene(UnitCube());
  scene.nodes[0].scale = {2, 2, 2};
  scene.nodes[0].translation = {10, 0, -5};
  return scene;
}

Vec3 ScaledAndTranslated(const Vec3& v) {
  return {2 * v.x + 10, 2 * v.y, 2 * v.z - 5};
}

TEST(ReadGltf, AppliesANodeTransformInAGlb) {
  const Mesh cube = UnitCube();
  absl::StatusOr<Mesh> m =
      ReadMesh(testing::WriteGlb(ScaledAndTranslatedCube()), Named("c.glb"));
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->triangles.size(), 12u);
  EXPECT_EQ(m->vertices.size(), 8u);
  ExpectVertices(*m, 0, cube, ScaledAndTranslated, "glb");
  // The corner (1, 1, 1) lands at (12, 2, -3).
  bool found = false;
  for (const Vec3& v : m->vertices) found |= v == Vec3{12, 2, -3};
  EXPECT_TRUE(found);
  EXPECT_EQ(m->triangles, cube.triangles);
}

TEST(ReadGltf, ReadsAGltfWithADataUri) {
  absl::StatusOr<Mesh> m = ReadMesh(
      testing::WriteGltfDataUri(ScaledAndTranslatedCube()), Named("c.gltf"));
  ASSERT_TRUE(m.ok()) << m.status();
  ExpectVertices(*m, 0, UnitCube(), ScaledAndTranslated, "data uri");
}

TEST(ReadGltf, MergesTwoMeshesWithTheirOwnTransforms) {
  const Mesh cube = UnitCube();
  const Mesh sphere = testing::Icosphere(1);
  GltfScene scene;
  scene.meshes = {{cube}, {sphere}};
  // Node 0: the cube, under a parent (node 2) that scales by 3; the child
  // itself translates by (1, 0, 0): world = 3 * (v + (1, 0, 0)).
  // Node 1: the sphere rotated 90 degrees about z by a quaternion.
  // Node 3: the cube again, by a column-major matrix (translate (0, 0, 7)).
  GltfNode cube_node;
  cube_node.mesh = 0;
  cube_node.translation = {1, 0, 0};
  GltfNode sphere_node;
  sphere_node.mesh = 1;
  sphere_node.rotation = {0, 0, std::sqrt(0.5), std::sqrt(0.5)};
  GltfNode parent;
  parent.children = {0};
  parent.scale = {3, 3, 3};
  GltfNode matrix_node;
  matrix_node.mesh = 0;
  matrix_node.matrix = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 7, 1};
  scene.nodes = {cube_node, sphere_node, parent, matrix_node};
  scene.roots = {2, 1, 3};
  absl::StatusOr<Mesh> m = ReadMesh(testing::WriteGlb(scene), Named("two.glb"));
  ASSERT_TRUE(m.ok()) << m.status();
  const size_t nc = cube.vertices.size(), ns = sphere.vertices.size();
  EXPECT_EQ(m->vertices.size(), 2 * nc + ns);
  EXPECT_EQ(m->triangles.size(),
            2 * cube.triangles.size() + sphere.triangles.size());
  EXPECT_EQ(m->source_faces, m->triangles.size());
  // Roots in scene order: the parent's cube, the sphere, the matrix cube.
  ExpectVertices(
      *m, 0, cube,
      [](const Vec3& v) {
        return Vec3{3 * (v.x + 1), 3 * v.y, 3 * v.z};
      },
      "scaled parent");
  ExpectVertices(
      *m, nc, sphere,
      [](const Vec3& v) {
        return Vec3{-v.y, v.x, v.z};
      },
      "rotated (float32 positions)", 1e-6);
  ExpectVertices(
      *m, nc + ns, cube,
      [](const Vec3& v) {
        return Vec3{v.x, v.y, v.z + 7};
      },
      "matrix");
  // Each instance's triangles point at its own vertices.
  EXPECT_EQ(m->triangles.back()[0], cube.triangles.back()[0] + nc + ns);
}

TEST(ReadGltf, ReadsStripsAndFans) {
  // A unit square as a 4-corner strip and as a 4-corner fan: 2 triangles.
  Mesh square;
  square.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  GltfScene scene = testing::OneMeshScene(square);
  scene.meshes[0].indexed = false;
  scene.meshes[0].mode = 5;
  absl::StatusOr<Mesh> m = ReadMesh(testing::WriteGlb(scene), Named("s.glb"));
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->triangles, (std::vector<Triangle>{{0, 1, 2}, {1, 3, 2}}));
  scene.meshes[0].mode = 6;
  m = ReadMesh(testing::WriteGlb(scene), Named("f.glb"));
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->triangles, (std::vector<Triangle>{{0, 1, 2}, {0, 2, 3}}));
}

TEST(ReadGltf, IgnoresPointsAndLinesWithOneWarning) {
  GltfScene scene = testing::OneMeshScene(UnitCube());
  Mesh points = testing::Icosphere(0);
  points.triangles.clear();
  scene.meshes.push_back({points, 0, false});
  scene.meshes.push_back({points, 1, false});
  scene.nodes.push_back({});
  scene.nodes.back().mesh = 1;
  scene.nodes.push_back({});
  scene.nodes.back().mesh = 2;
  scene.roots = {0, 1, 2};
  testing::CapturedLog log;
  absl::StatusOr<Mesh> m = ReadMesh(testing::WriteGlb(scene), Named("p.glb"));
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->triangles.size(), 12u);
  EXPECT_EQ(log.Count("warning"), 1) << log.text();
  EXPECT_THAT(log.text(), HasSubstr("\"p.glb\": glTF: 2 point and line"));
}

class GltfFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("radish_gltf_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_ / "sub");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Write(const std::string& name, const std::string& bytes) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
  }
  std::filesystem::path dir_;
};

TEST_F(GltfFiles, ReadsExternalBuffersFromTheFilesFolder) {
  std::string bin;
  const std::string gltf = testing::WriteGltfExternal(
      ScaledAndTranslatedCube(), "sub/cube%20data.bin", &bin);
  Write("sub/cube data.bin", bin);
  const std::string path = Write("cube.gltf", gltf);
  absl::StatusOr<Mesh> m = ReadMeshFile(path);
  ASSERT_TRUE(m.ok()) << m.status();
  ExpectVertices(*m, 0, UnitCube(), ScaledAndTranslated, "external");
  // Bytes alone have no folder: a clear refusal, or a resolver of the
  // caller's.
  EXPECT_THAT(MessageOf(ReadMesh(gltf, Named("cube.gltf"))),
              HasSubstr("buffer \"sub/cube data.bin\" is an external file, "
                        "and there is no folder to read it from"));
  ReadOptions options = Named("cube.gltf");
  options.resolve_resource = ResolveInFolder(dir_.string(), 1 << 20);
  EXPECT_TRUE(ReadMesh(gltf, options).ok());
}

TEST_F(GltfFiles, RefusesAMissingBuffer) {
  std::string bin;
  const std::string path =
      Write("m.gltf", testing::WriteGltfExternal(ScaledAndTranslatedCube(),
                                                 "missing.bin", &bin));
  const absl::StatusOr<Mesh> m = ReadMeshFile(path);
  EXPECT_EQ(m.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(MessageOf(m), HasSubstr("read as glTF by tinygltf"));
  EXPECT_THAT(MessageOf(m), HasSubstr("buffer \"missing.bin\" cannot be read: "
                                      "cannot open resource file"));
}

TEST_F(GltfFiles, RefusesUrisThatLeaveTheFolder) {
  Write("secret.bin", std::string(96 + 144, '\0'));
  for (const std::string uri :
       {"../secret.bin", "sub/../../secret.bin", "/etc/passwd",
        "file:///etc/passwd", "http://example.com/a.bin",
        "sub\\\\..\\\\..\\\\a"}) {
    std::string bin;
    const std::string path =
        Write("sub/e.gltf",
              testing::WriteGltfExternal(ScaledAndTranslatedCube(), uri, &bin));
    const absl::StatusOr<Mesh> m = ReadMeshFile(path);
    EXPECT_EQ(m.status().code(), absl::StatusCode::kInvalidArgument) << uri;
    EXPECT_THAT(MessageOf(m),
                HasSubstr("only paths inside the file's folder are read"))
        << uri;
  }
  // A symbolic link out of the folder is refused by the folder resolver.
  std::filesystem::create_symlink(dir_ / "secret.bin", dir_ / "sub" / "l.bin");
  const absl::StatusOr<std::string> r =
      ResolveInFolder((dir_ / "sub").string(), 1 << 20)("l.bin");
  EXPECT_EQ(r.status().code(), absl::StatusCode::kPermissionDenied);
  EXPECT_THAT(std::string(r.status().message()),
              HasSubstr("outside the folder"));
}

TEST(ReadGltf, RefusesBrokenGlbs) {
  const std::string glb = testing::WriteGlb(ScaledAndTranslatedCube());
  std::string bad_magic = glb;
  bad_magic[3] = 'X';
  EXPECT_THAT(MessageOf(ReadMesh(bad_magic, Named("b.glb"))),
              HasSubstr("GLB does not start with the \"glTF\" magic (found "
                        "\"glTX\")"));
  EXPECT_THAT(
      MessageOf(ReadMesh(glb.substr(0, glb.size() - 10), Named("t.glb"))),
      HasSubstr("GLB header says " + std::to_string(glb.size()) +
                " bytes, file has " + std::to_string(glb.size() - 10) +
                " (truncated?)"));
  EXPECT_THAT(MessageOf(ReadMesh(glb.substr(0, 16), Named("t.glb"))),
              HasSubstr("shorter than its 12-byte header"));
  std::string v1 = glb;
  v1[4] = 1;
  EXPECT_THAT(MessageOf(ReadMesh(v1, Named("v.glb"))),
              HasSubstr("only glTF 2.0"));
  // The BIN chunk's own length past the end.
  std::string chunk = glb;
  const uint32_t json_length =
      static_cast<uint32_t>(static_cast<unsigned char>(glb[12]) |
                            static_cast<unsigned char>(glb[13]) << 8);
  const uint32_t huge = 1u << 30;
  std::memcpy(chunk.data() + 20 + json_length, &huge, 4);
  EXPECT_THAT(MessageOf(ReadMesh(chunk, Named("c.glb"))),
              HasSubstr("GLB chunk 1 says 1073741824 bytes"));
}

TEST(ReadGltf, RefusesBadContent) {
  EXPECT_THAT(
      MessageOf(ReadMesh("{\"asset\":{\"version\":\"2.0\"", Named("j.gltf"))),
      HasSubstr("tinygltf cannot read the glTF"));
  Mesh bad = UnitCube();
  bad.triangles[5][1] = 8;  // one past the last vertex
  EXPECT_THAT(MessageOf(ReadMesh(testing::WriteGlb(testing::OneMeshScene(bad)),
                                 Named("r.glb"))),
              HasSubstr("mesh 0 primitive 0 refers to vertex 8 of 8"));
  GltfScene cycle = testing::OneMeshScene(UnitCube());
  cycle.nodes[0].children = {0};
  EXPECT_THAT(MessageOf(ReadMesh(testing::WriteGlb(cycle), Named("y.glb"))),
              HasSubstr("node 0 is reached twice (a cycle"));
  ReadOptions few = Named("l.glb");
  few.limits.max_faces = 11;
  EXPECT_THAT(MessageOf(ReadMesh(
                  testing::WriteGlb(testing::OneMeshScene(UnitCube())), few)),
              HasSubstr("over the limit of 11"));
}

TEST(ReadGltf, IsFoundFromContent) {
  const GltfScene scene = ScaledAndTranslatedCube();
  EXPECT_EQ(SniffMeshFormat(testing::WriteGlb(scene)).format, MeshFormat::kGlb);
  EXPECT_EQ(SniffMeshFormat(testing::WriteGltfDataUri(scene)).format,
            MeshFormat::kGltf);
  EXPECT_EQ(SniffMeshFormat("{\"name\": 1}").format, MeshFormat::kUnknown);
  absl::StatusOr<Mesh> m = ReadMesh(testing::WriteGlb(scene), {});
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->triangles.size(), 12u);
  EXPECT_EQ(MeshFormatFromName(".GLB"), MeshFormat::kGlb);
  EXPECT_EQ(MeshFormatName(MeshFormat::kGltf), "gltf");
}

}  // namespace
}  // namespace radish
