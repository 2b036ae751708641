// Every shapes-dev mesh reads, with exactly the file's triangle count.
#include <chrono>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "services/extractor/descriptor/mesh/reader.h"
#include "tests/testing/shared_data.h"

namespace radish {
namespace {

struct ObjCounts {
  uint64_t faces = 0;
  uint64_t triangles = 0;  // k - 2 per k-gon
};

// An independent count: "f" lines and their corners, nothing else parsed.
ObjCounts CountObjFaces(const std::string& bytes) {
  ObjCounts counts;
  std::istringstream in(bytes);
  for (std::string line; std::getline(in, line);) {
    std::istringstream words(line);
    std::string word;
    if (!(words >> word) || word != "f") continue;
    uint64_t corners = 0;
    while (words >> word) ++corners;
    ++counts.faces;
    counts.triangles += corners - 2;
  }
  return counts;
}

TEST(RealData, EveryDevMeshReadsWithTheFileTriangleCount) {
  RADISH_REQUIRE_SHARED_DATA(dir);
  const std::vector<std::string> models = testing::ShapesDevModels(dir);
  ASSERT_EQ(models.size(), 300u);
  int read = 0;
  for (const std::string& id : models) {
    const std::string path = dir + "/meshes/" + id + ".obj";
    absl::StatusOr<Mesh> mesh = ReadMeshFile(path);
    ASSERT_TRUE(mesh.ok()) << id << ": " << mesh.status();
    const ObjCounts expected = CountObjFaces(testing::ReadFileOrDie(path));
    EXPECT_EQ(mesh->triangles.size(), expected.triangles) << id;
    EXPECT_EQ(mesh->source_faces, expected.faces) << id;
    ++read;
  }
  EXPECT_EQ(read, 300);
}

}  // namespace
}  // namespace radish
