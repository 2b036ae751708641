// The page `radish eval --html` writes: one self-contained HTML file (inline
// CSS, the PR plot as inline SVG, thumbnails as data: URIs; no scripts, no
// files beside it) with
//   - a title naming the class file, the model count, the label and the
//     ranking evaluated;
//   - the overall metrics of every result (the first, then its baselines),
//     the best value of each column highlighted;
//   - the PR plot with every result's curve;
//   - the per-class table: NN, FT, ST and DCG of each result side by side,
//     the best of each metric in a row highlighted;
//   - the worst queries of the first result (eval/worst_queries.h), each with
//     its top hits, right or wrong, and thumbnails.
//
// Needs no service: thumbnails come from a callback (the CLI's would render
// the stored mesh), and without one, or when it fails for a model, the page
// shows a placeholder box with the reason. Pure apart from the callback.
#ifndef RADISH_CLIENTS_RADISH_HTML_EVAL_REPORT_H_
#define RADISH_CLIENTS_RADISH_HTML_EVAL_REPORT_H_

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "clients/radish/eval/results_json.h"
#include "clients/radish/eval/worst_queries.h"

namespace radish::cli {

// PNG bytes of a thumbnail of model `id`, or why there is none.
using ThumbnailSource =
    std::function<absl::StatusOr<std::string>(std::string_view id)>;

struct EvalReport {
  std::string cla;      // the class file, as given
  int models = 0;       // models evaluated
  std::string ranking;  // how results[0] was ranked, one line
  // The first is the result the page is about; the others are its
  // baselines. Each with per_class (ResultsFrom fills it).
  std::vector<eval::Results> results;
  std::vector<eval::WorstQuery> worst;  // of results[0], lowest DCG first
  // Shown in every thumbnail's place when `thumbnails` is empty.
  std::string no_thumbnails_reason = "thumbnails need an extractor";
};

std::string RenderEvalReportHtml(const EvalReport& report,
                                 const ThumbnailSource& thumbnails = nullptr);

// Writes the page to `path`; an error names the file.
absl::Status WriteEvalReportHtml(const EvalReport& report,
                                 const std::string& path,
                                 const ThumbnailSource& thumbnails = nullptr);

}  // namespace radish::cli

#endif  // RADISH_CLIENTS_RADISH_HTML_EVAL_REPORT_H_
