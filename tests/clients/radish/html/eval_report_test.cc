// The page of `radish eval --html`, built from a small evaluation: well-formed,
// escaped, self-contained, with a row per class, the worst queries by DCG and
// the thumbnails a callback gives (or a placeholder saying why not).
#include "clients/radish/html/eval_report.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "clients/radish/eval/metrics.h"
#include "clients/radish/html/html_text.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace radish::cli {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

// The first element closed out of order or left open, or "" when every one
// opened is closed (void HTML elements and self-closed SVG ones aside).
std::string UnbalancedTag(const std::string& html) {
  static const std::set<std::string> kVoid = {"meta", "br",    "img", "hr",
                                              "link", "input", "col"};
  std::vector<std::string> open;
  for (size_t i = html.find('<'); i != std::string::npos;
       i = html.find('<', i + 1)) {
    const size_t end = html.find('>', i);
    if (end == std::string::npos)
      return "unterminated tag at " + std::to_string(i);
    if (html[i + 1] == '!') continue;  // <!DOCTYPE html>
    const bool closing = html[i + 1] == '/';
    const size_t name_start = i + (closing ? 2 : 1);
    size_t name_end = name_start;
    while (name_end < end &&
           (std::isalnum(html[name_end]) != 0 || html[name_end] == '-')) {
      ++name_end;
    }
    const std::string name = html.substr(name_start, name_end - name_start);
    if (name.empty()) return "a '<' that starts no tag at " + std::to_string(i);
    if (closing) {
      if (open.empty() || open.back() != name) {
        return "</" + name + "> closes " +
               (open.empty() ? "nothing" : open.back());
      }
      open.pop_back();
    } else if (html[end - 1] != '/' && !kVoid.contains(name)) {
      open.push_back(name);
    }
  }
  return open.empty() ? "" : "<" + open.back() + "> is never closed";
}

size_t Count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t i = text.find(what); i != std::string::npos;
       i = text.find(what, i + 1)) {
    ++n;
  }
  return n;
}

constexpr char kOddId[] = "x<&\">1";

// Classes X = {x<&">1, x2, x3}, "Y <b>" = {y1, y2}, Z = {z1} (a singleton);
// distances from the list position: |i - j| with a few swaps, so that some
// queries do badly.
struct Inputs {
  eval::Classification cla;
  std::vector<std::string> models = {kOddId, "x2", "x3", "y1", "y2", "z1"};
  eval::DistanceMatrix main{6}, baseline{6};
  eval::Evaluation ev;
  EvalReport report;
};

Inputs MakeInputs(int worst) {
  Inputs in;
  in.cla = *eval::Classification::FromClasses({{"X", "0", {kOddId, "x2", "x3"}},
                                               {"Y <b>", "0", {"y1", "y2"}},
                                               {"Z", "0", {"z1"}}});
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      in.main.at(i, j) = static_cast<float>(std::abs(i - j));
      in.baseline.at(i, j) =
          static_cast<float>((i * 7 + j * 3) % 5 + (i == j ? -9 : 0));
    }
  }
  in.main.at(2, 3) = 0.5f;  // x3's nearest is y1
  in.main.at(3, 2) = 0.5f;  // and y1's is x3
  in.ev = *eval::Evaluate(in.main, in.cla, in.models);
  const eval::Evaluation base = *eval::Evaluate(in.baseline, in.cla, in.models);
  in.report.cla = "dev <set>.cla";
  in.report.models = 6;
  in.report.ranking = "the matrix m.f32";
  in.report.results = {eval::ResultsFrom(in.ev, "radish"),
                       eval::ResultsFrom(base, "base & line")};
  in.report.worst =
      eval::WorstQueries(in.ev, in.main, in.cla, in.models, worst);
  return in;
}

TEST(EvalReport, IsWellFormedSelfContainedAndEscaped) {
  const Inputs in = MakeInputs(3);
  const std::string page = RenderEvalReportHtml(in.report);
  EXPECT_EQ(UnbalancedTag(page), "") << page;
  EXPECT_THAT(page, HasSubstr("<!DOCTYPE html>"));
  EXPECT_THAT(page, Not(HasSubstr(kOddId)));
  EXPECT_THAT(page, HasSubstr(HtmlEscape(kOddId)));
  EXPECT_THAT(page, HasSubstr("Y &lt;b&gt;"));
  EXPECT_THAT(page, HasSubstr("base &amp; line"));
  EXPECT_THAT(page, HasSubstr("dev &lt;set&gt;.cla"));
  EXPECT_THAT(page, HasSubstr("6 models"));
  EXPECT_THAT(page, HasSubstr("ranked by the matrix m.f32"));
  // Nothing fetched: no scripts, no stylesheets or images from elsewhere.
  EXPECT_THAT(page, Not(HasSubstr("<script")));
  EXPECT_THAT(page, Not(HasSubstr("<link")));
  EXPECT_THAT(page, Not(HasSubstr("src=\"http")));
  EXPECT_THAT(page, Not(HasSubstr("<?xml")));
}

