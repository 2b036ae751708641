// Conventions every renderer must follow (spec §1.6, views.h), checked on the
// CPU rasteriser and the EGL renderer alike on meshes whose images are known
// by hand.
#include <cmath>
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "gtest/gtest.h"
#include "services/extractor/descriptor/render/renderer.h"
#include "services/extractor/descriptor/record/views.h"
#include "tests/services/extractor/descriptor/render/render_test_util.h"
#include "tests/testing/mesh_factory.h"

namespace radish {
namespace {

using ::radish::testing::AtWindow;
using ::radish::testing::AtWindowIn;
using ::radish::testing::Constant;
using ::radish::testing::CountCovered;
using ::radish::testing::FrontView;
using ::radish::testing::MakeRenderer;
using ::radish::testing::RenderOne;

class RendererConventionsTest : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    absl::StatusOr<std::unique_ptr<Renderer>> r = MakeRenderer(GetParam());
    if (!r.ok())
      GTEST_SKIP() << "no " << GetParam() << " renderer: " << r.status();
    renderer_ = std::move(*r);
  }

  // One view of `mesh`, or a failed test.
  std::vector<float> Render(const Mesh& mesh, const std::vector<float>& gray,
                            int width, const ViewCamera& view = FrontView()) {
    absl::StatusOr<std::vector<float>> image =
        RenderOne(*renderer_, mesh, gray, width, view);
    EXPECT_TRUE(image.ok()) << image.status();
    return image.ok() ? *image : std::vector<float>();
  }

  // Whether the rule for centres exactly on an edge is known: the CPU
  // rasteriser's, which llvmpipe shares. GL leaves it to the driver beyond
  // "shared edges are drawn once".
  bool KnownTieRule() const {
    return renderer_->Name() == "cpu" ||
           renderer_->Name().find("llvmpipe") != std::string::npos;
  }

  std::unique_ptr<Renderer> renderer_;
};

TEST_P(RendererConventionsTest, EmptyMeshGivesBackgroundForEveryView) {
  Mesh empty;
  std::vector<float> images(7, 1.0f);
  ASSERT_TRUE(renderer_->Render(empty, {}, 32, StandardViews(), &images).ok());
  ASSERT_EQ(images.size(), static_cast<size_t>(kViewCount) * 32 * 32);
  EXPECT_EQ(CountCovered(images), 0);

  ASSERT_TRUE(renderer_->Render(empty, {}, 32, {}, &images).ok());
  EXPECT_TRUE(images.empty());
}

TEST_P(RendererConventionsTest, BackgroundIsZeroOutsideTheSilhouette) {
  // Every vertex is on the sphere, so the silhouette lies inside the disk of
  // radius 0.5 and contains the disk of radius 0.5 cos(edge angle) > 0.49.
  const Mesh sphere = testing::Icosphere(3, 0.5);
  const int w = 64;
  std::vector<float> images;
  ASSERT_TRUE(
      renderer_
          ->Render(sphere, Constant(sphere, 1.0f), w, StandardViews(), &images)
          .ok());
  for (int v = 0; v < kViewCount; ++v) {
    for (int r = 0; r < w; ++r) {
      for (int c = 0; c < w; ++c) {
        const double sx = -1 + (2.0 * c + 1) / w, sy = 1 - (2.0 * r + 1) / w;
        const double radius = std::hypot(sx, sy);
        const float value = images[(static_cast<size_t>(v) * w + r) * w + c];
        if (radius > 0.5) {
          ASSERT_EQ(value, 0.0f) << ViewName(v) << " r=" << r << " c=" << c;
        } else if (radius < 0.48) {
          ASSERT_EQ(value, 1.0f) << ViewName(v) << " r=" << r << " c=" << c;
        }
      }
    }
  }
}

