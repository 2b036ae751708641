// `radish query --html`: the page written from real services in process:
// a section per query, a thumbnail per hit, placeholders that say why, and
// errors that name the page.
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/clients/radish/query_page_fixture.h"

namespace radish::cli {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

TEST_F(QueryPageTest, APageHasTheQueryAndEveryHitAsAThumbnail) {
  IngestShapes();
  const QueryOptions options = Query(4);
  const CommandResult r = Run(&RunQuery, options, {MeshPath("ring.stl")});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_THAT(
      r.err, HasSubstr("wrote " + options.html + " (1 queries, 5 thumbnails)"));
  // The results print as without --html; the payload fetched for the page
  // is not printed (no --payload).
  EXPECT_EQ(Count(r.out, "\"rank\""), 4) << r.out;
  EXPECT_THAT(r.out, Not(HasSubstr("metadata")));
  const std::string html = ReadText(options.html);
  EXPECT_EQ(Count(html, "<section>"), 1);
  EXPECT_EQ(Count(html, "src=\"data:image/png;base64,"), 5);
  EXPECT_THAT(html, HasSubstr(">#1</span><span class=\"id\">ring</span>"));
  EXPECT_THAT(html, HasSubstr("distance 0.000000"));  // itself, first
  EXPECT_THAT(html, HasSubstr("<p class=\"ranking\">"));
  EXPECT_THAT(html, Not(HasSubstr("<script")));
}

TEST_F(QueryPageTest, AHitWhoseFileIsGoneGetsABoxSayingWhy) {
  IngestShapes();
  fs::remove(MeshPath("cube.obj"));
  const QueryOptions options = Query(6);
  const CommandResult r = Run(&RunQuery, options, {MeshPath("brick.off")});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_THAT(r.err, HasSubstr("(1 queries, 6 thumbnails, 1 missing)"));
  const std::string html = ReadText(options.html);
  EXPECT_EQ(Count(html, "src=\"data:image/png;base64,"), 6);
  EXPECT_EQ(Count(html, "<div class=\"missing\">"), 1);
  EXPECT_THAT(html, HasSubstr("cube.obj: no such file"));
}

TEST_F(QueryPageTest, SeveralQueriesAndAnIdGiveOneSectionEach) {
  IngestShapes();
  QueryOptions options = Query(2);
  options.id = "blob";
  const CommandResult r =
      Run(&RunQuery, options, {MeshPath("sphere.obj"), MeshPath("donut.obj")});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_THAT(r.err, HasSubstr("(3 queries, 9 thumbnails)"));
  const std::string html = ReadText(options.html);
  EXPECT_EQ(Count(html, "<section>"), 3);
  EXPECT_EQ(Count(html, "src=\"data:image/png;base64,"), 9);
  // The stored model's section, drawn from its stored path.
  EXPECT_THAT(html, HasSubstr("query <span class=\"id\">--id blob</span>"));
  EXPECT_EQ(Count(html, "<div class=\"missing\">"), 0);
}

TEST_F(QueryPageTest, AnUnknownIdIsAnErrorSectionAndThePageIsWritten) {
  IngestShapes();
  QueryOptions options = Query(2);
  options.id = "nosuch";
  const CommandResult r = Run(&RunQuery, options, {MeshPath("sphere.obj")});
  EXPECT_EQ(r.code, 1) << r.out << r.err;  // one query refused
  const std::string html = ReadText(options.html);
  EXPECT_EQ(Count(html, "<section>"), 2);
  EXPECT_EQ(Count(html, "<p class=\"error\">"), 1);
  EXPECT_THAT(html, HasSubstr("nosuch"));
}

TEST_F(QueryPageTest, AnUnwritablePageIsAnErrorNamingIt) {
  IngestShapes();
  QueryOptions options = Query(2);
  options.html = (root_ / "no" / "such" / "folder" / "page.html").string();
  const CommandResult r = Run(&RunQuery, options, {MeshPath("sphere.obj")});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("cannot write " + options.html));
}

}  // namespace
}  // namespace radish::cli
