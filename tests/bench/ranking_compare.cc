// ranking_compare: how the hybrid distance ranks the dev set under `global`
// and `per-query` normalisation (spec §1.7), and under each component alone.
//
//   ranking_compare --dev ../shared/data/shapes-dev [--align none] [--width 256]
//       [--grid 3] [--offset 0] [--bin 30] [--weight_local 0.3,0.5,0.7] [--json]
//
// Describes every mesh, stores them in an index, ranks every model against
// all others with an exact search in each configuration, and reports the
// retrieval metrics of each (radish_eval, spec §4) and how far the per-query
// rankings move from the global ones: mean overlap of the top 10, and the
// share of queries whose first result changes. The descriptor parameters
// (DescriptorParams) can be set by flag; their defaults are the library's.
// --weight_local adds weighted fusions of the two components,
// d = (1-w) d_g/M_g + w d_l/M_l, computed here from the exact hybrid/global
// search's d_g and d_l and the index's global normalisers (w = 0.5 ranks as
// the plain hybrid distance does).
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "clients/radish/eval/cla.h"
#include "clients/radish/eval/metrics.h"
#include "index/index.h"
#include "index/storage/memory_store.h"
#include "services/extractor/descriptor/describe.h"
#include "services/extractor/descriptor/mesh/reader.h"

ABSL_FLAG(std::string, dev, "../shared/data/shapes-dev", "the shapes-dev folder");
ABSL_FLAG(std::string, align, "none", "none, pca or cpca");
ABSL_FLAG(int, width, radish::DescriptorParams{}.image_size, "image size W (spec §1.6)");
ABSL_FLAG(int, grid, radish::DescriptorParams{}.grid, "local grid N (spec §1.5)");
ABSL_FLAG(double, offset, radish::DescriptorParams{}.gray_offset,
          "gray offset o (spec §1.5)");
ABSL_FLAG(double, bin, radish::DescriptorParams{}.bin_degrees,
          "global bin size in degrees (spec §1.4)");
ABSL_FLAG(std::string, weight_local, "",
          "comma-separated local weights w for fused rows (1-w) d_g/M_g + w d_l/M_l");
ABSL_FLAG(bool, json, false, "print one JSON object as the last line");

