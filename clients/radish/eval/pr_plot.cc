#include "clients/radish/eval/pr_plot.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <numeric>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace radish::eval {
namespace {

// Okabe & Ito's colour-blind-safe palette (yellow left out: too pale on white).
constexpr const char* kColours[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7",
                                    "#E69F00", "#56B4E9", "#000000"};
constexpr const char* kDashes[] = {"",    "7 3",  "2 2.5",  "9 3 2 3",
                                   "4 4", "12 3", "2 2 6 2"};
enum class Marker {
  kCircle,
  kSquare,
  kTriangle,
  kDiamond,
  kTriangleDown,
  kCross,
  kPlus
};
constexpr int kStyles = 7;

constexpr const char* kFont = "Helvetica, Arial, sans-serif";
constexpr double kTickFont = 12;
constexpr double kLabelFont = 14;
constexpr double kLegendFont = 12;

std::string F(double v) { return absl::StrFormat("%.2f", v); }

std::string MarkerSvg(Marker m, double x, double y, const char* colour) {
  const double r = 3.2;
  const std::string stroke =
      absl::StrCat(" stroke=\"", colour, "\" stroke-width=\"1.2\"");
  const std::string fill = absl::StrCat(" fill=\"", colour, "\"");
  switch (m) {
    case Marker::kCircle:
      return absl::StrCat("<circle cx=\"", F(x), "\" cy=\"", F(y), "\" r=\"",
                          F(r), "\"", fill, "/>");
    case Marker::kSquare:
      return absl::StrCat("<rect x=\"", F(x - r), "\" y=\"", F(y - r),
                          "\" width=\"", F(2 * r), "\" height=\"", F(2 * r),
                          "\"", fill, "/>");
    case Marker::kTriangle:
      return absl::StrCat("<polygon points=\"", F(x), ",", F(y - 1.25 * r), " ",
                          F(x + 1.15 * r), ",", F(y + 0.8 * r), " ",
                          F(x - 1.15 * r), ",", F(y + 0.8 * r), "\"", fill,
                          "/>");
    case Marker::kTriangleDown:
      return absl::StrCat("<polygon points=\"", F(x), ",", F(y + 1.25 * r), " ",
                          F(x + 1.15 * r), ",", F(y - 0.8 * r), " ",
                          F(x - 1.15 * r), ",", F(y - 0.8 * r), "\"", fill,
                          "/>");
    case Marker::kDiamond:
      return absl::StrCat("<polygon points=\"", F(x), ",", F(y - 1.3 * r), " ",
                          F(x + 1.3 * r), ",", F(y), " ", F(x), ",",
                          F(y + 1.3 * r), " ", F(x - 1.3 * r), ",", F(y), "\"",
                          fill, "/>");
    case Marker::kCross:
      return absl::StrCat("<path d=\"M", F(x - r), " ", F(y - r), "L", F(x + r),
                          " ", F(y + r), "M", F(x - r), " ", F(y + r), "L",
                          F(x + r), " ", F(y - r), "\"", stroke, "/>");
    case Marker::kPlus:
      return absl::StrCat("<path d=\"M", F(x - r), " ", F(y), "L", F(x + r),
                          " ", F(y), "M", F(x), " ", F(y - r), "L", F(x), " ",
                          F(y + r), "\"", stroke, "/>");
  }
  return "";
}

// A rough width of `s` in the sans-serif font, for sizing the legend box.
double TextWidth(absl::string_view s, double font_size) {
  double w = 0;
  for (const char c : s) {
    if ((static_cast<unsigned char>(c) & 0xc0) == 0x80)
      continue;  // UTF-8 continuation
    w += (c == 'i' || c == 'l' || c == '.' || c == ' ' || c == '(' ||
          c == ')' || c == '-')
             ? 0.3
         : (c >= 'A' && c <= 'Z') || c == 'm' || c == 'w' ? 0.72
                                                          : 0.56;
  }
  return w * font_size;
}

}  // namespace

std::string XmlEscape(absl::string_view s) {
  std::string out;
  for (const char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        // XML 1.0 allows no control characters but tab, newline, return.
        if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n' &&
            c != '\r') {
          out.push_back(' ');
        } else {
          out.push_back(c);
        }
    }
  }
  return out;
}

