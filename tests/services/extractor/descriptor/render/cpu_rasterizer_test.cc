// CpuRasterizer draws a view and its opposite in one pass (cpu_rasterizer.h).
// These tests hold that pass to the images each view gives drawn alone, bit
// for bit: on random triangles, on meshes whose vertices sit on pixel centres
// (where the top-left rule decides), on meshes too wide for the SIMD path, on
// the dev set's meshes, and whatever order the views come in. They hold its
// AVX2 and SSE2 pixel loops to the scalar one, bit for bit, on the same kinds
// of mesh.
#include "services/extractor/descriptor/render/cpu_rasterizer.h"

#include <cstddef>
#include <random>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "gtest/gtest.h"
#include "services/extractor/descriptor/geometry/local_centres.h"
#include "services/extractor/descriptor/geometry/min_enclosing_ball.h"
#include "services/extractor/descriptor/geometry/pose_align.h"
#include "services/extractor/descriptor/mesh/reader.h"
#include "services/extractor/descriptor/record/poses.h"
#include "tests/services/extractor/descriptor/render/render_test_util.h"
#include "tests/testing/shared_data.h"

namespace radish {
namespace {

using testing::VaryingGray;

// Each view of `views` rendered on its own (no opposite to pair it with).
std::vector<float> EachAlone(const Mesh& mesh, std::span<const float> gray,
                             int width, std::span<const ViewCamera> views) {
  CpuRasterizer alone;
  std::vector<float> out, image;
  for (const ViewCamera& view : views) {
    EXPECT_TRUE(alone
                    .Render(mesh, gray, width,
                            std::span<const ViewCamera>(&view, 1), &image)
                    .ok());
    out.insert(out.end(), image.begin(), image.end());
  }
  return out;
}

// Renders `views` in one call and expects every pixel of every view to equal
// EachAlone's; returns the number of pixels drawn, so callers can check the
// mesh was seen at all.
int ExpectPairedEqualsAlone(const Mesh& mesh, std::span<const float> gray,
                            int width, std::span<const ViewCamera> views,
                            const std::string& what) {
  CpuRasterizer together;
  std::vector<float> images;
  EXPECT_TRUE(together.Render(mesh, gray, width, views, &images).ok());
  const std::vector<float> expected = EachAlone(mesh, gray, width, views);
  EXPECT_EQ(images.size(), expected.size());
  const size_t pixels = static_cast<size_t>(width) * width;
  int drawn = 0;
  for (size_t v = 0; v < views.size() && images.size() == expected.size();
       ++v) {
    int differing = 0;
    for (size_t p = v * pixels; p < (v + 1) * pixels; ++p) {
      differing += images[p] != expected[p];
      drawn += expected[p] != 0;
    }
    EXPECT_EQ(differing, 0) << what << ", view " << v << " of " << views.size()
                            << ", width " << width;
  }
  return drawn;
}

std::span<const ViewCamera> TwentySixViews() {
  return StandardAndOppositeViews();
}

// `count` random triangles with vertices inside the ball of radius 0.95.
Mesh RandomTriangles(int count, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> coordinate(-0.55, 0.55);
  Mesh mesh;
  for (int t = 0; t < count; ++t) {
    for (int k = 0; k < 3; ++k) {
      mesh.vertices.push_back(
          {coordinate(rng), coordinate(rng), coordinate(rng)});
    }
    const uint32_t first = static_cast<uint32_t>(3 * t);
    mesh.triangles.push_back({first, first + 1, first + 2});
  }
  return mesh;
}

TEST(CpuRasterizerPairs, RandomTrianglesMatchEachViewAlone) {
  for (uint32_t seed : {1u, 2u, 3u}) {
    const Mesh mesh = RandomTriangles(400, seed);
    const std::vector<float> gray = VaryingGray(mesh);
    for (int width : {256, 64, 100}) {
      EXPECT_GT(ExpectPairedEqualsAlone(mesh, gray, width, TwentySixViews(),
                                        "seed " + std::to_string(seed)),
                0);
    }
  }
}

// A closed box of quads whose vertices project onto pixel centres in the
// axis views at width 64: edges along rows and columns pass through
// centres, so the top-left rule decides which side takes them, and it decides
// the other way in the mirrored view.
Mesh BoxOnPixelCentres(int width) {
  auto centre = [width](int c) { return (2.0 * c + 1) / width - 1; };
  const int lo = width / 4, hi = 3 * width / 4 - 1, steps = 6;
  Mesh mesh;
  // Six faces, each a steps x steps grid of quads.
  for (int axis = 0; axis < 3; ++axis) {
    for (int side : {lo, hi}) {
      const uint32_t base = static_cast<uint32_t>(mesh.vertices.size());
      for (int i = 0; i <= steps; ++i) {
        for (int j = 0; j <= steps; ++j) {
          double p[3];
          p[axis] = centre(side);
          p[(axis + 1) % 3] = centre(lo + (hi - lo) * i / steps);
          p[(axis + 2) % 3] = centre(lo + (hi - lo) * j / steps);
          mesh.vertices.push_back({p[0], p[1], p[2]});
        }
      }
      for (int i = 0; i < steps; ++i) {
        for (int j = 0; j < steps; ++j) {
          const uint32_t a = base + i * (steps + 1) + j;
          const uint32_t b = a + 1, c = a + steps + 1, d = c + 1;
          mesh.triangles.push_back({a, b, d});
          mesh.triangles.push_back({a, d, c});
        }
      }
    }
  }
  return mesh;
}

TEST(CpuRasterizerPairs, VerticesOnPixelCentresMatchEachViewAlone) {
  constexpr int kWidth = 64;
  const Mesh mesh = BoxOnPixelCentres(kWidth);
  const std::vector<float> gray = VaryingGray(mesh);
  EXPECT_GT(ExpectPairedEqualsAlone(mesh, gray, kWidth, TwentySixViews(),
                                    "box on pixel centres"),
            0);
}

TEST(CpuRasterizerPairs, ViewsTooWideForSimdMatchEachViewAlone) {
  // Over 1,280 pixels across: the scalar path draws each view alone.
  const Mesh mesh = RandomTriangles(60, 7);
  const std::vector<float> gray = VaryingGray(mesh);
  const std::span<const ViewCamera> all = TwentySixViews();
  const std::vector<ViewCamera> views = {all[0], all[kViewCount]};
  EXPECT_GT(ExpectPairedEqualsAlone(mesh, gray, 2048, views, "wide"), 0);
}

TEST(CpuRasterizerPairs, OppositeListedFirstMatchesEachViewAlone) {
  // The opposite view before its front, and a view with no opposite.
  const std::span<const ViewCamera> all = TwentySixViews();
  const std::vector<ViewCamera> views = {all[kViewCount + 4], all[2], all[4],
                                         all[kViewCount + 2], all[7]};
  const Mesh mesh = RandomTriangles(300, 11);
  const std::vector<float> gray = VaryingGray(mesh);
  EXPECT_GT(
      ExpectPairedEqualsAlone(mesh, gray, 128, views, "opposite listed first"),
      0);
}

// Every 15th model of the dev set (20 meshes of every size the set has),
// prepared as Describe does: into the unit ball, then into the cpca frame.
std::vector<Mesh> DevSetMeshes(const std::string& dir,
                               std::vector<std::string>* names) {
  const std::vector<std::string> models = testing::ShapesDevModels(dir);
  std::vector<Mesh> meshes;
  for (size_t i = 0; i < models.size(); i += 15) {
    absl::StatusOr<Mesh> mesh =
        ReadMeshFile(dir + "/meshes/" + models[i] + ".obj");
    EXPECT_TRUE(mesh.ok()) << mesh.status();
    if (!mesh.ok()) continue;
    std::vector<Vec3> points;
    for (uint32_t v : ReferencedVertices(*mesh)) {
      points.push_back(mesh->vertices[v]);
    }
    const Ball ball = MinEnclosingBall(points);
    TranslateAndScale(ball.center, 1.0 / ball.radius, *mesh);
    Rotate(ComputeAlignment(*mesh, Alignment::kCpca), *mesh);
    meshes.push_back(*std::move(mesh));
    names->push_back(models[i]);
  }
  return meshes;
}

TEST(CpuRasterizerPairs, DevSetMeshesMatchEachViewAlone) {
  RADISH_REQUIRE_SHARED_DATA(dir);
  std::vector<std::string> names;
  const std::vector<Mesh> meshes = DevSetMeshes(dir, &names);
  for (size_t i = 0; i < meshes.size(); ++i) {
    const std::vector<float> gray = VertexGray(meshes[i], 2, 0.25);
    EXPECT_GT(ExpectPairedEqualsAlone(meshes[i], gray, 256, TwentySixViews(),
                                      names[i]),
              0);
  }
}

using PixelLoop = CpuRasterizer::PixelLoop;

// Renders `views` in one call with the AVX2 loop (where the CPU has it, else
// SSE2) and with the SSE2 loop, and expects every pixel to equal the scalar
// loop's, which draws each view alone; returns the number of pixels drawn.
int ExpectLoopsAgree(const Mesh& mesh, std::span<const float> gray, int width,
                     std::span<const ViewCamera> views,
                     const std::string& what) {
  std::vector<float> expected;
  EXPECT_TRUE(CpuRasterizer(PixelLoop::kScalar)
                  .Render(mesh, gray, width, views, &expected)
                  .ok());
  for (PixelLoop loop : {PixelLoop::kAvx2, PixelLoop::kSse2}) {
    std::vector<float> images;
    EXPECT_TRUE(
        CpuRasterizer(loop).Render(mesh, gray, width, views, &images).ok());
    EXPECT_EQ(images.size(), expected.size());
    if (images.size() != expected.size()) continue;
    int differing = 0;
    for (size_t p = 0; p < images.size(); ++p) {
      differing += images[p] != expected[p];
    }
    EXPECT_EQ(differing, 0)
        << what << ", loop " << static_cast<int>(loop) << ", width " << width;
  }
  int drawn = 0;
  for (float v : expected) drawn += v != 0;
  return drawn;
}

TEST(CpuRasterizerLoops, RandomTrianglesMatchScalar) {
  for (uint32_t seed : {1u, 2u, 3u}) {
    const Mesh mesh = RandomTriangles(400, seed);
    const std::vector<float> gray = VaryingGray(mesh);
    // 120: a multiple of 8 but not of 16; 100: of 4 only, so SSE2 throughout.
    for (int width : {256, 64, 120, 100}) {
      EXPECT_GT(ExpectLoopsAgree(mesh, gray, width, TwentySixViews(),
                                 "seed " + std::to_string(seed)),
                0);
    }
  }
}

TEST(CpuRasterizerLoops, VerticesOnPixelCentresMatchScalar) {
  constexpr int kWidth = 64;
  const Mesh mesh = BoxOnPixelCentres(kWidth);
  const std::vector<float> gray = VaryingGray(mesh);
  EXPECT_GT(ExpectLoopsAgree(mesh, gray, kWidth, TwentySixViews(),
                             "box on pixel centres"),
            0);
}

TEST(CpuRasterizerLoops, WidestSimdSpansMatchScalar) {
  // The mesh spans 0.70 of the view's width: about 1,270 pixels at width
  // 1,800, just within the 1,280 of the SIMD loops, where their 32-bit edges
  // come nearest their bound; over it at 2,048, where every loop falls back to
  // the scalar one.
  const Mesh mesh = RandomTriangles(60, 7);
  const std::vector<float> gray = VaryingGray(mesh);
  const std::span<const ViewCamera> all = TwentySixViews();
  const std::vector<ViewCamera> views = {all[0], all[kViewCount]};
  for (int width : {1800, 2048}) {
    EXPECT_GT(ExpectLoopsAgree(mesh, gray, width, views, "wide"), 0);
  }
}

TEST(CpuRasterizerLoops, DevSetMeshesMatchScalar) {
  RADISH_REQUIRE_SHARED_DATA(dir);
  std::vector<std::string> names;
  const std::vector<Mesh> meshes = DevSetMeshes(dir, &names);
  for (size_t i = 0; i < meshes.size(); ++i) {
    const std::vector<float> gray = VertexGray(meshes[i], 2, 0.25);
    EXPECT_GT(
        ExpectLoopsAgree(meshes[i], gray, 256, TwentySixViews(), names[i]), 0);
  }
}

}  // namespace
}  // namespace radish
