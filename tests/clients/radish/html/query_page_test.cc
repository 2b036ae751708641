// The query page's HTML (html/query_page.h): one card per picture, every text
// escaped, placeholders that say why, and nothing fetched from elsewhere.
#include "clients/radish/html/query_page.h"

#include <string>
#include <string_view>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace radish::cli {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

int Count(std::string_view text, std::string_view what) {
  int n = 0;
  for (size_t at = text.find(what); at != std::string_view::npos;
       at = text.find(what, at + what.size())) {
    ++n;
  }
  return n;
}

QueryPageHit Hit(uint32_t rank, std::string id, double distance,
                 std::string png) {
  QueryPageHit hit;
  hit.rank = rank;
  hit.id = std::move(id);
  hit.distance = distance;
  hit.path = "meshes/" + hit.id + ".obj";
  hit.picture.png = std::move(png);
  if (hit.picture.png.empty())
    hit.picture.missing = hit.path + ": no such file";
  return hit;
}

QueryPage TwoSections() {
  QueryPage page;
  page.ranking = "ranking: hybrid, global normalisation";
  QueryPageSection first;
  first.query = "chair.obj";
  first.picture.png = "\x89PNG query";
  first.hits = {Hit(1, "m1", 0.0, "\x89PNG one"), Hit(2, "m2", 0.1234567, ""),
                Hit(3, "m3", 0.5, "\x89PNG three")};
  QueryPageSection second;
  second.query = "--id m9";
  second.error = "no model m9";
  page.sections = {first, second};
  return page;
}

TEST(QueryPageHtml, EveryPictureIsACardWithRankIdAndDistance) {
  const std::string html = QueryPageHtml(TwoSections());
  EXPECT_THAT(html, ::testing::StartsWith("<!doctype html>"));
  EXPECT_EQ(Count(html, "<section>"), 2);
  // Two query cards, three hits.
  EXPECT_EQ(Count(html, "<figure class=\"card"), 5);
  EXPECT_EQ(Count(html, "<figure class=\"card query\""), 2);
  // The query's picture and two hits' are inline PNGs.
  EXPECT_EQ(Count(html, "src=\"data:image/png;base64,"), 3);
  EXPECT_THAT(html, HasSubstr(">#2</span><span class=\"id\">m2</span>"));
  EXPECT_THAT(html, HasSubstr("distance 0.123457"));
  EXPECT_THAT(html, HasSubstr("ranking: hybrid, global normalisation"));
}

TEST(QueryPageHtml, AMissingPictureIsABoxSayingWhy) {
  const std::string html = QueryPageHtml(TwoSections());
  // m2's file, and the refused query's picture (none given).
  EXPECT_EQ(Count(html, "<div class=\"missing\">"), 2);
  EXPECT_THAT(html,
              HasSubstr("<div class=\"missing\">meshes/m2.obj: no such file"));
  EXPECT_THAT(html, HasSubstr("<p class=\"error\">no model m9</p>"));
}

TEST(QueryPageHtml, EscapesEveryText) {
  QueryPage page;
  page.title = "a <title> & more";
  QueryPageSection section;
  section.query = "<script>alert(1)</script>.obj";
  section.error = "bad \"quote\" 'here'";
  section.hits = {Hit(1, "<img src=x onerror=y>", 0.25, "")};
  page.sections = {section};
  const std::string html = QueryPageHtml(page);
  EXPECT_THAT(html, Not(HasSubstr("<script")));
  EXPECT_THAT(html, Not(HasSubstr("<img src=x")));
  EXPECT_THAT(html, HasSubstr("&lt;script&gt;alert(1)&lt;/script&gt;.obj"));
  EXPECT_THAT(html, HasSubstr("a &lt;title&gt; &amp; more"));
  EXPECT_THAT(html, HasSubstr("bad &quot;quote&quot; &#39;here&#39;"));
}

TEST(QueryPageHtml, IsSelfContained) {
  const std::string html = QueryPageHtml(TwoSections());
  EXPECT_THAT(html, Not(HasSubstr("<script")));
  EXPECT_THAT(html, Not(HasSubstr("<link")));
  EXPECT_THAT(html, Not(HasSubstr("url(")));
  // Every src is a data: URI.
  EXPECT_EQ(Count(html, "src=\""), Count(html, "src=\"data:"));
  EXPECT_THAT(html, ::testing::EndsWith("</html>\n"));
}

}  // namespace
}  // namespace radish::cli
