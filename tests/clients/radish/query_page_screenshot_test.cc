// `radish query --html` in headless Chromium: the page's thumbnails really
// render, one filled grid cell per picture. Skips without Chromium.
#include <algorithm>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "services/extractor/descriptor/render/thumbnail.h"
#include "tests/clients/radish/query_page_fixture.h"
#include "tests/testing/headless_chromium.h"
#include "tests/testing/mesh_factory.h"
#include "tests/testing/png_decode.h"
#include "tests/testing/thumbnail_cells.h"

namespace radish::cli {
namespace {

// The cell finder itself, on a canvas made here: a drawn thumbnail counts,
// an empty one and an outline in the surface's colour do not.
TEST(FindThumbnailCells, CountsDrawnThumbnailsOnly) {
  testing::RgbImage canvas;
  canvas.width = 600;
  canvas.height = 200;
  canvas.rgb.assign(3 * canvas.width * canvas.height, 255);
  auto paint = [&](int r, int c, const uint8_t* rgb) {
    std::copy(rgb, rgb + 3, canvas.rgb.begin() + 3 * (r * canvas.width + c));
  };
  absl::StatusOr<ThumbnailImage> drawn =
      RenderThumbnail(testing::Icosphere(2), {.size = 128});
  ASSERT_TRUE(drawn.ok()) << drawn.status();
  const uint8_t blue[3] = {90, 120, 200};
  for (int r = 0; r < 128; ++r) {
    for (int c = 0; c < 128; ++c) {
      paint(20 + r, 20 + c, &drawn->rgb[3 * (r * 128 + c)]);
      paint(20 + r, 200 + c, &drawn->rgb[0]);  // its background alone
      if (r == 0 || r == 127 || c == 0 || c == 127)
        paint(20 + r, 400 + c, blue);
    }
  }
  const std::vector<testing::ThumbnailCell> cells =
      testing::FindThumbnailCells(canvas, 100);
  ASSERT_EQ(cells.size(), 3u);
  EXPECT_TRUE(cells[0].filled());
  EXPECT_EQ(cells[0].left, 20);
  EXPECT_EQ(cells[0].rows, 128);
  EXPECT_FALSE(cells[1].filled());  // nothing drawn in it
  EXPECT_FALSE(cells[2].filled());  // an outline, not a solid region
}

TEST(ScreenshotPage, AMissingPageIsNotFound) {
  absl::StatusOr<std::string> png =
      testing::ScreenshotPage("/usr/bin/chromium", "/nonexistent/page.html");
  EXPECT_EQ(png.status().code(), absl::StatusCode::kNotFound);
}

TEST_F(QueryPageTest, ThePageRendersItsThumbnailsInHeadlessChromium) {
  RADISH_REQUIRE_CHROMIUM(chromium);
  IngestShapes();
  fs::remove(MeshPath("cube.obj"));  // one hit without a picture
  const int k = 6;
  const QueryOptions options = Query(k);
  const CommandResult r = Run(&RunQuery, options, {MeshPath("brick.off")});
  ASSERT_EQ(r.code, 0) << r.out << r.err;

  absl::StatusOr<std::string> png =
      testing::ScreenshotPage(chromium, options.html, {.height = 900});
  ASSERT_TRUE(png.ok()) << png.status();
  // Kept to look at (the test's folder goes at the end).
  std::ofstream(fs::path(::testing::TempDir()) / "radish_query_page.png",
                std::ios::binary)
      << *png;
  absl::StatusOr<testing::RgbImage> shot = testing::DecodePngRgb(*png);
  ASSERT_TRUE(shot.ok()) << shot.status();
  ASSERT_EQ(shot->width, 1280);
  ASSERT_EQ(shot->height, 900);

  // The page shows thumbnails at 192 CSS pixels: each is one solid region,
  // partly lit surface. The query and the k - 1 hits with a file are; the
  // hit without one is a placeholder, not a thumbnail.
  const std::vector<testing::ThumbnailCell> cells =
      testing::FindThumbnailCells(*shot, 150);
  int filled = 0;
  for (const testing::ThumbnailCell& cell : cells) {
    EXPECT_NEAR(cell.rows, 192, 4);
    EXPECT_NEAR(cell.columns, 192, 4);
    if (cell.filled()) ++filled;
  }
  EXPECT_EQ(cells.size(), static_cast<size_t>(k));
  EXPECT_EQ(filled, k);  // the query and k - 1 drawn hits
}

}  // namespace
}  // namespace radish::cli
