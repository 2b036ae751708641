#include "clients/radish/eval/results_table.h"

#include <algorithm>

#include "absl/container/flat_hash_map.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace radish::eval {
namespace {

// `name` cut to `width` characters, ending in "..." when cut.
std::string Fit(const std::string& name, size_t width) {
  if (name.size() <= width) return name;
  return name.substr(0, width - 3) + "...";
}

// The width of a column of `names`: at least `minimum`, at most
// kMaxNameWidth.
size_t ColumnWidth(const std::vector<std::string>& names, size_t minimum) {
  size_t width = minimum;
  for (const std::string& n : names) width = std::max(width, n.size());
  return std::min(width, static_cast<size_t>(kMaxNameWidth));
}

std::vector<std::string> Labels(const std::vector<Results>& results) {
  std::vector<std::string> labels;
  for (const Results& r : results) labels.push_back(r.label);
  return labels;
}

}  // namespace

std::string FormatMetricsTable(const std::vector<Results>& results) {
  const int w = static_cast<int>(ColumnWidth(Labels(results), 20));
  std::string s =
      absl::StrFormat("%-*s %7s %7s %7s %7s %7s %7s %8s %7s\n", w, "label",
                      "NN", "FT", "ST", "E", "DCG", "AP", "queries", "models");
  for (const Results& r : results) {
    const Scores& m = r.metrics;
    absl::StrAppend(
        &s,
        absl::StrFormat("%-*s %7.4f %7.4f %7.4f %7.4f %7.4f %7.4f %8d %7d\n", w,
                        Fit(r.label, w), m.nn, m.ft, m.st, m.e, m.dcg, m.ap,
                        r.queries, r.models));
  }
  for (const Results& r : results) {
    if (r.skipped == 0) continue;
    absl::StrAppend(&s, "(", results.size() > 1 ? r.label + ": " : "",
                    r.skipped, " models skipped as queries: alone in their ",
                    "class)\n");
  }
  return s;
}

std::string FormatPrTable(const std::vector<Results>& results) {
  const bool one = results.size() == 1;
  const int w = static_cast<int>(one ? std::string("precision").size()
                                     : ColumnWidth(Labels(results), 9));
  std::string s = "interpolated precision at recall:\n";
  for (int half = 0; half < 2; ++half) {
    absl::StrAppend(&s, absl::StrFormat("  %-*s", w, "recall"));
    for (int l = half * 10; l < half * 10 + 10; ++l)
      absl::StrAppend(&s, absl::StrFormat(" %6.2f", RecallLevel(l)));
    absl::StrAppend(&s, "\n");
    for (const Results& r : results) {
      absl::StrAppend(&s, absl::StrFormat("  %-*s", w,
                                          one ? "precision" : Fit(r.label, w)));
      for (int l = half * 10; l < half * 10 + 10; ++l)
        absl::StrAppend(&s, absl::StrFormat(" %6.4f", r.metrics.pr[l]));
      absl::StrAppend(&s, "\n");
    }
  }
  return s;
}

std::string FormatPerClassTable(const std::vector<Results>& results) {
  if (results.empty()) return "";
  const std::vector<ClassResult>& classes = results[0].per_class;
  std::vector<std::string> names;
  for (const ClassResult& c : classes) names.push_back(c.name);
  const int cw = static_cast<int>(ColumnWidth(names, 5));
  const bool several = results.size() > 1;
  const int lw =
      several ? static_cast<int>(ColumnWidth(Labels(results), 5)) : 0;
  // Each result's classes by name, so a result is matched class by class.
  std::vector<absl::flat_hash_map<std::string, const ClassResult*>> by_name(
      results.size());
  for (size_t i = 0; i < results.size(); ++i) {
    for (const ClassResult& c : results[i].per_class) by_name[i][c.name] = &c;
  }

  std::string s = absl::StrFormat("%-*s %5s", cw, "class", "size");
  if (several) absl::StrAppend(&s, absl::StrFormat("  %-*s", lw, "label"));
  absl::StrAppend(
      &s, absl::StrFormat(" %7s %7s %7s %7s\n", "NN", "FT", "ST", "DCG"));
  for (const ClassResult& c : classes) {
    for (size_t i = 0; i < results.size(); ++i) {
      if (i == 0) {
        absl::StrAppend(
            &s, absl::StrFormat("%-*s %5d", cw, Fit(c.name, cw), c.size));
      } else {
        absl::StrAppend(&s, absl::StrFormat("%-*s %5s", cw, "", ""));
      }
      if (several) {
        absl::StrAppend(
            &s, absl::StrFormat("  %-*s", lw, Fit(results[i].label, lw)));
      }
      const auto it = by_name[i].find(c.name);
      if (it == by_name[i].end()) {
        absl::StrAppend(
            &s, absl::StrFormat(" %7s %7s %7s %7s\n", "-", "-", "-", "-"));
        continue;
      }
      const Scores& m = it->second->mean;
      absl::StrAppend(&s, absl::StrFormat(" %7.4f %7.4f %7.4f %7.4f\n", m.nn,
                                          m.ft, m.st, m.dcg));
    }
  }
  return s;
}

}  // namespace radish::eval
