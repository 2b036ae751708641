// glTF's KHR_draco_mesh_compression (gltf_draco.h): GLB files the tests
// encode with libdraco read as the meshes they were made of, lossless and
// quantised; broken extension objects and damaged Draco bytes are refused.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>

#include "absl/status/status.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "services/extractor/descriptor/mesh/reader.h"
#include "tests/services/extractor/descriptor/mesh/mesh_test_util.h"
#include "tests/testing/draco_glb_writer.h"
#include "tests/testing/mesh_factory.h"

namespace radish {
namespace {

using ::testing::HasSubstr;
using testing::Named;

double Area(const Mesh& m) {
  double area = 0;
  for (const Triangle& t : m.triangles) area += TriangleArea(m, t);
  return area;
}

// The largest distance from a vertex of `read` to the nearest vertex of
// `source` moved by `shift`.
double FarthestVertex(const Mesh& read, const Mesh& source, const Vec3& shift) {
  double worst = 0;
  for (const Vec3& v : read.vertices) {
    double nearest = 1e300;
    for (const Vec3& s : source.vertices) {
      const double dx = v.x - (s.x + shift.x), dy = v.y - (s.y + shift.y),
                   dz = v.z - (s.z + shift.z);
      nearest = std::min(nearest, std::sqrt(dx * dx + dy * dy + dz * dz));
    }
    worst = std::max(worst, nearest);
  }
  return worst;
}

TEST(ReadGltfDraco, LosslessPositionsReadAsWrittenWithTheNodesTransform) {
  const Mesh sphere = testing::Icosphere(2);
  const std::string glb = testing::WriteDracoGlb(
      sphere, {.position_bits = 0, .translation = {3, -2, 0.5}});
  ASSERT_FALSE(glb.empty());
  absl::StatusOr<Mesh> m = ReadMesh(glb, Named("s.glb"));
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->triangles.size(), sphere.triangles.size());
  EXPECT_EQ(m->source_faces, sphere.triangles.size());
  // float32 positions, exact after the translation in double.
  EXPECT_LT(FarthestVertex(*m, sphere, {3, -2, 0.5}), 1e-6);
  EXPECT_NEAR(Area(*m), Area(sphere), 1e-5 * Area(sphere));
}

TEST(ReadGltfDraco, QuantisedPositionsStayWithinTheQuantisationStep) {
  const Mesh blob = testing::AsymmetricBlob(2);
  absl::StatusOr<Mesh> m = ReadMesh(
      testing::WriteDracoGlb(blob, {.position_bits = 14}), Named("b.glb"));
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->triangles.size(), blob.triangles.size());
  // 14 bits over the blob's extent (a few units): steps of ~2e-4.
  EXPECT_LT(FarthestVertex(*m, blob, {0, 0, 0}), 1e-3);
  EXPECT_NEAR(Area(*m), Area(blob), 1e-3 * Area(blob));
}

TEST(ReadGltfDraco, AnAttributeTheBufferLacksIsRefusedByName) {
  const std::string glb = testing::WriteDracoGlb(
      testing::Box({1, 2, 3}), {.position_attribute_offset = 7});
  absl::StatusOr<Mesh> m = ReadMesh(glb, Named("box.glb"));
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(m.status().message(), HasSubstr("KHR_draco_mesh_compression"));
  EXPECT_THAT(m.status().message(), HasSubstr("POSITION"));
}

// The Draco bytes sit in the BIN chunk, after the 12-byte header, the JSON
// chunk and the BIN chunk's 8-byte header.
size_t BinStart(const std::string& glb) {
  uint32_t json_length = 0;
  std::memcpy(&json_length, glb.data() + 12, 4);
  return 12 + 8 + json_length + 8;
}

TEST(ReadGltfDraco, DamagedDracoBytesGiveAMeshOrAReasonNeverACrash) {
  const std::string glb = testing::WriteDracoGlb(testing::Icosphere(1));
  const size_t bin = BinStart(glb);
  ASSERT_LT(bin, glb.size());
  // Draco's header first: not Draco at all is a clear error.
  std::string wrong_magic = glb;
  wrong_magic[bin] = 'X';
  absl::StatusOr<Mesh> m = ReadMesh(wrong_magic, Named("x.glb"));
  ASSERT_FALSE(m.ok());
  EXPECT_THAT(m.status().message(), HasSubstr("KHR_draco_mesh_compression"));
  std::mt19937 rng(11);
  for (int trial = 0; trial < 400; ++trial) {
    std::string damaged = glb;
    std::uniform_int_distribution<size_t> at(bin, glb.size() - 1);
    for (int flips = 0; flips < 1 + trial % 4; ++flips) {
      damaged[at(rng)] = static_cast<char>(rng());
    }
    absl::StatusOr<Mesh> r = ReadMesh(damaged, Named("d.glb"));
    if (!r.ok()) {
      EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument)
          << r.status();
      EXPECT_FALSE(r.status().message().empty());
    } else {
      for (const Triangle& t : r->triangles) {
        for (uint32_t v : t) ASSERT_LT(v, r->vertices.size());
      }
    }
  }
}

}  // namespace
}  // namespace radish