TEST_P(RendererConventionsTest, TriangleCoversExactlyTheCentresInsideIt) {
  // Window (1, 1), (15.5, 1), (1, 15.5): centres (c + .5, r + .5) are inside
  // iff c >= 1, r >= 1 and c + r <= 15, and none lies on an edge. Count:
  // 14 + 13 + ... + 1 = 105.
  const int w = 16;
  Mesh m;
  m.vertices = {AtWindow(1, 1, w), AtWindow(15.5, 1, w), AtWindow(1, 15.5, w)};
  m.triangles = {{0, 1, 2}};
  for (bool flip : {false, true}) {
    if (flip) m.triangles = {{0, 2, 1}};  // no culling: either winding
    const std::vector<float> image = Render(m, Constant(m, 0.5f), w);
    ASSERT_EQ(CountCovered(image), 105);
    for (int r = 0; r < w; ++r) {
      for (int c = 0; c < w; ++c) {
        const bool inside = c >= 1 && r >= 1 && c + r <= 15;
        EXPECT_EQ(image[r * w + c], inside ? 0.5f : 0.0f)
            << "r=" << r << " c=" << c;
      }
    }
  }
}

TEST_P(RendererConventionsTest, CentresOnEdgesFollowTheTopLeftRule) {
  // A square whose sides run through pixel centres (columns and rows 1 and
  // 5): a consistent rule keeps one of each pair of opposite sides, 16
  // pixels; the top-left rule (in image coordinates) keeps rows and columns
  // 1..4.
  const int w = 8;
  Mesh m;
  m.vertices = {AtWindow(1.5, 1.5, w), AtWindow(5.5, 1.5, w),
                AtWindow(5.5, 5.5, w), AtWindow(1.5, 5.5, w)};
  for (const std::vector<Triangle>& split :
       {std::vector<Triangle>{{0, 1, 2}, {0, 2, 3}},
        std::vector<Triangle>{{0, 1, 3}, {1, 2, 3}}}) {
    m.triangles = split;
    const std::vector<float> image = Render(m, Constant(m, 1.0f), w);
    EXPECT_EQ(CountCovered(image), 16);
    if (!KnownTieRule()) continue;
    for (int r = 0; r < w; ++r) {
      for (int c = 0; c < w; ++c) {
        const bool inside = r >= 1 && r <= 4 && c >= 1 && c <= 4;
        EXPECT_EQ(image[r * w + c] != 0, inside) << "r=" << r << " c=" << c;
      }
    }
  }
}

// Partitions of the whole view square [-1, 1]^2 into triangles with
// vertices on half-pixel positions, so that many edges and vertices fall
// exactly on pixel centres.
std::vector<Mesh> SquarePartitions(int w) {
  std::vector<Mesh> partitions;
  const double e = w;
  {  // both diagonals: centres (c + .5, c + .5) lie on the first
    Mesh m;
    m.vertices = {AtWindow(0, 0, w), AtWindow(e, 0, w), AtWindow(e, e, w),
                  AtWindow(0, e, w)};
    m.triangles = {{0, 1, 2}, {0, 2, 3}};
    partitions.push_back(m);
    m.triangles = {{0, 1, 3}, {1, 2, 3}};
    partitions.push_back(m);
  }
  {  // a fan around a vertex on a pixel centre, edges through centres
    Mesh m;
    const double h = w / 2 + 0.5;
    m.vertices = {
        AtWindow(h, h, w),     AtWindow(0, 0, w),     AtWindow(e / 2, 0, w),
        AtWindow(e, 0, w),     AtWindow(e, e / 2, w), AtWindow(e, e, w),
        AtWindow(e / 2, e, w), AtWindow(0, e, w),     AtWindow(0, e / 2, w)};
    for (uint32_t i = 1; i <= 8; ++i) {
      m.triangles.push_back({0, i, i % 8 + 1});
    }
    partitions.push_back(m);
  }
  std::mt19937 rng(7);
  for (int trial = 0; trial < 3; ++trial) {  // jittered grids
    const int n = 4;
    const double cell = e / n;
    Mesh m;
    std::uniform_int_distribution<int> jitter(-1, 1);
    for (int j = 0; j <= n; ++j) {
      for (int i = 0; i <= n; ++i) {
        double x = i * cell, y = j * cell;
        if (i > 0 && i < n) x += 0.5 * jitter(rng);
        if (j > 0 && j < n) y += 0.5 * jitter(rng);
        m.vertices.push_back(AtWindow(x, y, w));
      }
    }
    std::bernoulli_distribution diagonal(0.5);
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        const uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
        if (diagonal(rng)) {
          m.triangles.push_back({a, b, d});
          m.triangles.push_back({a, d, c});
        } else {
          m.triangles.push_back({a, b, c});
          m.triangles.push_back({b, d, c});
        }
      }
    }
    partitions.push_back(m);
  }
  return partitions;
}