std::string RenderPrPlotSvg(const std::vector<PrSeries>& series,
                            const PrPlotOptions& o) {
  const double width = o.width, height = o.height;
  const double left = 66, right = 18, top = o.title.empty() ? 18 : 40,
               bottom = 54;
  const double pw = width - left - right, ph = height - top - bottom;
  const auto px = [&](double recall) { return left + recall * pw; };
  const auto py = [&](double precision) { return top + (1 - precision) * ph; };

  std::string s = absl::StrCat(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n",
      "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"",
      o.width, "\" height=\"", o.height, "\" viewBox=\"0 0 ", o.width, " ",
      o.height, "\" font-family=\"", kFont, "\">\n", "<title>",
      XmlEscape(o.title.empty() ? "Precision-recall" : o.title), "</title>\n",
      "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n",
      "<defs><clipPath id=\"plot-area\"><rect x=\"", F(left - 5), "\" y=\"",
      F(top - 5), "\" width=\"", F(pw + 10), "\" height=\"", F(ph + 10),
      "\"/></clipPath></defs>\n");
  if (!o.title.empty()) {
    absl::StrAppend(&s, "<text x=\"", F(left + pw / 2), "\" y=\"", F(top - 16),
                    "\" text-anchor=\"middle\" font-size=\"", F(kLabelFont + 1),
                    "\" font-weight=\"bold\">", XmlEscape(o.title),
                    "</text>\n");
  }

  // Grid: every 0.1, the 0.2 lines darker; then the frame, ticks and labels.
  absl::StrAppend(&s, "<g id=\"grid\" fill=\"none\">\n");
  for (int k = 1; k < 10; ++k) {
    const char* colour = k % 2 == 0 ? "#d0d0d0" : "#ebebeb";
    const double v = k / 10.0;
    absl::StrAppend(&s, "<line x1=\"", F(px(v)), "\" y1=\"", F(top), "\" x2=\"",
                    F(px(v)), "\" y2=\"", F(top + ph), "\" stroke=\"", colour,
                    "\" stroke-width=\"0.8\"/>\n", "<line x1=\"", F(left),
                    "\" y1=\"", F(py(v)), "\" x2=\"", F(left + pw), "\" y2=\"",
                    F(py(v)), "\" stroke=\"", colour,
                    "\" stroke-width=\"0.8\"/>\n");
  }
  absl::StrAppend(
      &s, "</g>\n<g id=\"axes\" stroke=\"#000000\" stroke-width=\"1\">\n",
      "<rect x=\"", F(left), "\" y=\"", F(top), "\" width=\"", F(pw),
      "\" height=\"", F(ph), "\" fill=\"none\"/>\n");
  for (int k = 0; k <= 10; ++k) {
    const double v = k / 10.0, len = k % 2 == 0 ? 5 : 3;
    absl::StrAppend(&s, "<line x1=\"", F(px(v)), "\" y1=\"", F(top + ph),
                    "\" x2=\"", F(px(v)), "\" y2=\"", F(top + ph + len),
                    "\"/>\n", "<line x1=\"", F(left - len), "\" y1=\"",
                    F(py(v)), "\" x2=\"", F(left), "\" y2=\"", F(py(v)),
                    "\"/>\n");
  }
  absl::StrAppend(&s, "</g>\n<g id=\"tick-labels\" font-size=\"", F(kTickFont),
                  "\" fill=\"#000000\">\n");
  for (int k = 0; k <= 10; k += 2) {
    const double v = k / 10.0;
    const std::string text = k == 0    ? "0"
                             : k == 10 ? "1"
                                       : absl::StrFormat("%.1f", v);
    absl::StrAppend(&s, "<text x=\"", F(px(v)), "\" y=\"",
                    F(top + ph + 8 + kTickFont), "\" text-anchor=\"middle\">",
                    text, "</text>\n", "<text x=\"", F(left - 8), "\" y=\"",
                    F(py(v) + kTickFont * 0.35), "\" text-anchor=\"end\">",
                    text, "</text>\n");
  }
  absl::StrAppend(
      &s, "</g>\n<g id=\"axis-labels\" font-size=\"", F(kLabelFont),
      "\" fill=\"#000000\">\n", "<text x=\"", F(left + pw / 2), "\" y=\"",
      F(height - 14), "\" text-anchor=\"middle\">Recall</text>\n",
      "<text transform=\"translate(", F(18), " ", F(top + ph / 2),
      ") rotate(-90)\" text-anchor=\"middle\">Precision</text>\n</g>\n");

  // Curves, with a marker at each of the 20 recall levels.
  std::vector<std::string> labels;
  for (size_t i = 0; i < series.size(); ++i) {
    const PrSeries& c = series[i];
    const char* colour = kColours[i % kStyles];
    const char* dash = kDashes[i % kStyles];
    const auto marker = static_cast<Marker>(i % kStyles);
    std::string label = c.label;
    if (o.ap_in_legend) {
      const double ap =
          std::accumulate(c.precision.begin(), c.precision.end(), 0.0) /
          kRecallLevels;
      label = absl::StrCat(label, label.empty() ? "" : " ", "(AP ",
                           absl::StrFormat("%.3f", ap), ")");
    }
    labels.push_back(label);
    absl::StrAppend(
        &s, "<g class=\"curve\" id=\"curve-", i + 1,
        "\" clip-path=\"url(#plot-area)\">", "<title>", XmlEscape(label),
        "</title>\n<polyline fill=\"none\" stroke=\"", colour,
        "\" stroke-width=\"1.8\" stroke-linejoin=\"round\"",
        *dash ? absl::StrCat(" stroke-dasharray=\"", dash, "\"") : "",
        " points=\"");
    for (int l = 0; l < kRecallLevels; ++l) {
      const double p = std::clamp(c.precision[l], 0.0, 1.0);
      absl::StrAppend(&s, l ? " " : "", F(px(RecallLevel(l))), ",", F(py(p)));
    }
    absl::StrAppend(&s, "\"/>\n");
    for (int l = 0; l < kRecallLevels; ++l) {
      const double p = std::clamp(c.precision[l], 0.0, 1.0);
      absl::StrAppend(&s, MarkerSvg(marker, px(RecallLevel(l)), py(p), colour));
    }
    absl::StrAppend(&s, "\n</g>\n");
  }

  // Legend: top right inside the frame, on white so grid lines do not cross it.
  if (!series.empty()) {
    const double row = kLegendFont * 1.55, sample = 30, pad = 8;
    double text_w = 0;
    for (const std::string& l : labels)
      text_w = std::max(text_w, TextWidth(l, kLegendFont));
    const double lw = pad + sample + 6 + text_w + pad;
    const double lh = pad * 2 + row * series.size() - (row - kLegendFont);
    const double lx = left + pw - lw - 8, ly = top + 8;
    absl::StrAppend(
        &s, "<g id=\"legend\" font-size=\"", F(kLegendFont), "\">\n<rect x=\"",
        F(lx), "\" y=\"", F(ly), "\" width=\"", F(lw), "\" height=\"", F(lh),
        "\" fill=\"#ffffff\" fill-opacity=\"0.92\" stroke=\"#808080\" "
        "stroke-width=\"0.8\"/>\n");
    for (size_t i = 0; i < series.size(); ++i) {
      const char* colour = kColours[i % kStyles];
      const char* dash = kDashes[i % kStyles];
      const double y = ly + pad + kLegendFont / 2 + row * i;
      absl::StrAppend(
          &s, "<line x1=\"", F(lx + pad), "\" y1=\"", F(y), "\" x2=\"",
          F(lx + pad + sample), "\" y2=\"", F(y), "\" stroke=\"", colour,
          "\" stroke-width=\"1.8\"",
          *dash ? absl::StrCat(" stroke-dasharray=\"", dash, "\"") : "", "/>",
          MarkerSvg(static_cast<Marker>(i % kStyles), lx + pad + sample / 2, y,
                    colour),
          "<text x=\"", F(lx + pad + sample + 6), "\" y=\"",
          F(y + kLegendFont * 0.35), "\">", XmlEscape(labels[i]), "</text>\n");
    }
    absl::StrAppend(&s, "</g>\n");
  }
  absl::StrAppend(&s, "</svg>\n");
  return s;
}

absl::Status WritePrPlotSvg(const std::vector<PrSeries>& series,
                            const std::string& path,
                            const PrPlotOptions& options) {
  const std::string svg = RenderPrPlotSvg(series, options);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) {
    return absl::FailedPreconditionError(
        absl::StrCat("cannot create ", path, ": ", std::strerror(errno)));
  }
  out << svg;
  out.close();
  if (!out) return absl::DataLossError(absl::StrCat("cannot write ", path));
  return absl::OkStatus();
}

}  // namespace radish::eval
