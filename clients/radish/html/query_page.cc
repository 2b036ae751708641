#include "clients/radish/html/query_page.h"

#include <string>
#include <string_view>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "clients/radish/html/html_text.h"

namespace radish::cli {
namespace {

// One grid of equal cards a query: the query first (outlined), then its hits
// in rank order. Cards have a fixed size so that the grid lines up whatever
// the ids and messages say.
constexpr char kStyle[] = R"css(
body { margin: 24px; background: #fff; color: #222;
  font: 14px/1.4 system-ui, -apple-system, "Segoe UI", sans-serif; }
h1 { font-size: 20px; margin: 0 0 4px; }
h2 { font-size: 16px; margin: 0 0 12px; font-weight: 600; }
.ranking { color: #666; font-size: 12px; margin: 0 0 20px; }
section { margin: 0 0 32px; }
.grid { display: grid; grid-template-columns: repeat(auto-fill, 210px);
  gap: 16px; }
.card { margin: 0; padding: 8px; width: 192px; border: 1px solid #ddd;
  border-radius: 6px; background: #fff; }
.card.query { border: 2px solid #c98a2e; padding: 7px; }
.card img, .missing { display: block; width: 192px; height: 192px; }
.missing { box-sizing: border-box; padding: 12px; display: flex;
  align-items: center; justify-content: center; text-align: center;
  background: #fbeeee; border: 1px dashed #d49a9a; color: #a33;
  font-size: 12px; overflow-wrap: anywhere; }
figcaption { margin-top: 6px; font-size: 12px; overflow-wrap: anywhere; }
.rank { font-weight: 600; margin-right: 6px; }
.id { font-family: ui-monospace, monospace; }
.distance { display: block; color: #555; font-variant-numeric: tabular-nums; }
.error { color: #a33; }
)css";

// A file's name without its folders, for captions; the heading has it all.
std::string_view LastComponent(std::string_view path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string_view::npos ? path : path.substr(slash + 1);
}

std::string Picture(const PagePicture& picture, const std::string& alt) {
  if (picture.png.empty()) {
    const std::string why =
        picture.missing.empty() ? "no thumbnail" : picture.missing;
    return absl::StrCat("<div class=\"missing\">", HtmlEscape(why), "</div>");
  }
  return absl::StrCat("<img src=\"", PngDataUri(picture.png), "\" alt=\"",
                      HtmlEscape(alt), "\" width=\"192\" height=\"192\">");
}

std::string HitCard(const QueryPageHit& hit) {
  const std::string tip =
      absl::StrFormat("d_global %.6f, d_local %.6f%s%s", hit.d_global,
                      hit.d_local, hit.path.empty() ? "" : "\n", hit.path);
  return absl::StrCat(
      "<figure class=\"card\" title=\"", HtmlEscape(tip), "\">",
      Picture(hit.picture, hit.id), "<figcaption><span class=\"rank\">#",
      hit.rank, "</span><span class=\"id\">", HtmlEscape(hit.id),
      "</span><span class=\"distance\">distance ",
      absl::StrFormat("%.6f", hit.distance), "</span></figcaption></figure>\n");
}

std::string Section(const QueryPageSection& section) {
  std::string out = absl::StrCat("<section>\n<h2>query <span class=\"id\">",
                                 HtmlEscape(section.query), "</span></h2>\n");
  if (!section.error.empty()) {
    absl::StrAppend(&out, "<p class=\"error\">", HtmlEscape(section.error),
                    "</p>\n");
  }
  absl::StrAppend(&out, "<div class=\"grid\">\n<figure class=\"card query\">",
                  Picture(section.picture, section.query),
                  "<figcaption><span class=\"rank\">query</span>"
                  "<span class=\"id\">",
                  HtmlEscape(LastComponent(section.query)),
                  "</span></figcaption></figure>\n");
  for (const QueryPageHit& hit : section.hits) {
    absl::StrAppend(&out, HitCard(hit));
  }
  absl::StrAppend(&out, "</div>\n</section>\n");
  return out;
}

}  // namespace

std::string QueryPageHtml(const QueryPage& page) {
  std::string out = absl::StrCat(
      "<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      "<title>",
      HtmlEscape(page.title), "</title>\n<style>", kStyle,
      "</style>\n</head>\n<body>\n<h1>", HtmlEscape(page.title), "</h1>\n");
  if (!page.ranking.empty()) {
    absl::StrAppend(&out, "<p class=\"ranking\">", HtmlEscape(page.ranking),
                    "</p>\n");
  }
  for (const QueryPageSection& section : page.sections) {
    absl::StrAppend(&out, Section(section));
  }
  absl::StrAppend(&out, "</body>\n</html>\n");
  return out;
}

}  // namespace radish::cli
