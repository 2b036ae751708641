// ranking_compare: how the hybrid distance ranks the dev set under `global`
// and `per-query` normalisation (SPEC §1.7), and under each component alone.
//
//   ranking_compare --dev ../shared/data/shapes-dev [--align none] [--json]
//
// Describes every mesh, stores them in an index, ranks every model against
// all others with an exact search in each configuration, and reports the
// retrieval metrics of each (radish_eval, SPEC §4) and how far the per-query
// rankings move from the global ones: mean overlap of the top 10, and the
// share of queries whose first result changes.
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/strings/str_format.h"
#include "clients/radish/eval/cla.h"
#include "clients/radish/eval/metrics.h"
#include "index/index.h"
#include "index/storage/memory_store.h"
#include "services/extractor/descriptor/describe.h"
#include "services/extractor/descriptor/mesh/reader.h"

ABSL_FLAG(std::string, dev, "../shared/data/shapes-dev", "the shapes-dev folder");
ABSL_FLAG(std::string, align, "none", "none, pca or cpca");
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
  const auto stats = (*idx)->Stats();
  std::printf("global normalisers: M_g %.6f, M_l %.6f\n", stats.normalisers.m_g,
              stats.normalisers.m_l);
  if (absl::GetFlag(FLAGS_json)) {
    std::printf("%s, \"top10_overlap\": %.4f, \"first_changed\": %d, \"queries\": %zu, "
                "\"align\": \"%s\"}\n",
                json.c_str(), overlap, first_changed, n,
                std::string(AlignmentName(params.align)).c_str());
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
