// The SVG is checked as XML by a small well-formedness checker (elements
// nest and close, attributes are quoted, entities are known), then for its
// structure: one <svg> root, one polyline per curve, a legend entry per label.
#include "clients/radish/eval/pr_plot.h"

#include <cctype>
#include <map>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace radish::eval {
namespace {

using ::testing::HasSubstr;

struct Element {
  std::string name;
  std::map<std::string, std::string> attributes;
  std::string text;  // character data directly inside, entities decoded
  std::vector<int> children;
  int parent = -1;
};

// Parses `xml` into elements (index 0 = the root). Returns an error message
// or "" when well-formed.
std::string ParseXml(const std::string& xml, std::vector<Element>& out) {
  size_t i = 0;
  std::vector<int> open;
  bool root_closed = false;
  const auto decode = [](const std::string& s, std::string& into) -> bool {
    for (size_t k = 0; k < s.size(); ++k) {
      if (s[k] == '<') return false;
      if (s[k] != '&') {
        into.push_back(s[k]);
        continue;
      }
      const size_t semi = s.find(';', k);
      if (semi == std::string::npos) return false;
      const std::string e = s.substr(k + 1, semi - k - 1);
      static const std::map<std::string, char> kEntities = {{"amp", '&'},
                                                            {"lt", '<'},
                                                            {"gt", '>'},
                                                            {"quot", '"'},
                                                            {"apos", '\''}};
      auto it = kEntities.find(e);
      if (it == kEntities.end()) return false;
      into.push_back(it->second);
      k = semi;
    }
    return true;
  };
  while (i < xml.size()) {
    if (xml[i] != '<') {
      const size_t next = xml.find('<', i);
      const std::string chunk = xml.substr(i, next - i);
      std::string text;
      if (!decode(chunk, text))
        return "bad character data near byte " + std::to_string(i);
      if (open.empty()) {
        for (char c : text) {
          if (!std::isspace(static_cast<unsigned char>(c)))
            return "text outside the root";
        }
      } else {
        out[open.back()].text += text;
      }
      if (next == std::string::npos) break;
      i = next;
      continue;
    }
    if (xml.compare(i, 5, "<?xml") == 0) {
      if (i != 0) return "XML declaration not at the start";
      i = xml.find("?>", i);
      if (i == std::string::npos) return "unterminated declaration";
      i += 2;
      continue;
    }
    if (xml.compare(i, 2, "</") == 0) {
      const size_t end = xml.find('>', i);
      if (end == std::string::npos) return "unterminated end tag";
      const std::string name = xml.substr(i + 2, end - i - 2);
      if (open.empty() || out[open.back()].name != name)
        return "mismatched </" + name + ">";
      open.pop_back();
      if (open.empty()) root_closed = true;
      i = end + 1;
      continue;
    }
    // A start tag.
    size_t k = i + 1;
    std::string name;
    while (k < xml.size() &&
           (std::isalnum(static_cast<unsigned char>(xml[k])) || xml[k] == '-' ||
            xml[k] == ':' || xml[k] == '_')) {
      name.push_back(xml[k++]);
    }
    if (name.empty()) return "bad tag at byte " + std::to_string(i);
    if (root_closed || (open.empty() && !out.empty()))
      return "a second root element";
    Element e;
    e.name = name;
    e.parent = open.empty() ? -1 : open.back();
    bool self_closing = false;
    while (true) {
      while (k < xml.size() && std::isspace(static_cast<unsigned char>(xml[k])))
        ++k;
      if (k >= xml.size()) return "unterminated tag <" + name;
      if (xml[k] == '>') {
        ++k;
        break;
      }
      if (xml.compare(k, 2, "/>") == 0) {
        k += 2;
        self_closing = true;
        break;
      }
      std::string attr;
      while (k < xml.size() && xml[k] != '=' &&
             !std::isspace(static_cast<unsigned char>(xml[k])))
        attr.push_back(xml[k++]);
      if (k >= xml.size() || xml[k] != '=' || k + 1 >= xml.size() ||
          xml[k + 1] != '"')
        return "attribute " + attr + " of <" + name + "> is not name=\"value\"";
      const size_t close = xml.find('"', k + 2);
      if (close == std::string::npos) return "unterminated attribute";
      std::string value;
      if (!decode(xml.substr(k + 2, close - k - 2), value))
        return "bad attribute " + attr;
      if (!e.attributes.emplace(attr, value).second)
        return "duplicate attribute " + attr;
      k = close + 1;
    }
    const int index = static_cast<int>(out.size());
    if (e.parent >= 0) out[e.parent].children.push_back(index);
    out.push_back(std::move(e));
    if (self_closing) {
      if (open.empty()) root_closed = true;
    } else {
      open.push_back(index);
    }
    i = k;
  }
  if (!open.empty()) return "<" + out[open.back()].name + "> is never closed";
  if (out.empty()) return "no element";
  return "";
}

std::vector<const Element*> All(const std::vector<Element>& doc,
                                const std::string& name) {
  std::vector<const Element*> found;
  for (const Element& e : doc) {
    if (e.name == name) found.push_back(&e);
  }
  return found;
}

PrCurve Curve(double start, double step) {
  PrCurve c;
  for (int l = 0; l < kRecallLevels; ++l)
    c[l] = std::max(0.0, start - step * l);
  return c;
}

TEST(PrPlot, IsWellFormedWithACurveAndALegendEntryPerSeries) {
  const std::vector<PrSeries> series = {
      {"LightField v1.8", Curve(0.8, 0.03)},
      {"ShapeSPH", Curve(0.75, 0.03)},
      {"radish <hybrid> & \"cpca\"", Curve(0.9, 0.02)}};
  const std::string svg = RenderPrPlotSvg(series);
  std::vector<Element> doc;
  ASSERT_EQ(ParseXml(svg, doc), "") << svg;
  ASSERT_EQ(doc[0].name, "svg");
  EXPECT_EQ(doc[0].attributes["xmlns"], "http://www.w3.org/2000/svg");
  EXPECT_EQ(All(doc, "svg").size(), 1u);
  EXPECT_EQ(All(doc, "polyline").size(), 3u);
  for (const Element* p : All(doc, "polyline")) {
    // 20 points "x,y" separated by spaces.
    const std::string& pts = p->attributes.at("points");
    EXPECT_EQ(std::count(pts.begin(), pts.end(), ','), kRecallLevels);
  }
  // Distinct colours and dash patterns.
  const auto lines = All(doc, "polyline");
  EXPECT_NE(lines[0]->attributes.at("stroke"),
            lines[1]->attributes.at("stroke"));
  EXPECT_NE(lines[1]->attributes.at("stroke"),
            lines[2]->attributes.at("stroke"));
  EXPECT_EQ(lines[0]->attributes.count("stroke-dasharray"), 0u);
  EXPECT_NE(lines[1]->attributes.at("stroke-dasharray"),
            lines[2]->attributes.at("stroke-dasharray"));

  // The legend: a <g id="legend"> with one text per series, AP included.
  const Element* legend = nullptr;
  for (const Element& e : doc) {
    if (e.name == "g" && e.attributes.count("id") &&
        e.attributes.at("id") == "legend")
      legend = &e;
  }
  ASSERT_NE(legend, nullptr);
  std::vector<std::string> texts;
  for (int c : legend->children) {
    if (doc[c].name == "text") texts.push_back(doc[c].text);
  }
  ASSERT_EQ(texts.size(), 3u);
  EXPECT_THAT(texts[0], HasSubstr("LightField v1.8 (AP "));
  EXPECT_EQ(texts[1].rfind("ShapeSPH (AP ", 0), 0u);
  EXPECT_THAT(
      texts[2],
      HasSubstr("radish <hybrid> & \"cpca\""));  // escaped, decoded back

  // Axis titles and tick labels.
  std::vector<std::string> all_text;
  for (const Element* t : All(doc, "text")) all_text.push_back(t->text);
  EXPECT_THAT(all_text, ::testing::Contains("Recall"));
  EXPECT_THAT(all_text, ::testing::Contains("Precision"));
  EXPECT_THAT(all_text, ::testing::Contains("0.4"));
  EXPECT_GE(std::count(all_text.begin(), all_text.end(), "1"),
            2);  // both axes end at 1
}

TEST(PrPlot, PointsFollowTheRecallLevels) {
  PrCurve c;
  c.fill(0.5);
  c[0] = 1.0;
  PrPlotOptions o;
  o.title = "t";
  const std::string svg = RenderPrPlotSvg({{"x", c}}, o);
  std::vector<Element> doc;
  ASSERT_EQ(ParseXml(svg, doc), "");
  const std::string pts = All(doc, "polyline")[0]->attributes.at("points");
  // First point: recall 0.05, precision 1 (the top of the frame); later ones
  // share one y (precision 0.5), and x grows in equal steps.
  std::vector<std::pair<double, double>> xy;
  for (size_t p = 0; p < pts.size();) {
    size_t comma = pts.find(',', p), space = pts.find(' ', comma);
    xy.emplace_back(std::stod(pts.substr(p, comma - p)),
                    std::stod(pts.substr(comma + 1, space - comma - 1)));
    p = space == std::string::npos ? pts.size() : space + 1;
  }
  ASSERT_EQ(xy.size(), 20u);
  EXPECT_LT(xy[0].second, xy[1].second);
  for (int l = 2; l < 20; ++l) {
    EXPECT_NEAR(xy[l].second, xy[1].second, 1e-9);
    EXPECT_NEAR(xy[l].first - xy[l - 1].first, xy[1].first - xy[0].first, 0.02);
  }
}

TEST(PrPlot, EscapesXml) {
  EXPECT_EQ(XmlEscape("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&apos;");
}

}  // namespace
}  // namespace radish::eval
