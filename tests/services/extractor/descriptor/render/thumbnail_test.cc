// The shaded thumbnail (thumbnail.h): where the mesh lands, how its faces are
// lit, what it refuses, and that it is the same picture every time.
#include "services/extractor/descriptor/render/thumbnail.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/testing/mesh_factory.h"
#include "tests/testing/png_decode.h"

namespace radish {
namespace {

using ::testing::HasSubstr;

std::array<uint8_t, 3> BackgroundBytes() {
  std::array<uint8_t, 3> b;
  for (int k = 0; k < 3; ++k) {
    b[k] = static_cast<uint8_t>(std::lround(kThumbnailBackground[k] * 255));
  }
  return b;
}

const uint8_t* PixelAt(const ThumbnailImage& image, int row, int column) {
  return image.rgb.data() +
         (static_cast<size_t>(row) * image.size + column) * 3;
}

bool IsBackground(const uint8_t* p) {
  const std::array<uint8_t, 3> b = BackgroundBytes();
  return p[0] == b[0] && p[1] == b[1] && p[2] == b[2];
}

double Luminance(const uint8_t* p) {
  return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
}

// The pixel where point p of the mesh, after normalisation, lands.
std::pair<int, int> PixelOf(const Vec3& normalised, const ThumbnailOptions& o) {
  const ViewCamera camera = ThumbnailCamera(o);
  const Vec3 p = kThumbnailBallOnScreen * normalised;
  const double half = o.size / 2.0;
  const double column = (Dot(p, camera.right) + 1) * half;
  const double row = (1 - Dot(p, camera.up)) * half;
  return {static_cast<int>(row), static_cast<int>(column)};
}

ThumbnailImage RenderOrDie(Mesh mesh, const ThumbnailOptions& options = {}) {
  absl::StatusOr<ThumbnailImage> image =
      RenderThumbnail(std::move(mesh), options);
  EXPECT_TRUE(image.ok()) << image.status();
  return image.ok() ? *std::move(image) : ThumbnailImage{};
}

TEST(ThumbnailCamera, IsARightHandedFrameLookingDown) {
  const ViewCamera c = ThumbnailCamera({});
  EXPECT_NEAR(Norm(c.right), 1, 1e-12);
  EXPECT_NEAR(Norm(c.up), 1, 1e-12);
  EXPECT_NEAR(Dot(c.right, c.up), 0, 1e-12);
  const Vec3 z = Cross(c.right, c.up);
  EXPECT_NEAR(Norm(z - c.toward_camera), 0, 1e-12);
  // Above the model (elevation 25 degrees), to the +x side of +z.
  EXPECT_NEAR(c.toward_camera.y, std::sin(25 * std::numbers::pi / 180), 1e-12);
  EXPECT_GT(c.toward_camera.x, 0);
  EXPECT_GT(c.toward_camera.z, c.toward_camera.x);
  EXPECT_EQ(c.right.y, 0);  // the horizon stays level
}

TEST(RenderThumbnail, CubeIsCentredWithBackgroundAround) {
  const ThumbnailOptions options;
  const ThumbnailImage image = RenderOrDie(testing::Box({1, 1, 1}), options);
  ASSERT_EQ(image.size, kDefaultThumbnailSize);
  double sum_r = 0, sum_c = 0, count = 0;
  for (int r = 0; r < image.size; ++r) {
    for (int c = 0; c < image.size; ++c) {
      if (IsBackground(PixelAt(image, r, c))) continue;
      sum_r += r + 0.5;
      sum_c += c + 0.5;
      ++count;
    }
  }
  ASSERT_GT(count, 0);
  // A cube's outline is centrally symmetric about its centre's image.
  EXPECT_NEAR(sum_r / count, image.size / 2.0, 0.5);
  EXPECT_NEAR(sum_c / count, image.size / 2.0, 0.5);
  // The outline stays inside the ball's disc: the border is background.
  const double limit = kThumbnailBallOnScreen * image.size / 2 + 1;
  for (int r = 0; r < image.size; ++r) {
    for (int c = 0; c < image.size; ++c) {
      const double dr = r + 0.5 - image.size / 2.0;
      const double dc = c + 0.5 - image.size / 2.0;
      if (dr * dr + dc * dc > limit * limit) {
        ASSERT_TRUE(IsBackground(PixelAt(image, r, c)))
            << "pixel " << r << "," << c;
      }
    }
  }
}

TEST(RenderThumbnail, TopThenLeftThenRightFaceByLight) {
  // Seen from above and the +x side of +z, +y is on top, +z on the left and
  // +x on the right; the key light comes from the upper left.
  const ThumbnailOptions options;
  const ThumbnailImage image = RenderOrDie(testing::Box({1, 1, 1}), options);
  const double s = 1 / std::sqrt(3.0);  // a face centre, normalised
  const auto [tr, tc] = PixelOf({0, s, 0}, options);
  const auto [lr, lc] = PixelOf({0, 0, s}, options);
  const auto [rr, rc] = PixelOf({s, 0, 0}, options);
  EXPECT_LT(lc, image.size / 2);
  EXPECT_GT(rc, image.size / 2);
  EXPECT_LT(tr, image.size / 2);
  const double top = Luminance(PixelAt(image, tr, tc));
  const double left = Luminance(PixelAt(image, lr, lc));
  const double right = Luminance(PixelAt(image, rr, rc));
  EXPECT_GT(top, left + 20);
  EXPECT_GT(left, right + 20);
  // Even the unlit face is lit by the ambient and the fill, not black.
  EXPECT_GT(right, 40);
  for (auto [r, c] : {std::pair{tr, tc}, {lr, lc}, {rr, rc}}) {
    EXPECT_FALSE(IsBackground(PixelAt(image, r, c)));
  }
  // A flat face is one colour: its centre and a point near it agree.
  EXPECT_EQ(Luminance(PixelAt(image, tr, tc)),
            Luminance(PixelAt(image, tr + 3, tc + 3)));
}

TEST(RenderThumbnail, EitherWindingIsLitTheSame) {
  Mesh cube = testing::Box({1, 1, 1});
  Mesh flipped = cube;
  for (Triangle& t : flipped.triangles) std::swap(t[1], t[2]);
  EXPECT_EQ(RenderOrDie(cube).rgb, RenderOrDie(flipped).rgb);
}

TEST(RenderThumbnail, SameImageTwice) {
  const Mesh blob = testing::AsymmetricBlob();
  const ThumbnailImage a = RenderOrDie(blob);
  const ThumbnailImage b = RenderOrDie(blob);
  EXPECT_EQ(a.rgb, b.rgb);
  absl::StatusOr<std::string> png_a = RenderThumbnailPng(blob, {});
  absl::StatusOr<std::string> png_b = RenderThumbnailPng(blob, {});
  ASSERT_TRUE(png_a.ok() && png_b.ok());
  EXPECT_EQ(*png_a, *png_b);
}

TEST(RenderThumbnail, ScaleAndPlaceDoNotMatter) {
  // Normalised into the unit ball first, so only rounding may differ.
  const Mesh blob = testing::AsymmetricBlob();
  Mesh moved = blob;
  TranslateAndScale({-4, 2.5, 9}, 13.0, moved);
  const ThumbnailImage a = RenderOrDie(blob);
  const ThumbnailImage b = RenderOrDie(moved);
  ASSERT_EQ(a.rgb.size(), b.rgb.size());
  double total = 0;
  for (size_t i = 0; i < a.rgb.size(); ++i) {
    total += std::abs(int{a.rgb[i]} - int{b.rgb[i]});
  }
  EXPECT_LT(total / a.rgb.size(), 0.5);
}

TEST(RenderThumbnail, SizeIsHonouredInThePng) {
  for (int size : {kMinThumbnailSize, 100, 257, kDefaultThumbnailSize}) {
    ThumbnailOptions options;
    options.size = size;
    absl::StatusOr<std::string> png =
        RenderThumbnailPng(testing::Icosphere(2), options);
    ASSERT_TRUE(png.ok()) << png.status();
    absl::StatusOr<testing::RgbImage> decoded = testing::DecodePngRgb(*png);
    ASSERT_TRUE(decoded.ok()) << decoded.status();
    EXPECT_EQ(decoded->width, size);
    EXPECT_EQ(decoded->height, size);
    // The sphere's centre is drawn; the corner is background.
    EXPECT_FALSE(IsBackground(decoded->At(size / 2, size / 2)));
    EXPECT_TRUE(IsBackground(decoded->At(0, 0)));
  }
}

TEST(RenderThumbnail, EdgesAreAntiAliased) {
  // With 2 x 2 samples a pixel on the outline mixes surface and background:
  // some pixels are neither.
  const ThumbnailImage image = RenderOrDie(testing::Icosphere(3));
  const ThumbnailImage sharp =
      RenderOrDie(testing::Icosphere(3), {.supersample = 1});
  auto distinct_colours = [](const ThumbnailImage& im) {
    std::vector<bool> seen(1 << 24);
    int n = 0;
    for (size_t i = 0; i < im.rgb.size(); i += 3) {
      const int key = im.rgb[i] << 16 | im.rgb[i + 1] << 8 | im.rgb[i + 2];
      if (!seen[key]) ++n;
      seen[key] = true;
    }
    return n;
  };
  EXPECT_GT(distinct_colours(image), distinct_colours(sharp));
}

TEST(RenderThumbnail, RefusesSizesOutOfRange) {
  for (int size : {0, kMinThumbnailSize - 1, kMaxThumbnailSize + 1}) {
    absl::StatusOr<ThumbnailImage> image =
        RenderThumbnail(testing::Icosphere(1), {.size = size});
    ASSERT_FALSE(image.ok());
    EXPECT_EQ(image.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(image.status().message(), HasSubstr("thumbnail size"));
  }
  absl::StatusOr<ThumbnailImage> image =
      RenderThumbnail(testing::Icosphere(1), {.supersample = 0});
  EXPECT_EQ(image.status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(RenderThumbnail, RefusesEmptyAndDegenerateMeshes) {
  Mesh point;
  point.vertices = {{1, 2, 3}, {1, 2, 3}, {1, 2, 3}};
  point.triangles = {{0, 1, 2}};
  Mesh missing = testing::Box({1, 1, 1});
  missing.triangles[4][1] = 99;
  Mesh nan = testing::Box({1, 1, 1});
  nan.vertices[0].x = std::numeric_limits<double>::quiet_NaN();
  const std::pair<Mesh, std::string> cases[] = {
      {Mesh{}, "no faces"},
      {point, "zero radius"},
      {missing, "triangle 4 refers to vertex 99"},
      {nan, "NaN"}};
  for (const auto& [mesh, why] : cases) {
    absl::StatusOr<ThumbnailImage> image = RenderThumbnail(mesh, {});
    ASSERT_FALSE(image.ok()) << why;
    EXPECT_EQ(image.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(image.status().message(), HasSubstr(why));
  }
}

}  // namespace
}  // namespace radish
