// baseline_compare: retrieval quality of the paper's baseline descriptors
// (D2, SHELL, SECTOR, SPIDER; services/extractor/descriptor/baselines/) on
// the dev set.
//
//   baseline_compare --dev ../shared/data/shapes-dev [--align none,cpca]
//       [--sigmas 1,5,20] [--matrix_dir DIR] [--json]
//
// Describes every mesh of the class file (in its order) with each baseline,
// fills the all-pairs matrix with the baseline's distance and scores it with
// radish_eval (spec §4). SECTOR and SPIDER depend on the pose and are run once
// per --align value; D2 and SHELL are rotation invariant and run once.
// --sigmas adds rows that score the histogram features with the quadratic
// form at other σ (the registered distance uses kQuadraticFormSigma).
// --matrix_dir writes each matrix as DIR/<row>.f32 (spec §4 format; `radish
// eval --from-matrix` reads it). --json prints one JSON object last.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "clients/radish/eval/cla.h"
#include "clients/radish/eval/distance_matrix.h"
#include "clients/radish/eval/metrics.h"
#include "services/extractor/descriptor/baselines/baseline.h"
#include "services/extractor/descriptor/baselines/shape_histograms.h"
#include "services/extractor/descriptor/mesh/reader.h"
#include "tests/bench/bench_util.h"

ABSL_FLAG(std::string, dev, "../shared/data/shapes-dev",
          "the shapes-dev folder");
ABSL_FLAG(std::string, align, "none,cpca",
          "alignments (none, pca, cpca) for the pose-dependent baselines");
ABSL_FLAG(std::string, sigmas, "",
          "extra quadratic-form σ values for the histogram rows");
ABSL_FLAG(std::string, matrix_dir, "", "write each matrix as DIR/<row>.f32");
ABSL_FLAG(bool, json, false, "print one JSON object as the last line");