TEST(EvalReport, HasThePlotWithEveryCurveAndARowPerClass) {
  const Inputs in = MakeInputs(3);
  const std::string page = RenderEvalReportHtml(in.report);
  EXPECT_EQ(Count(page, "<svg "), 1u);
  EXPECT_EQ(Count(page, "</svg>"), 1u);
  EXPECT_THAT(page, HasSubstr("radish (AP "));
  EXPECT_THAT(page, HasSubstr("base &amp; line (AP "));
  ASSERT_EQ(in.ev.per_class.size(), 2u);  // Z, a singleton, has none
  EXPECT_EQ(Count(page, "<tr class=\"class-row\">"), in.ev.per_class.size());
  // Two results: each of a row's four metrics has a best cell (ties: more).
  const size_t start = page.find("<table class=\"per-class\">");
  const size_t end = page.find("</table>", start);
  ASSERT_NE(start, std::string::npos);
  EXPECT_GE(Count(page.substr(start, end - start), "<td class=\"best\">"),
            4 * in.ev.per_class.size());
}

TEST(EvalReport, OneResultHighlightsNothing) {
  Inputs in = MakeInputs(2);
  in.report.results.pop_back();
  const std::string page = RenderEvalReportHtml(in.report);
  EXPECT_EQ(UnbalancedTag(page), "");
  EXPECT_THAT(page, Not(HasSubstr("class=\"best\"")));
  EXPECT_EQ(Count(page, "<tr class=\"class-row\">"), in.ev.per_class.size());
}

// The ids of the worst queries, in page order.
std::vector<std::string> WorstIds(const std::string& page) {
  std::vector<std::string> ids;
  const std::string open = "<b class=\"id\">";
  for (size_t i = page.find(open); i != std::string::npos;
       i = page.find(open, i + 1)) {
    const size_t from = i + open.size();
    ids.push_back(page.substr(from, page.find("</b>", from) - from));
  }
  return ids;
}

TEST(EvalReport, TheWorstQueriesAreThoseOfLowestDcg) {
  const Inputs in = MakeInputs(3);
  const std::string page = RenderEvalReportHtml(in.report);
  // From the per-query scores: lowest DCG first, ties in list order.
  std::vector<eval::QueryResult> by_dcg = in.ev.per_query;
  std::stable_sort(by_dcg.begin(), by_dcg.end(),
                   [](const eval::QueryResult& a, const eval::QueryResult& b) {
                     return a.scores.dcg < b.scores.dcg;
                   });
  std::vector<std::string> want;
  for (int k = 0; k < 3; ++k)
    want.push_back(HtmlEscape(in.models[by_dcg[k].model]));
  EXPECT_EQ(WorstIds(page), want);
  EXPECT_LT(by_dcg[0].scores.dcg, 1.0);  // the example does have bad queries
  // Each with its top five, right or wrong.
  EXPECT_EQ(Count(page, "<div class=\"item hit "), 3u * 5u);
  EXPECT_GT(Count(page, "<b>wrong</b>"), 0u);
  EXPECT_GT(Count(page, "<b>right</b>"), 0u);
}

TEST(EvalReport, ThumbnailsFromTheCallbackOrAPlaceholderWithTheReason) {
  const Inputs in = MakeInputs(2);
  const std::string page = RenderEvalReportHtml(in.report);
  EXPECT_THAT(page, HasSubstr("<div class=\"thumb placeholder\">thumbnails "
                              "need an extractor</div>"));
  EXPECT_THAT(page, Not(HasSubstr("<img")));

  const std::string png = "\x89PNG\r\n\x1a\n fake";
  int calls = 0;
  const ThumbnailSource source =
      [&](std::string_view id) -> absl::StatusOr<std::string> {
    ++calls;
    if (id == "y1") return absl::NotFoundError("mesh <gone>");
    return png + std::string(id);
  };
  const std::string with = RenderEvalReportHtml(in.report, source);
  EXPECT_EQ(UnbalancedTag(with), "");
  EXPECT_THAT(with, HasSubstr("<img class=\"thumb\" src=\"" +
                              PngDataUri(png + "x2") + "\""));
  EXPECT_THAT(with, HasSubstr("<div class=\"thumb placeholder\">no thumbnail: "
                              "mesh &lt;gone&gt;</div>"));
  EXPECT_THAT(with, Not(HasSubstr("need an extractor")));
  // One call a model, however often it is shown.
  std::set<std::string> shown;
  for (const eval::WorstQuery& q : in.report.worst) {
    shown.insert(q.id);
    for (const eval::RankedHit& h : q.top) shown.insert(h.id);
  }
  EXPECT_EQ(calls, static_cast<int>(shown.size()));
}

TEST(EvalReport, WritesThePageOrNamesTheFile) {
  const Inputs in = MakeInputs(1);
  const std::string path =
      (std::filesystem::path(::testing::TempDir()) / "report.html").string();
  ASSERT_TRUE(WriteEvalReportHtml(in.report, path).ok());
  std::ifstream file(path, std::ios::binary);
  std::stringstream text;
  text << file.rdbuf();
  EXPECT_EQ(text.str(), RenderEvalReportHtml(in.report));
  const absl::Status bad =
      WriteEvalReportHtml(in.report, "/no/such/dir/r.html");
  EXPECT_FALSE(bad.ok());
  EXPECT_THAT(bad.message(), HasSubstr("/no/such/dir/r.html"));
}

}  // namespace
}  // namespace radish::cli
