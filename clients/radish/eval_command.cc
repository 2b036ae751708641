// radish eval: retrieval metrics of a distance matrix under the Princeton
// Shape Benchmark conventions (spec §4). The maths is in eval/ (radish_eval);
// this file reads the inputs, calls Evaluate() and prints. The matrix comes
// from --from_matrix, or else from radish-index: one exact Search by id per
// model of the class file (k = every stored model), so the index computes
// every distance with its global normalisers. --descriptor picks the
// component (global, local) of a hybrid index, or names the baseline the
// index must hold (docs/baselines.md). --baseline LABEL=M.f32 evaluates
// other matrices of the same models beside it, in the same tables, JSON lines
// and plot; --per_class adds the per-class table, --html the page of
// html/eval_report.h (thumbnails from the extractor: see RunEval).
//
// Exit status: 0 done; 1 an input could not be read or is invalid (malformed
// class file, unknown model, wrong matrix size, NaN, a model not stored) or
// an output could not be written or radish-index failed; 2 the command line is
// wrong.
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "clients/radish/cli_common.h"
#include "clients/radish/commands.h"
#include "clients/radish/descriptor_choice.h"
#include "clients/radish/eval/cla.h"
#include "clients/radish/eval/distance_matrix.h"
#include "clients/radish/eval/metrics.h"
#include "clients/radish/eval/pr_plot.h"
#include "clients/radish/eval/results_json.h"
#include "clients/radish/eval/results_table.h"
#include "clients/radish/eval/worst_queries.h"
#include "clients/radish/html/eval_report.h"
#include "clients/radish/profile.h"
#include "clients/radish/stored_thumbnail.h"

