// radish plot A.json B.json ... --out pr.svg: the PR curves of several
// `radish eval` results on one plot (eval/pr_plot.h).
//
// Exit status: 0 done; 1 a file could not be read or written; 2 the command
// line is wrong.
#include <filesystem>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "clients/radish/commands.h"
#include "clients/radish/eval/pr_plot.h"
#include "clients/radish/eval/results_json.h"

namespace radish::cli {
namespace {

constexpr char kPlotUsage[] =
    "usage: radish plot RESULTS.json... --out pr.svg\n"
    "example:\n"
    "  radish eval --cla shapes-dev.cla --from_matrix lightfield.f32 --out "
    "lightfield.json\n"
    "  radish eval --cla shapes-dev.cla --from_matrix shapesph.f32 --out "
    "shapesph.json\n"
    "  radish plot lightfield.json shapesph.json --out pr.svg";

}  // namespace

int RunPlot(const CommonOptions& options, const Args& files,
            const CommandIo& io) {
  const std::string& out = options.out;
  if (files.empty() || out.empty()) {
    return Fail(io, "plot",
                absl::StrCat(files.empty() ? "name at least one results file"
                                           : "--out FILE.svg is required",
                             "\n", kPlotUsage),
                2);
  }
  std::vector<eval::PrSeries> series;
  for (const std::string& file : files) {
    absl::StatusOr<std::vector<eval::Results>> results =
        eval::ReadResultsJsonFile(file);
    if (!results.ok())
      return Fail(io, "plot", std::string(results.status().message()), 1);
    for (eval::Results& r : *results) {
      if (r.label.empty())
        r.label = std::filesystem::path(file).stem().string();
      series.push_back({r.label, r.metrics.pr});
    }
  }
  absl::Status s = eval::WritePrPlotSvg(series, out);
  if (!s.ok()) return Fail(io, "plot", std::string(s.message()), 1);
  io.out << out << ": " << series.size() << " curve"
         << (series.size() == 1 ? "" : "s") << "\n";
  return 0;
}

}  // namespace radish::cli
