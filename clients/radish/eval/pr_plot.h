// Precision–recall plots as SVG, for papers: one or more interpolated PR
// curves (spec §4's 20 recall levels) on shared axes from 0 to 1, with ticks,
// tick labels, axis titles, a grid, and a legend. Each curve gets its own
// colour (a colour-blind-safe palette), dash pattern and marker, so the plot
// still reads in grey-scale print.
//
// Pure functions; the output is a standalone SVG 1.1 document.
#ifndef RADISH_CLIENTS_RADISH_EVAL_PR_PLOT_H_
#define RADISH_CLIENTS_RADISH_EVAL_PR_PLOT_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "clients/radish/eval/metrics.h"

namespace radish::eval {

struct PrSeries {
  std::string label;  // legend text
  PrCurve precision;  // at RecallLevel(0..19)
};

struct PrPlotOptions {
  int width = 560;  // SVG user units (px)
  int height = 440;
  std::string title;         // drawn above the plot when not empty
  bool ap_in_legend = true;  // "label (AP 0.417)"
};

std::string RenderPrPlotSvg(const std::vector<PrSeries>& series,
                            const PrPlotOptions& options = {});
absl::Status WritePrPlotSvg(const std::vector<PrSeries>& series,
                            const std::string& path,
                            const PrPlotOptions& options = {});

// `s` with &, <, >, " and ' escaped for XML text and attributes.
std::string XmlEscape(absl::string_view s);

}  // namespace radish::eval

#endif  // RADISH_CLIENTS_RADISH_EVAL_PR_PLOT_H_