namespace radish {
namespace {

struct Config {
  const char* name;
  index::Component component;
  index::Normalisation normalisation;
};

int Run() {
  const std::string dev = absl::GetFlag(FLAGS_dev);
  absl::StatusOr<eval::Classification> cla = eval::ReadClaFile(dev + "/shapes-dev.cla");
  if (!cla.ok()) {
    std::fprintf(stderr, "ranking_compare: %s\n", cla.status().ToString().c_str());
    return 2;
  }
  const std::vector<std::string> models = cla->ModelsInOrder();
  DescriptorParams params;
  if (!ParseAlignment(absl::GetFlag(FLAGS_align), &params.align)) {
    std::fprintf(stderr, "ranking_compare: --align must be none, pca or cpca\n");
    return 2;
  }
  params.image_size = absl::GetFlag(FLAGS_width);
  params.grid = absl::GetFlag(FLAGS_grid);
  params.gray_offset = absl::GetFlag(FLAGS_offset);
  params.bin_degrees = absl::GetFlag(FLAGS_bin);
  if (absl::Status s = ValidateParams(params); !s.ok()) {
    std::fprintf(stderr, "ranking_compare: %s\n", s.ToString().c_str());
    return 2;
  }
  std::vector<double> weights;
  for (absl::string_view w : absl::StrSplit(absl::GetFlag(FLAGS_weight_local), ',',
                                            absl::SkipWhitespace())) {
    double v;
    if (!absl::SimpleAtod(w, &v) || v < 0 || v > 1) {
      std::fprintf(stderr, "ranking_compare: --weight_local wants numbers in [0, 1]\n");
      return 2;
    }
    weights.push_back(v);
  }
  std::printf("params: %s\n", ParamsKey(params).c_str());

  auto describer = Describer::Create(RendererKind::kCpu);
  if (!describer.ok()) return 1;
  std::vector<index::DescriptorRecord> records;
  for (const std::string& id : models) {
    auto mesh = ReadMeshFile(dev + "/meshes/" + id + ".obj");
    if (!mesh.ok()) {
      std::fprintf(stderr, "%s: %s\n", id.c_str(), mesh.status().ToString().c_str());
      return 1;
    }
    auto d = (*describer)->Describe(*std::move(mesh), params);
    if (!d.ok()) return 1;
    records.push_back({id, {d->version, ParamsKey(params), d->global, d->local}, ""});
  }
  auto idx = index::Index::Create(index::NewMemoryStore());
  if (!idx.ok() || !(*idx)->Upsert(records).ok()) return 1;

  const Config configs[] = {
      {"hybrid/global", index::Component::kHybrid, index::Normalisation::kGlobal},
      {"hybrid/per-query", index::Component::kHybrid, index::Normalisation::kPerQuery},
      {"global only", index::Component::kGlobal, index::Normalisation::kGlobal},
      {"local only", index::Component::kLocal, index::Normalisation::kGlobal},
  };
  const size_t n = models.size();
  std::map<std::string, size_t> position;
  for (size_t i = 0; i < n; ++i) position[models[i]] = i;
  // rankings[c][q]: ids ranked for query q (itself excluded).
  std::vector<std::vector<std::vector<std::string>>> rankings(std::size(configs));
  std::printf("%-18s %6s %6s %6s %6s %6s %6s\n", "configuration", "NN", "FT", "ST",
              "E", "DCG", "AP");
  std::string json = "{";
  // d_g and d_l of every pair, from the exact hybrid/global search.
  std::vector<std::vector<double>> dg(n, std::vector<double>(n, 0)), dl = dg;
  for (size_t c = 0; c < std::size(configs); ++c) {
    eval::DistanceMatrix matrix(n);
    rankings[c].resize(n);
    for (size_t q = 0; q < n; ++q) {
      index::SearchOptions o;
      o.k = static_cast<int>(n);
      o.exact = true;
      o.component = configs[c].component;
      o.normalisation = configs[c].normalisation;
      auto results = (*idx)->SearchById(models[q], o);
      if (!results.ok()) return 1;
      for (const index::SearchResult& r : *results) {
        matrix.at(q, position[r.id]) = static_cast<float>(r.d);
        if (c == 0) {
          dg[q][position[r.id]] = r.d_g;
          dl[q][position[r.id]] = r.d_l;
        }
        if (r.id != models[q]) rankings[c][q].push_back(r.id);
      }
    }
    auto e = eval::Evaluate(matrix, *cla, models);
    if (!e.ok()) return 1;
    const eval::Scores& m = e->mean;
    std::printf("%-18s %6.3f %6.3f %6.3f %6.3f %6.3f %6.3f\n", configs[c].name, m.nn, m.ft,
                m.st, m.e, m.dcg, m.ap);
    json += absl::StrFormat(
        "%s\"%s\": {\"NN\": %.4f, \"FT\": %.4f, \"ST\": %.4f, \"E\": %.4f, "
        "\"DCG\": %.4f, \"AP\": %.4f}",
        c ? ", " : "", configs[c].name, m.nn, m.ft, m.st, m.e, m.dcg, m.ap);
  }
  const auto stats = (*idx)->Stats();
  for (double w : weights) {
    eval::DistanceMatrix matrix(n);
    for (size_t q = 0; q < n; ++q)
      for (size_t t = 0; t < n; ++t)
        matrix.at(q, t) = static_cast<float>((1 - w) * dg[q][t] / stats.normalisers.m_g +
                                             w * dl[q][t] / stats.normalisers.m_l);
    auto e = eval::Evaluate(matrix, *cla, models);
    if (!e.ok()) return 1;
    const eval::Scores& m = e->mean;
    const std::string name = absl::StrFormat("fused w=%.2f", w);
    std::printf("%-18s %6.3f %6.3f %6.3f %6.3f %6.3f %6.3f\n", name.c_str(), m.nn, m.ft,
                m.st, m.e, m.dcg, m.ap);
    json += absl::StrFormat(
        ", \"%s\": {\"NN\": %.4f, \"FT\": %.4f, \"ST\": %.4f, \"E\": %.4f, "
        "\"DCG\": %.4f, \"AP\": %.4f}",
        name, m.nn, m.ft, m.st, m.e, m.dcg, m.ap);
  }
  // How far per-query moves the hybrid rankings away from global.
  double overlap = 0;
  int first_changed = 0;
  for (size_t q = 0; q < n; ++q) {
    const auto& a = rankings[0][q];
    const auto& b = rankings[1][q];
    int common = 0;
    for (int i = 0; i < 10; ++i)
      for (int j = 0; j < 10; ++j) common += a[i] == b[j];
    overlap += common / 10.0;
    first_changed += a[0] != b[0];
  }
  overlap /= n;
  std::printf("per-query vs global (hybrid): mean top-10 overlap %.3f; first result "
              "changes for %d of %zu queries\n",
              overlap, first_changed, n);
  std::printf("global normalisers: M_g %.6f, M_l %.6f\n", stats.normalisers.m_g,
              stats.normalisers.m_l);
  if (absl::GetFlag(FLAGS_json)) {
    std::printf("%s, \"top10_overlap\": %.4f, \"first_changed\": %d, \"queries\": %zu, "
                "\"align\": \"%s\", \"params\": \"%s\"}\n",
                json.c_str(), overlap, first_changed, n,
                std::string(AlignmentName(params.align)).c_str(), ParamsKey(params).c_str());
  }
  return 0;
}

}  // namespace
}  // namespace radish

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage(
      "Compares retrieval under global and per-query normalisation.\n"
      "Example: ranking_compare --dev ../shared/data/shapes-dev --align cpca --json");
  absl::ParseCommandLine(argc, argv);
  return radish::Run();
}