TEST_P(RendererConventionsTest, SharedEdgesAreDrawnExactlyOnce) {
  const int w = 16;
  int partition = 0;
  for (const Mesh& whole : SquarePartitions(w)) {
    SCOPED_TRACE("partition " + std::to_string(partition++));
    // Each triangle alone, so that a pixel drawn twice shows as such.
    std::vector<int> times(w * w, 0);
    for (const Triangle& t : whole.triangles) {
      Mesh one = whole;
      one.triangles = {t};
      const std::vector<float> image = Render(one, Constant(one, 1.0f), w);
      ASSERT_EQ(image.size(), static_cast<size_t>(w * w));
      for (int i = 0; i < w * w; ++i) times[i] += image[i] != 0;
    }
    for (int i = 0; i < w * w; ++i) {
      EXPECT_EQ(times[i], 1) << "r=" << i / w << " c=" << i % w;
    }
    // Together they leave no gap either.
    EXPECT_EQ(CountCovered(Render(whole, Constant(whole, 1.0f), w)), w * w);
  }
}

// Two overlapping triangles A (window (2, 2), (14, 2), (2, 14)) and B
// (window (4, 4), (15, 4), (4, 15)) at the given depths along toward_camera.
// Pixel (5, 5) is in both, pixel (12, 5) in B alone.
Mesh OverlappingPair(const ViewCamera& view, int w, double depth_a,
                     double depth_b, bool a_first) {
  Mesh m;
  m.vertices = {
      AtWindowIn(view, 2, 2, w, depth_a),  AtWindowIn(view, 14, 2, w, depth_a),
      AtWindowIn(view, 2, 14, w, depth_a), AtWindowIn(view, 4, 4, w, depth_b),
      AtWindowIn(view, 15, 4, w, depth_b), AtWindowIn(view, 4, 15, w, depth_b)};
  m.triangles = {{0, 1, 2}, {3, 4, 5}};
  if (!a_first) std::swap(m.triangles[0], m.triangles[1]);
  return m;
}

TEST_P(RendererConventionsTest, NearerSurfaceWinsInEitherDrawOrder) {
  const int w = 16;
  const std::vector<float> gray = {0.25f, 0.25f, 0.25f, 0.75f, 0.75f, 0.75f};
  for (int v = 0; v < kViewCount; ++v) {
    for (bool a_first : {true, false}) {
      SCOPED_TRACE(ViewName(v) + (a_first ? " A first" : " B first"));
      const ViewCamera& view = StandardViews()[v];
      // Nearer = larger Dot(p, toward_camera).
      const std::vector<float> a_near =
          Render(OverlappingPair(view, w, 0.5, -0.5, a_first), gray, w, view);
      EXPECT_EQ(a_near[5 * w + 5], 0.25f);
      EXPECT_EQ(a_near[12 * w + 5], 0.75f);
      const std::vector<float> b_near =
          Render(OverlappingPair(view, w, -0.5, 0.5, a_first), gray, w, view);
      EXPECT_EQ(b_near[5 * w + 5], 0.75f);
    }
  }
}

TEST_P(RendererConventionsTest, FirstDrawnWinsAtEqualDepth) {
  // In the front view the depths are exactly equal (z = 0.3 everywhere), so
  // the depth test "less" keeps the first triangle drawn.
  const int w = 16;
  const std::vector<float> gray = {0.25f, 0.25f, 0.25f, 0.75f, 0.75f, 0.75f};
  EXPECT_EQ(Render(OverlappingPair(FrontView(), w, 0.3, 0.3, true), gray,
                   w)[5 * w + 5],
            0.25f);
  EXPECT_EQ(Render(OverlappingPair(FrontView(), w, 0.3, 0.3, false), gray,
                   w)[5 * w + 5],
            0.75f);
}

// A small tetrahedron around `p`: seen as a blob from any direction.
Mesh TetrahedronAt(const Vec3& p, double radius = 0.08) {
  Mesh m;
  m.vertices = {p + radius * Vec3{1, 1, 1}, p + radius * Vec3{1, -1, -1},
                p + radius * Vec3{-1, 1, -1}, p + radius * Vec3{-1, -1, 1}};
  m.triangles = {{0, 1, 2}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}};
  return m;
}

