// `radish render --thumbnail` against the real services, in process: one
// PNG a mesh, named after it; a bad mesh is named and the others written.
#include <filesystem>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/clients/radish/query_page_fixture.h"
#include "tests/testing/png_decode.h"

namespace radish::cli {
namespace {

using ::testing::HasSubstr;
using RenderThumbnailTest = QueryPageTest;  // the services and the shapes

RenderOptions Thumbnails(const CommonOptions& common, const fs::path& out) {
  RenderOptions o;
  o.common = common;
  o.common.out = out.string();
  o.thumbnail = true;
  return o;
}

TEST_F(RenderThumbnailTest, WritesOnePngAMeshAndNamesABadOne) {
  IngestShapes();  // writes the files (the index is not needed)
  const fs::path out = root_ / "pictures";
  const CommandResult r = Run(
      &RunRender, Thumbnails(common_, out),
      {MeshPath("ring.stl"), MeshPath("nosuch.obj"), MeshPath("brick.off")});
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_THAT(r.err, HasSubstr("nosuch.obj: no such file"));
  for (const char* name : {"ring.png", "brick.png"}) {
    EXPECT_THAT(r.out, HasSubstr((out / name).string()));
    absl::StatusOr<testing::RgbImage> image =
        testing::DecodePngRgb(ReadText(out / name));
    ASSERT_TRUE(image.ok()) << name << ": " << image.status();
    EXPECT_EQ(image->width, 256);
    EXPECT_EQ(image->height, 256);
  }
  EXPECT_FALSE(fs::exists(out / "nosuch.png"));
}

TEST_F(RenderThumbnailTest, SeveralMeshesNeedThumbnail) {
  RenderOptions views = Thumbnails(common_, root_ / "views");
  views.thumbnail = false;
  const CommandResult r =
      Run(&RunRender, views, {MeshPath("a.obj"), MeshPath("b.obj")});
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("--thumbnail"));
  EXPECT_FALSE(fs::exists(root_ / "views"));
}

}  // namespace
}  // namespace radish::cli