namespace radish::cli {
namespace {

constexpr char kEvalUsage[] =
    "usage: radish eval --cla F.cla [--models LIST] [--from_matrix M.f32 | "
    "--matrix OUT.f32]\n"
    "                   [--descriptor hybrid|global|local|d2|shell|sector|"
    "spider]\n"
    "                   [--weight_local W] [--context_k K] [--label NAME]\n"
    "                   [--baseline LABEL=M.f32,...] [--per_class]\n"
    "                   [--json] [--out results.json] [--plot pr.svg]\n"
    "                   [--html report.html [--worst N]]\n"
    "example:\n"
    "  radish eval --cla shapes-dev.cla --matrix radish.f32 --json   "
    "(the stored models)\n"
    "  radish eval --cla shapes-dev.cla --models models.txt \\\n"
    "      --from_matrix baselines/lightfield-v1.8.f32 --out lightfield.json "
    "--plot pr.svg\n"
    "  radish eval --cla shapes-dev.cla --from_matrix radish.f32 \\\n"
    "      --baseline lightfield=baselines/lightfield-v1.8.f32 --per_class "
    "--html report.html";

// --baseline LABEL=PATH, read before anything else is.
struct Baseline {
  std::string label;
  std::string path;
};

// The --baseline values as baselines; InvalidArgument for a malformed one or
// a label given twice.
absl::StatusOr<std::vector<Baseline>> ParseBaselines(
    const std::vector<std::string>& values) {
  std::vector<Baseline> baselines;
  for (const std::string& v : values) {
    std::vector<std::string> parts = absl::StrSplit(v, absl::MaxSplits('=', 1));
    if (parts.size() != 2 || parts[0].empty() || parts[1].empty()) {
      return absl::InvalidArgumentError(
          absl::StrCat("--baseline wants LABEL=PATH (e.g. "
                       "lightfield=baselines/lightfield-v1.8.f32), not '",
                       v, "'"));
    }
    for (const Baseline& b : baselines) {
      if (b.label == parts[0]) {
        return absl::InvalidArgumentError(
            absl::StrCat("--baseline label '", b.label, "' is given twice"));
      }
    }
    baselines.push_back({std::move(parts[0]), std::move(parts[1])});
  }
  return baselines;
}

void PrintTables(const std::vector<eval::Results>& results, bool per_class,
                 std::ostream& out) {
  out << eval::FormatMetricsTable(results);
  if (per_class) out << "\nper class:\n" << eval::FormatPerClassTable(results);
  out << "\n" << eval::FormatPrTable(results);
}

// The exact all-pairs hybrid distances of the stored `models`, in that order:
// one exact Search by id per model with k = every stored model, so the index
// does all the maths (global normalisers included).
absl::StatusOr<eval::DistanceMatrix> MatrixFromIndex(
    const EvalOptions& options, const std::vector<std::string>& models,
    std::string* label, std::string* ranking) {
  IndexClient index = MakeIndexClient(options.common.services);
  absl::StatusOr<v1::StatsResponse> stats = index.Stats();
  if (!stats.ok()) return stats.status();
  absl::StatusOr<ChosenProfile> chosen =
      ChooseProfile(options.common.profile, &*stats);
  if (!chosen.ok()) return chosen.status();
  const DescriptorChoice& descriptor = chosen->descriptor;
  *label = descriptor.name == "hybrid" ? "radish" : descriptor.name;
  *ranking = absl::StrCat("exact search of radish-index at ", index.address(),
                          ", descriptor ", descriptor.name, ", profile ",
                          chosen->profile.name);
  if (absl::Status s = CheckIndexHolds(descriptor, *stats); !s.ok()) {
    return absl::Status(
        s.code(),
        absl::StrCat("radish-index at ", index.address(), ": ", s.message()));
  }
  if (stats->count() > stats->max_k()) {
    return absl::FailedPreconditionError(absl::StrCat(
        "radish-index at ", index.address(), " holds ", stats->count(),
        " models but returns at most ", stats->max_k(),
        " results a search; restart it with a larger --max_k"));
  }
  absl::flat_hash_map<std::string, size_t> column;
  for (size_t j = 0; j < models.size(); ++j) column[models[j]] = j;
  eval::DistanceMatrix matrix(models.size());
  for (size_t i = 0; i < models.size(); ++i) {
    v1::SearchRequest request;
    request.set_id(models[i]);
    request.set_k(static_cast<uint32_t>(stats->count()));
    request.set_exact(true);
    request.set_normalisation(v1::NORMALISATION_GLOBAL);
    // A baseline's hybrid distance is d_g / M_g: its one component.
    request.set_component(descriptor.component);
    if (absl::Status r = SetRanking(options.common.profile, *chosen, &request);
        !r.ok()) {
      return r;
    }
    std::vector<bool> seen(models.size(), false);
    absl::Status s = index.Search(request, [&](const v1::SearchResult& r) {
      auto it = column.find(r.id());
      if (it == column.end()) return;  // stored but not evaluated
      matrix.at(i, it->second) = static_cast<float>(r.distance());
      seen[it->second] = true;
    });
    if (!s.ok()) {
      if (s.code() == absl::StatusCode::kNotFound) {
        return absl::NotFoundError(absl::StrCat(
            "model '", models[i],
            "' of the class file is not stored in "
            "radish-index at ",
            index.address(),
            "; ingest it first (radish ingest) or pass --models LIST"));
      }
      return absl::Status(s.code(), absl::StrCat("searching with '", models[i],
                                                 "': ", s.message()));
    }
    for (size_t j = 0; j < models.size(); ++j) {
      if (!seen[j]) {
        return absl::NotFoundError(absl::StrCat(
            "model '", models[j],
            "' of the class file is not stored in "
            "radish-index at ",
            index.address(),
            "; ingest it first (radish ingest) or pass --models LIST"));
      }
    }
  }
  return matrix;
}

}  // namespace

// Thumbnails on the --html page: each model's stored path (its payload)
// drawn by radish-extractor; the page builder asks once per model.
int RunEval(const EvalOptions& options, const Args& args, const CommandIo& io) {
  const std::string& cla_path = options.cla;
  const std::string& models_path = options.models;
  const std::string& matrix_in = options.from_matrix;
  const std::string& matrix_out = options.matrix;
  const std::string& plot_path = options.plot;
  const std::string& out_path = options.common.out;
  if (!args.empty()) {
    return Fail(
        io, "eval",
        absl::StrCat("unexpected argument '", args[0], "'\n", kEvalUsage), 2);
  }
  if (cla_path.empty())
    return Fail(io, "eval", absl::StrCat("--cla is required\n", kEvalUsage), 2);
  if (!matrix_in.empty() && !matrix_out.empty()) {
    return Fail(io, "eval",
                "--matrix writes the matrix computed from the stored models; "
                "it cannot be "
                "combined with --from_matrix",
                2);
  }
  if (options.worst < 0) {
    return Fail(
        io, "eval",
        absl::StrCat("--worst wants 0 or more queries, not ", options.worst),
        2);
  }
  absl::StatusOr<std::vector<Baseline>> baselines =
      ParseBaselines(options.baselines);
  if (!baselines.ok()) {
    return Fail(io, "eval",
                absl::StrCat(baselines.status().message(), "\n", kEvalUsage),
                2);
  }
  absl::StatusOr<eval::Classification> cla = eval::ReadClaFile(cla_path);
  if (!cla.ok())
    return Fail(io, "eval", std::string(cla.status().message()), 1);
  std::vector<std::string> models;
  if (models_path.empty()) {
    models = cla->ModelsInOrder();
  } else {
    absl::StatusOr<std::vector<std::string>> list =
        eval::ReadModelListFile(models_path);
    if (!list.ok())
      return Fail(io, "eval", std::string(list.status().message()), 1);
    models = *std::move(list);
    for (size_t i = 0; i < models.size(); ++i) {
      if (!cla->ClassOf(models[i])) {
        return Fail(
            io, "eval",
            absl::StrCat(models_path, " line ", i + 1, " (model '", models[i],
                         "'): not in the class file ", cla_path),
            1);
      }
    }
    if (models.size() < cla->model_count()) {
      io.err << absl::StrFormat(
          "radish eval: note: %zu of the class file's %zu models are not in "
          "%s and are left out (class sizes count listed models only)\n",
          cla->model_count() - models.size(), cla->model_count(), models_path);
    }
  }

  if (absl::Status s = CheckProfileFlags(options.common.profile); !s.ok()) {
    return Fail(io, "eval", std::string(s.message()), 2);
  }
  // The baselines first: a bad one fails before the index is asked.
  std::vector<eval::Evaluation> baseline_evals;
  for (const Baseline& b : *baselines) {
    absl::StatusOr<eval::DistanceMatrix> m =
        eval::ReadDistanceMatrixFile(b.path, models.size());
    absl::StatusOr<eval::Evaluation> ev =
        m.ok() ? eval::Evaluate(*m, *cla, models)
               : absl::StatusOr<eval::Evaluation>(m.status());
    if (!ev.ok()) {
      return Fail(io, "eval",
                  absl::StrCat("--baseline ", b.label, "=", b.path, ": ",
                               ev.status().message()),
                  1);
    }
    baseline_evals.push_back(*std::move(ev));
  }
  std::string index_label, ranking;
  absl::StatusOr<eval::DistanceMatrix> matrix =
      matrix_in.empty()
          ? MatrixFromIndex(options, models, &index_label, &ranking)
          : eval::ReadDistanceMatrixFile(matrix_in, models.size());
  if (!matrix.ok())
    return Fail(io, "eval", std::string(matrix.status().message()), 1);
  if (!matrix_out.empty()) {
    absl::Status s = eval::WriteDistanceMatrixFile(*matrix, matrix_out);
    if (!s.ok()) return Fail(io, "eval", std::string(s.message()), 1);
  }
  const std::string source =
      matrix_in.empty() ? "radish-index at " + options.common.services.index
                        : matrix_in;
  if (!matrix_in.empty()) ranking = "the distances in " + matrix_in;
  absl::StatusOr<eval::Evaluation> ev = eval::Evaluate(*matrix, *cla, models);
  if (!ev.ok()) {
    return Fail(io, "eval", absl::StrCat(source, ": ", ev.status().message()),
                1);
  }

  std::string label = options.label;
  if (label.empty()) {
    label = matrix_in.empty()
                ? index_label
                : std::filesystem::path(matrix_in).stem().string();
  }
  std::vector<eval::Results> results = {eval::ResultsFrom(*ev, label)};
  results[0].cla = cla_path;
  results[0].matrix = matrix_in.empty() ? matrix_out : matrix_in;
  for (size_t i = 0; i < baselines->size(); ++i) {
    const Baseline& b = (*baselines)[i];
    if (b.label == label) {
      return Fail(io, "eval",
                  absl::StrCat("--baseline label '", b.label,
                               "' is the main result's label too; pick "
                               "another (or --label)"),
                  2);
    }
    results.push_back(eval::ResultsFrom(baseline_evals[i], b.label));
    results.back().cla = cla_path;
    results.back().matrix = b.path;
  }
  std::string json;
  for (eval::Results r : results) {
    if (!options.per_class) r.per_class.clear();
    absl::StrAppend(&json, eval::ResultsToJson(r), "\n");
  }

  if (!out_path.empty()) {
    std::ofstream out(out_path, std::ios::binary | std::ios::trunc);
    out << json;
    out.close();
    if (!out) return Fail(io, "eval", "cannot write " + out_path, 1);
  }
  if (!plot_path.empty()) {
    std::vector<eval::PrSeries> series;
    for (const eval::Results& r : results)
      series.push_back({r.label, r.metrics.pr});
    absl::Status s = eval::WritePrPlotSvg(series, plot_path);
    if (!s.ok()) return Fail(io, "eval", std::string(s.message()), 1);
  }
  if (!options.html.empty()) {
    EvalReport report;
    report.cla = cla_path;
    report.models = static_cast<int>(models.size());
    report.ranking = ranking;
    report.results = results;
    report.worst =
        eval::WorstQueries(*ev, *matrix, *cla, models, options.worst);
    // Thumbnails are drawn from the index's stored paths, so only when the
    // index gave the distances: a --from_matrix file may not be the index's.
    const ServiceOptions& services = options.common.services;
    IndexClient index = MakeIndexClient(services);
    ExtractorClient extractor(services.extractor, CallDeadline(services),
                              services.security);
    ThumbnailSource thumbnails = nullptr;
    if (matrix_in.empty()) {
      thumbnails = [&](std::string_view id) {
        return StoredThumbnailPng(extractor, index, std::string(id));
      };
    } else {
      report.no_thumbnails_reason =
          "no thumbnails: the distances come from --from_matrix, not from "
          "radish-index's stored models";
    }
    absl::Status s = WriteEvalReportHtml(report, options.html, thumbnails);
    if (!s.ok()) return Fail(io, "eval", std::string(s.message()), 1);
  }
  if (options.common.json) {
    io.out << json;
  } else {
    PrintTables(results, options.per_class, io.out);
    std::string files;
    if (!out_path.empty()) absl::StrAppend(&files, "results: ", out_path, "\n");
    if (!plot_path.empty()) absl::StrAppend(&files, "plot: ", plot_path, "\n");
    if (!options.html.empty())
      absl::StrAppend(&files, "report: ", options.html, "\n");
    if (!files.empty()) io.out << "\n" << files;
  }
  return 0;
}

}  // namespace radish::cli