TEST_P(RendererConventionsTest, ViewsSeeTheWorldAsSpecified) {
  const int w = 64;
  const int middle = w / 2, near_quarter = w / 4, far_quarter = 3 * w / 4;
  struct Case {
    int view;
    Vec3 point;
    int row, column;  // where the point must appear
    const char* what;
  };
  const Case cases[] = {
      {6, {0.5, 0, 0}, middle, far_quarter, "(0,0,1): +x is right"},
      {6, {0, 0.5, 0}, near_quarter, middle, "(0,0,1): +y is up"},
      {5, {0, 0, -0.5}, near_quarter, middle, "(0,1,0): -z is up"},
      {5, {0.5, 0, 0}, middle, far_quarter, "(0,1,0): +x is right"},
      {4, {0, 0, -0.5}, middle, far_quarter, "(1,0,0): -z is right"},
      {4, {0, 0.5, 0}, near_quarter, middle, "(1,0,0): +y is up"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    const Mesh m = TetrahedronAt(c.point);
    const std::vector<float> image =
        Render(m, Constant(m, 1.0f), w, StandardViews()[c.view]);
    EXPECT_EQ(image[c.row * w + c.column], 1.0f);
    // Not mirrored.
    EXPECT_EQ(image[(w - 1 - c.row) * w + (w - 1 - c.column)], 0.0f);
  }
  // Every view agrees with its basis: right is right, up is up.
  for (int v = 0; v < kViewCount; ++v) {
    SCOPED_TRACE(ViewName(v));
    const ViewCamera& view = StandardViews()[v];
    const Mesh right = TetrahedronAt(0.5 * view.right);
    EXPECT_EQ(
        Render(right, Constant(right, 1.0f), w, view)[middle * w + far_quarter],
        1.0f);
    const Mesh up = TetrahedronAt(0.5 * view.up);
    EXPECT_EQ(
        Render(up, Constant(up, 1.0f), w, view)[near_quarter * w + middle],
        1.0f);
  }
}

TEST_P(RendererConventionsTest, GrayAtAVertexOnAPixelCentreIsItsOwn) {
  // A grid of vertices on pixel centres 3 pixels apart, random grays and
  // depths: the pixel under each inner vertex shows that vertex's gray.
  const int w = 32, n = 10;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> gray01(0.1, 1.0), depth(-0.3, 0.3);
  Mesh m;
  std::vector<float> gray;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      m.vertices.push_back(AtWindow(3 * i + 1.5, 3 * j + 1.5, w, depth(rng)));
      gray.push_back(static_cast<float>(gray01(rng)));
    }
  }
  for (int j = 0; j + 1 < n; ++j) {
    for (int i = 0; i + 1 < n; ++i) {
      const uint32_t a = j * n + i, b = a + 1, c = a + n, d = c + 1;
      if ((i + j) % 2 == 0) {
        m.triangles.push_back({a, b, d});
        m.triangles.push_back({a, d, c});
      } else {
        m.triangles.push_back({a, b, c});
        m.triangles.push_back({b, d, c});
      }
    }
  }
  const std::vector<float> image = Render(m, gray, w);
  for (int j = 1; j + 1 < n; ++j) {
    for (int i = 1; i + 1 < n; ++i) {
      // Float interpolation: a few ulp of values up to ~10.
      EXPECT_NEAR(image[(3 * j + 1) * w + (3 * i + 1)], gray[j * n + i], 1e-5)
          << "vertex " << i << "," << j;
    }
  }
}

