// `radish eval --html` against the real services, in process: the worst
// queries' thumbnails are the stored files drawn by the extractor, and the
// page renders them in headless Chromium (skipped without Chromium).
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/clients/radish/query_page_fixture.h"
#include "tests/testing/headless_chromium.h"
#include "tests/testing/png_decode.h"
#include "tests/testing/thumbnail_cells.h"

namespace radish::cli {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

constexpr char kPngUri[] = "data:image/png;base64,";

class EvalPageTest : public QueryPageTest {
 protected:
  // Three classes of two of the six shapes IngestShapes stores.
  EvalOptions Eval(int worst) const {
    const fs::path cla = root_ / "shapes.cla";
    std::ofstream(cla) << "PSB 1\n3 6\n"
                          "round 0 2\nsphere\nblob\n"
                          "box 0 2\nbrick\ncube\n"
                          "torus 0 2\nring\ndonut\n";
    EvalOptions o;
    o.common = common_;
    o.cla = cla.string();
    o.html = (root_ / "report.html").string();
    o.worst = worst;
    return o;
  }
};

TEST_F(EvalPageTest, TheWorstQueriesShowTheirStoredFilesAsThumbnails) {
  IngestShapes();
  const EvalOptions options = Eval(2);
  const CommandResult r = Run(&RunEval, options, {});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const std::string page = ReadText(options.html);
  // Two worst queries with their top hits: every one of the six models is
  // drawn from its file at most once, so at least the two queries are
  // there, and no picture is missing.
  EXPECT_GE(Count(page, kPngUri), 2);
  EXPECT_LE(Count(page, kPngUri), 2 * 6);
  EXPECT_THAT(page, Not(HasSubstr("no thumbnail")));

  // A stored file that is gone gives its placeholder, with the reason, and
  // the page is still written.
  for (const char* name : {"sphere.obj", "brick.off", "cube.obj", "ring.stl",
                           "donut.obj", "blob.obj"}) {
    fs::remove(MeshPath(name));
  }
  const CommandResult again = Run(&RunEval, options, {});
  ASSERT_EQ(again.code, 0) << again.out << again.err;
  const std::string without = ReadText(options.html);
  EXPECT_EQ(Count(without, kPngUri), 0);
  EXPECT_THAT(without, HasSubstr("no thumbnail"));
}

TEST_F(EvalPageTest, DistancesFromAFileGetNoThumbnailsAndSayWhy) {
  IngestShapes();
  EvalOptions options = Eval(2);
  options.matrix = (root_ / "radish.f32").string();
  ASSERT_EQ(Run(&RunEval, options, {}).code, 0);
  options.from_matrix = options.matrix;
  options.matrix.clear();
  const CommandResult r = Run(&RunEval, options, {});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const std::string page = ReadText(options.html);
  EXPECT_EQ(Count(page, kPngUri), 0);
  EXPECT_THAT(page, HasSubstr("--from_matrix"));
}

TEST_F(EvalPageTest, ThePageRendersItsThumbnailsInHeadlessChromium) {
  RADISH_REQUIRE_CHROMIUM(chromium);
  IngestShapes();
  const EvalOptions options = Eval(1);
  const CommandResult r = Run(&RunEval, options, {});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const int pictures = Count(ReadText(options.html), kPngUri);
  ASSERT_GE(pictures, 1);

  absl::StatusOr<std::string> png =
      testing::ScreenshotPage(chromium, options.html, {.height = 4000});
  ASSERT_TRUE(png.ok()) << png.status();
  std::ofstream(fs::path(::testing::TempDir()) / "radish_eval_page.png",
                std::ios::binary)
      << *png;
  absl::StatusOr<testing::RgbImage> shot = testing::DecodePngRgb(*png);
  ASSERT_TRUE(shot.ok()) << shot.status();
  // The page shows thumbnails at 128 CSS pixels, each one solid region with
  // lit surface in it: as many as the page has pictures.
  int filled = 0;
  for (const testing::ThumbnailCell& cell :
       testing::FindThumbnailCells(*shot, 100)) {
    if (cell.filled()) ++filled;
  }
  EXPECT_EQ(filled, pictures);
}

}  // namespace
}  // namespace radish::cli