namespace radish {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// One described configuration: a baseline under one alignment.
struct Run {
  std::string label;  // "sector/cpca"
  const BaselineSpec* spec;
  std::vector<std::vector<float>> features;  // per model
  double describe_s = 0;
};

HistogramLayout LayoutOf(std::string_view name) {
  if (name == "shell") return kShellLayout;
  if (name == "sector") return kSectorLayout;
  return kSpiderLayout;
}

struct Row {
  std::string label;
  eval::Scores scores;
};

int Main(int argc, char** argv) {
  const std::string dev = absl::GetFlag(FLAGS_dev);
  auto cla = eval::ReadClaFile(dev + "/shapes-dev.cla");
  if (!cla.ok()) {
    std::fprintf(stderr, "baseline_compare: %s\n",
                 cla.status().ToString().c_str());
    return 2;
  }
  std::vector<Alignment> aligns;
  for (absl::string_view a : absl::StrSplit(absl::GetFlag(FLAGS_align), ',',
                                            absl::SkipWhitespace())) {
    Alignment al;
    if (!ParseAlignment(std::string(a), &al)) {
      std::fprintf(stderr, "baseline_compare: --align wants none, pca, cpca\n");
      return 2;
    }
    aligns.push_back(al);
  }
  std::vector<double> sigmas;
  for (absl::string_view s : absl::StrSplit(absl::GetFlag(FLAGS_sigmas), ',',
                                            absl::SkipWhitespace())) {
    double v;
    if (!absl::SimpleAtod(s, &v) || !(v > 0)) {
      std::fprintf(stderr, "baseline_compare: --sigmas wants numbers > 0\n");
      return 2;
    }
    sigmas.push_back(v);
  }
  const std::string matrix_dir = absl::GetFlag(FLAGS_matrix_dir);
  std::vector<std::string> args(argv, argv + argc);
  std::printf("command: %s\n", absl::StrJoin(args, " ").c_str());
  std::printf("machine: %s\n", bench::CpuModel().c_str());

  const Clock::time_point total_start = Clock::now();
  const std::vector<std::string> models = cla->ModelsInOrder();
  const size_t n = models.size();
  std::vector<Mesh> meshes;
  meshes.reserve(n);
  for (const std::string& id : models) {
    auto mesh = ReadMeshFile(dev + "/meshes/" + id + ".obj");
    if (!mesh.ok()) {
      std::fprintf(stderr, "%s: %s\n", id.c_str(),
                   mesh.status().ToString().c_str());
      return 1;
    }
    meshes.push_back(*std::move(mesh));
  }

  std::vector<Run> runs;
  for (const BaselineSpec& spec : Baselines()) {
    if (!spec.pose_dependent) {
      runs.push_back({std::string(spec.name), &spec, {}, 0});
      continue;
    }
    for (Alignment a : aligns) {
      runs.push_back({absl::StrFormat("%s/%s", std::string(spec.name),
                                      std::string(AlignmentName(a))),
                      &spec,
                      {},
                      0});
    }
  }
  // Describe, each run's alignment parsed back from its label.
  for (Run& run : runs) {
    BaselineOptions options;
    const size_t slash = run.label.find('/');
    if (slash != std::string::npos) {
      ParseAlignment(run.label.substr(slash + 1), &options.align);
    }
    const Clock::time_point start = Clock::now();
    for (size_t i = 0; i < n; ++i) {
      auto f = DescribeBaseline(run.spec->name, meshes[i], options);
      if (!f.ok()) {
        std::fprintf(stderr, "%s %s: %s\n", run.label.c_str(),
                     models[i].c_str(), f.status().ToString().c_str());
        return 1;
      }
      run.features.push_back(*std::move(f));
    }
    run.describe_s = SecondsSince(start);
  }
  // D2's piecewise-linear PDF integrates to the share of pairs below its
  // range (4 means): the smallest share says how much the range cut off.
  double d2_min_share = 1;
  for (const Run& run : runs) {
    if (run.spec->name != "d2") continue;
    for (const std::vector<float>& f : run.features) {
      double sum = 0;
      for (float v : f) sum += v;
      d2_min_share = std::min(d2_min_share, sum * 4.0 / f.size());
    }
  }

  std::vector<Row> rows;
  auto score = [&](const std::string& label, auto distance) -> bool {
    eval::DistanceMatrix matrix(n);
    for (size_t i = 0; i < n; ++i) {
      for (size_t j = i + 1; j < n; ++j) {
        const float d = static_cast<float>(distance(i, j));
        matrix.at(i, j) = matrix.at(j, i) = d;
      }
    }
    auto e = eval::Evaluate(matrix, *cla, models);
    if (!e.ok()) {
      std::fprintf(stderr, "%s: %s\n", label.c_str(),
                   e.status().ToString().c_str());
      return false;
    }
    if (!matrix_dir.empty()) {
      std::string file = label;
      for (char& c : file) {
        if (c == '/' || c == '=') c = '-';
        if (c == ' ') c = '_';
      }
      const std::string path = matrix_dir + "/" + file + ".f32";
      if (absl::Status s = eval::WriteDistanceMatrixFile(matrix, path);
          !s.ok()) {
        std::fprintf(stderr, "%s\n", s.ToString().c_str());
        return false;
      }
    }
    rows.push_back({label, e->mean});
    return true;
  };
  for (const Run& run : runs) {
    const bool ok = score(run.label, [&](size_t i, size_t j) {
      return *BaselineDistance(run.spec->name, run.features[i],
                               run.features[j]);
    });
    if (!ok) return 1;
    if (run.spec->name == "d2") continue;
    for (double sigma : sigmas) {
      const QuadraticFormDistance qf(LayoutOf(run.spec->name), sigma);
      if (!score(absl::StrFormat("%s sigma=%g", run.label, sigma),
                 [&](size_t i, size_t j) {
                   return qf(run.features[i], run.features[j]);
                 })) {
        return 1;
      }
    }
  }
  const double total_s = SecondsSince(total_start);

  std::printf("%-24s %6s %6s %6s %6s %6s %6s\n", "descriptor", "NN", "FT", "ST",
              "E", "DCG", "AP");
  std::string json = "{\"rows\": {";
  for (size_t r = 0; r < rows.size(); ++r) {
    const eval::Scores& m = rows[r].scores;
    std::printf("%-24s %6.3f %6.3f %6.3f %6.3f %6.3f %6.3f\n",
                rows[r].label.c_str(), m.nn, m.ft, m.st, m.e, m.dcg, m.ap);
    json += absl::StrFormat(
        "%s\"%s\": {\"NN\": %.4f, \"FT\": %.4f, \"ST\": %.4f, \"E\": %.4f, "
        "\"DCG\": %.4f, \"AP\": %.4f}",
        r ? ", " : "", rows[r].label, m.nn, m.ft, m.st, m.e, m.dcg, m.ap);
  }
  json += "}, \"describe_s\": {";
  for (size_t r = 0; r < runs.size(); ++r) {
    std::printf("describe %-15s %7.1f s for %zu meshes\n",
                runs[r].label.c_str(), runs[r].describe_s, n);
    json += absl::StrFormat("%s\"%s\": %.2f", r ? ", " : "", runs[r].label,
                            runs[r].describe_s);
  }
  std::printf("d2: smallest share of pairs inside the range: %.4f\n",
              d2_min_share);
  std::printf("models %zu, total %.1f s\n", n, total_s);
  if (absl::GetFlag(FLAGS_json)) {
    std::printf(
        "%s}, \"d2_min_share\": %.4f, \"models\": %zu, "
        "\"total_s\": %.1f}\n",
        json.c_str(), d2_min_share, n, total_s);
  }
  return 0;
}

}  // namespace
}  // namespace radish

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage(
      "Scores the baseline descriptors (D2, SHELL, SECTOR, SPIDER) on the dev "
      "set.\nExample: baseline_compare --dev ../shared/data/shapes-dev "
      "--matrix_dir /tmp/m --json");
  absl::ParseCommandLine(argc, argv);
  return radish::Main(argc, argv);
}
