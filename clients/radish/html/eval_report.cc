#include "clients/radish/html/eval_report.h"

#include <algorithm>
#include <array>
#include <fstream>
#include <map>
#include <optional>
#include <utility>

#include "absl/container/flat_hash_map.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "clients/radish/eval/pr_plot.h"
#include "clients/radish/html/html_text.h"

namespace radish::cli {
namespace {

// No '>' in the CSS, so that the page's only '>' close tags.
constexpr char kStyle[] = R"css(
body { font-family: sans-serif; margin: 1.5em; color: #222; }
h1 { font-size: 1.4em; margin-bottom: 0.2em; }
h2 { font-size: 1.15em; margin-top: 1.6em; }
p.meta { color: #555; margin-top: 0; }
code { background: #f2f2f2; padding: 0 0.2em; }
table { border-collapse: collapse; font-variant-numeric: tabular-nums; }
th, td { border: 1px solid #ccc; padding: 0.2em 0.5em; text-align: right; }
th { background: #f4f4f4; }
th[colspan] { text-align: center; }
td.name, th.name { text-align: left; }
td.best { background: #d8f0d8; font-weight: bold; }
figure.pr { margin: 0; }
div.query { display: flex; flex-wrap: wrap; gap: 0.6em; align-items: flex-start;
  border-top: 1px solid #ddd; padding: 0.6em 0; }
div.item { width: 132px; font-size: 0.8em; overflow-wrap: anywhere; }
div.item.query-item { width: 160px; font-size: 0.9em; }
div.item.right { color: #1a6b1a; }
div.item.wrong { color: #a01818; }
img.thumb, div.thumb { width: 128px; height: 128px; border: 2px solid #bbb;
  box-sizing: border-box; display: block; }
div.right img.thumb, div.right div.thumb { border-color: #3a9a3a; }
div.wrong img.thumb, div.wrong div.thumb { border-color: #c83232; }
div.placeholder { background: #f0f0f0; color: #666; font-size: 0.75em;
  padding: 0.4em; overflow: hidden; }
)css";

std::string Number(double v) { return absl::StrFormat("%.4f", v); }

// The metrics shown per class, and where each is in the scores.
struct Metric {
  const char* name;
  double eval::Scores::*field;
};
constexpr std::array<Metric, 4> kClassMetrics = {{{"NN", &eval::Scores::nn},
                                                  {"FT", &eval::Scores::ft},
                                                  {"ST", &eval::Scores::st},
                                                  {"DCG", &eval::Scores::dcg}}};
constexpr std::array<Metric, 6> kOverallMetrics = {{{"NN", &eval::Scores::nn},
                                                    {"FT", &eval::Scores::ft},
                                                    {"ST", &eval::Scores::st},
                                                    {"E", &eval::Scores::e},
                                                    {"DCG", &eval::Scores::dcg},
                                                    {"AP", &eval::Scores::ap}}};

// A <td> per value ("-" for none), the largest marked "best" when there are
// several values.
std::string Cells(const std::vector<std::optional<double>>& values) {
  std::optional<double> best;
  int present = 0;
  for (const std::optional<double>& v : values) {
    if (!v) continue;
    ++present;
    if (!best || *v > *best) best = v;
  }
  std::string s;
  for (const std::optional<double>& v : values) {
    if (!v) {
      absl::StrAppend(&s, "<td>-</td>");
      continue;
    }
    const bool mark = present > 1 && *v == *best;
    absl::StrAppend(&s, mark ? "<td class=\"best\">" : "<td>", Number(*v),
                    "</td>");
  }
  return s;
}

// The thumbnails of the page, each model's asked for once.
class Thumbnails {
 public:
  Thumbnails(const ThumbnailSource& source, std::string no_source_reason)
      : source_(source), no_source_reason_(std::move(no_source_reason)) {}

  std::string Html(const std::string& id) {
    if (!source_) return Placeholder(no_source_reason_);
    auto it = html_.find(id);
    if (it == html_.end()) {
      absl::StatusOr<std::string> png = source_(id);
      it =
          html_
              .emplace(id, png.ok()
                               ? absl::StrCat("<img class=\"thumb\" src=\"",
                                              PngDataUri(*png), "\" alt=\"",
                                              HtmlEscape(id), "\">")
                               : Placeholder(absl::StrCat(
                                     "no thumbnail: ", png.status().message())))
              .first;
    }
    return it->second;
  }

 private:
  static std::string Placeholder(std::string_view reason) {
    return absl::StrCat("<div class=\"thumb placeholder\">", HtmlEscape(reason),
                        "</div>");
  }

  const ThumbnailSource& source_;
  const std::string no_source_reason_;
  absl::flat_hash_map<std::string, std::string> html_;
};

std::string OverallTable(const std::vector<eval::Results>& results) {
  std::string s =
      "<table class=\"overall\">\n<thead><tr><th class=\"name\">"
      "label</th>";
  for (const Metric& m : kOverallMetrics)
    absl::StrAppend(&s, "<th>", m.name, "</th>");
  absl::StrAppend(&s, "<th>queries</th></tr></thead>\n<tbody>\n");
  // Column by column, so that each column's best is marked.
  std::vector<std::vector<std::string>> cells(results.size());
  for (const Metric& m : kOverallMetrics) {
    std::vector<double> column;
    for (const eval::Results& r : results) column.push_back(r.metrics.*m.field);
    const double best = *std::max_element(column.begin(), column.end());
    for (size_t i = 0; i < results.size(); ++i) {
      const bool mark = results.size() > 1 && column[i] == best;
      cells[i].push_back(absl::StrCat(mark ? "<td class=\"best\">" : "<td>",
                                      Number(column[i]), "</td>"));
    }
  }
  for (size_t i = 0; i < results.size(); ++i) {
    absl::StrAppend(&s, "<tr><td class=\"name\">", HtmlEscape(results[i].label),
                    "</td>");
    for (const std::string& c : cells[i]) absl::StrAppend(&s, c);
    absl::StrAppend(&s, "<td>", results[i].queries, "</td></tr>\n");
  }
  absl::StrAppend(&s, "</tbody>\n</table>\n");
  return s;
}

std::string PerClassTable(const std::vector<eval::Results>& results) {
  const size_t n = results.size();
  std::string s = "<table class=\"per-class\">\n<thead><tr>";
  const std::string span = n > 1 ? " rowspan=\"2\"" : "";
  absl::StrAppend(&s, "<th class=\"name\"", span, ">class</th><th", span,
                  ">size</th>");
  for (const Metric& m : kClassMetrics) {
    absl::StrAppend(&s, "<th",
                    n > 1 ? absl::StrCat(" colspan=\"", n, "\"") : "", ">",
                    m.name, "</th>");
  }
  absl::StrAppend(&s, "</tr>");
  if (n > 1) {
    absl::StrAppend(&s, "<tr>");
    for (size_t k = 0; k < kClassMetrics.size(); ++k) {
      for (const eval::Results& r : results)
        absl::StrAppend(&s, "<th>", HtmlEscape(r.label), "</th>");
    }
    absl::StrAppend(&s, "</tr>");
  }
  absl::StrAppend(&s, "</thead>\n<tbody>\n");
  std::vector<std::map<std::string, const eval::ClassResult*>> by_name(n);
  for (size_t i = 0; i < n; ++i) {
    for (const eval::ClassResult& c : results[i].per_class)
      by_name[i][c.name] = &c;
  }
  for (const eval::ClassResult& c : results[0].per_class) {
    absl::StrAppend(&s, "<tr class=\"class-row\"><td class=\"name\">",
                    HtmlEscape(c.name), "</td><td>", c.size, "</td>");
    for (const Metric& m : kClassMetrics) {
      std::vector<std::optional<double>> values;
      for (size_t i = 0; i < n; ++i) {
        const auto it = by_name[i].find(c.name);
        values.push_back(
            it == by_name[i].end()
                ? std::nullopt
                : std::optional<double>(it->second->mean.*m.field));
      }
      absl::StrAppend(&s, Cells(values));
    }
    absl::StrAppend(&s, "</tr>\n");
  }
  absl::StrAppend(&s, "</tbody>\n</table>\n");
  return s;
}

std::string WorstQueries(const std::vector<eval::WorstQuery>& worst,
                         Thumbnails& thumbnails) {
  std::string s;
  for (const eval::WorstQuery& q : worst) {
    absl::StrAppend(&s,
                    "<div class=\"query\">\n<div class=\"item query-item\">",
                    thumbnails.Html(q.id), "<b class=\"id\">", HtmlEscape(q.id),
                    "</b><br>class ", HtmlEscape(q.class_name), " (",
                    q.class_size, ")<br>DCG <span class=\"dcg\">",
                    Number(q.scores.dcg), "</span></div>\n");
    for (size_t r = 0; r < q.top.size(); ++r) {
      const eval::RankedHit& h = q.top[r];
      const char* verdict = h.same_class ? "right" : "wrong";
      absl::StrAppend(&s, "<div class=\"item hit ", verdict, "\">",
                      thumbnails.Html(h.id), r + 1, ". <span class=\"id\">",
                      HtmlEscape(h.id), "</span><br>", HtmlEscape(h.class_name),
                      " <b>", verdict, "</b></div>\n");
    }
    absl::StrAppend(&s, "</div>\n");
  }
  return s;
}

// The plot without its XML prolog, to sit inside the HTML.
std::string InlineSvg(const std::string& svg) {
  const size_t start = svg.find("<svg");
  return start == std::string::npos ? svg : svg.substr(start);
}

}  // namespace

std::string RenderEvalReportHtml(const EvalReport& report,
                                 const ThumbnailSource& thumbnails) {
  const std::string label =
      report.results.empty() ? "" : report.results[0].label;
  std::string s = absl::StrCat(
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      "<title>radish eval: ",
      HtmlEscape(label), " on ", HtmlEscape(report.cla), "</title>\n<style>",
      kStyle, "</style>\n</head>\n<body>\n",
      "<h1>radish eval: ", HtmlEscape(label), "</h1>\n<p class=\"meta\">",
      "class file <code>", HtmlEscape(report.cla), "</code>, ", report.models,
      " models; ranked by ", HtmlEscape(report.ranking), "</p>\n");
  if (report.results.empty()) {
    absl::StrAppend(&s, "<p>No results.</p>\n</body>\n</html>\n");
    return s;
  }

  absl::StrAppend(&s, "<h2>Overall</h2>\n", OverallTable(report.results));

  std::vector<eval::PrSeries> series;
  for (const eval::Results& r : report.results)
    series.push_back({r.label, r.metrics.pr});
  absl::StrAppend(&s, "<h2>Precision and recall</h2>\n<figure class=\"pr\">\n",
                  InlineSvg(eval::RenderPrPlotSvg(series)), "</figure>\n");

  absl::StrAppend(&s, "<h2>Per class</h2>\n", PerClassTable(report.results));

  Thumbnails thumbs(thumbnails, report.no_thumbnails_reason);
  absl::StrAppend(
      &s, "<h2>The ", report.worst.size(), " worst queries of ",
      HtmlEscape(label), " (lowest DCG) and their top ",
      report.worst.empty() ? 0 : report.worst[0].top.size(), " results</h2>\n",
      thumbnails
          ? ""
          : absl::StrCat("<p class=\"note\">",
                         HtmlEscape(report.no_thumbnails_reason), ".</p>\n"),
      WorstQueries(report.worst, thumbs));
  absl::StrAppend(&s, "</body>\n</html>\n");
  return s;
}

absl::Status WriteEvalReportHtml(const EvalReport& report,
                                 const std::string& path,
                                 const ThumbnailSource& thumbnails) {
  const std::string page = RenderEvalReportHtml(report, thumbnails);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << page;
  out.close();
  if (!out) return absl::PermissionDeniedError("cannot write " + path);
  return absl::OkStatus();
}

}  // namespace radish::cli