TEST_P(RendererConventionsTest, InteriorPixelsInterpolateBarycentrically) {
  const int w = 64;
  const double px[3] = {3.3, 60.2, 20.9}, py[3] = {5.1, 10.7, 58.4};
  const float gray[3] = {0.1f, 0.5f, 0.9f};
  Mesh m;
  for (int k = 0; k < 3; ++k) {
    m.vertices.push_back(AtWindow(px[k], py[k], w, 0.1 * k));
  }
  m.triangles = {{0, 1, 2}};
  const std::vector<float> image =
      Render(m, std::vector<float>(gray, gray + 3), w);
  const double det =
      (px[1] - px[0]) * (py[2] - py[0]) - (px[2] - px[0]) * (py[1] - py[0]);
  int checked = 0;
  for (int r = 0; r < w; ++r) {
    for (int c = 0; c < w; ++c) {
      const double x = c + 0.5, y = r + 0.5;
      const double b1 =
          ((x - px[0]) * (py[2] - py[0]) - (px[2] - px[0]) * (y - py[0])) / det;
      const double b2 =
          ((px[1] - px[0]) * (y - py[0]) - (x - px[0]) * (py[1] - py[0])) / det;
      const double b0 = 1 - b1 - b2;
      const double margin = 1e-3;  // far more than 1/256 pixel
      const float value = image[r * w + c];
      if (b0 > margin && b1 > margin && b2 > margin) {
        EXPECT_NEAR(value, b0 * gray[0] + b1 * gray[1] + b2 * gray[2], 1e-5)
            << "r=" << r << " c=" << c;
        ++checked;
      } else if (b0 < -margin || b1 < -margin || b2 < -margin) {
        EXPECT_EQ(value, 0.0f) << "r=" << r << " c=" << c;
      }
    }
  }
  EXPECT_GT(checked, 1000);
}

TEST_P(RendererConventionsTest, ViewsAreLaidOutViewMajor) {
  const Mesh blob = testing::AsymmetricBlob(2);
  Mesh m = blob;
  testing::FitInBall(m);
  const std::vector<float> gray = testing::VaryingGray(m);
  const int w = 32;
  const ViewCamera views[] = {StandardViews()[0], StandardViews()[8]};
  std::vector<float> both;
  ASSERT_TRUE(renderer_->Render(m, gray, w, views, &both).ok());
  ASSERT_EQ(both.size(), 2u * w * w);
  const std::vector<float> first = Render(m, gray, w, views[0]);
  const std::vector<float> second = Render(m, gray, w, views[1]);
  EXPECT_TRUE(std::equal(first.begin(), first.end(), both.begin()));
  EXPECT_TRUE(std::equal(second.begin(), second.end(), both.begin() + w * w));
}

TEST_P(RendererConventionsTest, ChangingWidthGivesTheSameImagesAsFresh) {
  Mesh m = testing::Torus(0.7, 0.3, 24, 12);
  testing::FitInBall(m);
  const std::vector<float> gray = testing::VaryingGray(m);
  std::vector<std::vector<float>> first;
  for (int w : {32, 64, 30, 32}) {
    std::vector<float> images;
    ASSERT_TRUE(renderer_->Render(m, gray, w, StandardViews(), &images).ok());
    first.push_back(images);
  }
  EXPECT_EQ(first[0], first[3]);
  absl::StatusOr<std::unique_ptr<Renderer>> fresh = MakeRenderer(GetParam());
  ASSERT_TRUE(fresh.ok());
  std::vector<float> images;
  ASSERT_TRUE((*fresh)->Render(m, gray, 64, StandardViews(), &images).ok());
  EXPECT_EQ(images, first[1]);
}

TEST_P(RendererConventionsTest, RejectsInconsistentInput) {
  Mesh m = testing::Box({0.3, 0.3, 0.3});
  std::vector<float> images;
  std::vector<float> gray = Constant(m, 1.0f);
  gray.pop_back();
  EXPECT_EQ(renderer_->Render(m, gray, 16, StandardViews(), &images).code(),
            absl::StatusCode::kInvalidArgument);
  gray = Constant(m, 1.0f);
  EXPECT_EQ(renderer_->Render(m, gray, 0, StandardViews(), &images).code(),
            absl::StatusCode::kInvalidArgument);
  m.triangles.push_back({0, 1, 8});
  const absl::Status bad_index =
      renderer_->Render(m, gray, 16, StandardViews(), &images);
  EXPECT_EQ(bad_index.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(bad_index.message(), "triangle 12 refers to vertex 8 of 8");
}

INSTANTIATE_TEST_SUITE_P(Renderers, RendererConventionsTest,
                         ::testing::Values("cpu", "egl"),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           return info.param;
                         });

}  // namespace
}  // namespace radish
