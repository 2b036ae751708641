#include "index/search/factory.h"

#include <map>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/string_view.h"
#include "index/search/flann_prefilter.h"

namespace radish::index {

std::string PrefilterSpec::ToString() const {
  switch (kind) {
    case Kind::kExact:
      return "exact";
    case Kind::kFlannKdtree:
      return absl::StrCat("flann-kdtree:trees=", trees, ",checks=", checks);
    case Kind::kFlannKmeans:
      return absl::StrCat("flann-kmeans:branching=", branching,
                          ",iterations=", iterations, ",checks=", checks);
    case Kind::kFlannHc:
      return absl::StrCat(
          "flann-hc:branching=", branching, ",trees=", trees, ",leaf=", leaf,
          ",checks=", checks, ",walks=", walks, ",pivot_bits=",
          pivot_bits == kAutoPivotBits ? std::string("auto")
                                       : absl::StrCat(pivot_bits));
  }
  return "exact";
}

absl::StatusOr<PrefilterSpec> ParsePrefilterSpec(absl::string_view s) {
  std::pair<absl::string_view, absl::string_view> kind_args =
      absl::StrSplit(s, absl::MaxSplits(':', 1));
  PrefilterSpec spec;
  std::map<absl::string_view, int*> keys;
  if (kind_args.first == "exact") {
    spec.kind = PrefilterSpec::Kind::kExact;
  } else if (kind_args.first == "flann-kdtree") {
    spec.kind = PrefilterSpec::Kind::kFlannKdtree;
    keys = {{"trees", &spec.trees}, {"checks", &spec.checks}};
  } else if (kind_args.first == "flann-kmeans") {
    spec.kind = PrefilterSpec::Kind::kFlannKmeans;
    keys = {{"branching", &spec.branching},
            {"iterations", &spec.iterations},
            {"checks", &spec.checks}};
  } else if (kind_args.first == "flann-hc") {
    spec.kind = PrefilterSpec::Kind::kFlannHc;
    keys = {{"branching", &spec.branching}, {"trees", &spec.trees},
            {"leaf", &spec.leaf},           {"checks", &spec.checks},
            {"walks", &spec.walks},         {"pivot_bits", &spec.pivot_bits}};
  } else {
    return absl::InvalidArgumentError(absl::StrCat(
        "unknown pre-filter '", kind_args.first,
        "'; expected exact, flann-kdtree, flann-kmeans or flann-hc"));
  }
  keys["seed"] = &spec.seed;
  if (kind_args.second.empty()) return spec;
  if (spec.kind == PrefilterSpec::Kind::kExact) {
    return absl::InvalidArgumentError(
        absl::StrCat("pre-filter 'exact' takes no parameters; got '", s, "'"));
  }
  for (absl::string_view kv : absl::StrSplit(kind_args.second, ',')) {
    std::pair<absl::string_view, absl::string_view> p =
        absl::StrSplit(kv, absl::MaxSplits('=', 1));
    auto it = keys.find(p.first);
    if (it == keys.end()) {
      std::vector<absl::string_view> names;
      for (const auto& [name, ptr] : keys) names.push_back(name);
      return absl::InvalidArgumentError(
          absl::StrCat("unknown key '", p.first, "' in pre-filter '", s, "'; ",
                       kind_args.first, " takes ", absl::StrJoin(names, ", ")));
    }
    if (p.first == "pivot_bits" && p.second == "auto") {
      spec.pivot_bits = PrefilterSpec::kAutoPivotBits;
      continue;
    }
    int v;
    if (!absl::SimpleAtoi(p.second, &v) || v < 1 ||
        (p.first == "branching" && v < 2) || (p.first == "walks" && v > 2) ||
        (p.first == "pivot_bits" && v != 8 && v != 32)) {
      return absl::InvalidArgumentError(
          absl::StrCat("pre-filter key '", p.first, "' needs ",
                       p.first == "branching"    ? "an integer >= 2"
                       : p.first == "walks"      ? "1 or 2"
                       : p.first == "pivot_bits" ? "8, 32 or auto"
                                                 : "a positive integer",
                       "; got '", p.second, "'"));
    }
    *it->second = v;
  }
  return spec;
}

absl::StatusOr<std::unique_ptr<CandidateSource>> BuildCandidateSource(
    const PrefilterSpec& spec, std::vector<float> points, size_t dim) {
  if (spec.kind == PrefilterSpec::Kind::kExact) {
    return absl::InvalidArgumentError("'exact' builds no candidate source");
  }
  if (dim == 0 || points.empty() || points.size() % dim != 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("a FLANN pre-filter needs a non-empty n x ", dim,
                     " point matrix; got ", points.size(), " floats"));
  }
  RowTable table(dim);
  const size_t n = points.size() / dim;
  for (size_t i = 0; i < n; ++i) {
    table.Append(absl::StrCat(i), i, points.data() + i * dim);
  }
  WeightedL1 distance;
  distance.g_size = dim;
  return FlannPrefilter::Build(spec, table.Freeze(), distance);
}

absl::StatusOr<std::unique_ptr<CandidateSource>> BuildCandidateSource(
    const PrefilterSpec& spec, RowTable::Frozen rows, size_t g_size, float w_g,
    float w_l) {
  if (spec.kind == PrefilterSpec::Kind::kExact) {
    return absl::InvalidArgumentError("'exact' builds no candidate source");
  }
  WeightedL1 distance;
  distance.g_size = g_size;
  distance.w_g = w_g;
  distance.w_l = w_l;
  return FlannPrefilter::Build(spec, std::move(rows), distance);
}

}  // namespace radish::index
