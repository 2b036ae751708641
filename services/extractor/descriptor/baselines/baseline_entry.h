// One baseline as the table in baseline.cc holds it: its spec, its feature and
// its distance. Each baseline defines its entry in a file of its own
// (d2_baseline.cc, shell_baseline.cc, ...); baseline.cc lists them.
//
// Adding a baseline: a file defining `const BaselineEntry& XBaseline()`, its
// declaration below and one line in baseline.cc's kEntries. The services and
// the index then offer it by name (descriptor_kind.h wraps every baseline).
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_BASELINES_BASELINE_ENTRY_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_BASELINES_BASELINE_ENTRY_H_

#include <span>
#include <vector>

#include "absl/status/statusor.h"
#include "services/extractor/descriptor/baselines/baseline.h"
#include "services/extractor/descriptor/baselines/shape_histograms.h"
#include "services/extractor/descriptor/mesh/mesh.h"

namespace radish {

struct BaselineEntry {
  using DescribeFn = absl::StatusOr<std::vector<float>> (*)(const Mesh&);
  using DistanceFn = double (*)(std::span<const float>, std::span<const float>);
  using EmbedFn = std::vector<float> (*)(std::span<const float>);

  BaselineSpec spec;
  DescribeFn describe;  // on a mesh NormaliseForBaseline has prepared
  DistanceFn distance;  // on two features of spec.size values
  // The vector a record stores (BaselineRecordVector); nullptr: the feature
  // itself. Must make spec.metric over it equal `distance`.
  EmbedFn embed;
};

const BaselineEntry& D2Baseline();      // d2_baseline.cc
const BaselineEntry& ShellBaseline();   // shell_baseline.cc
const BaselineEntry& SectorBaseline();  // sector_baseline.cc
const BaselineEntry& SpiderBaseline();  // spider_baseline.cc

// The shape-histogram baselines differ only by their layout.
template <const HistogramLayout& kLayout>
absl::StatusOr<std::vector<float>> DescribeHistogram(const Mesh& m) {
  return ShapeHistogram(m, kLayout);
}
template <const HistogramLayout& kLayout>
const QuadraticFormDistance& HistogramQuadraticForm() {
  // Built once (A and its factor, 2 size² doubles) under the
  // static-initialisation guarantee.
  static const QuadraticFormDistance* const kDistance =
      new QuadraticFormDistance(kLayout);
  return *kDistance;
}
template <const HistogramLayout& kLayout>
double HistogramDistance(std::span<const float> a, std::span<const float> b) {
  return HistogramQuadraticForm<kLayout>()(a, b);
}
// z = Lᵀx as floats: the index's L2 over z is the quadratic form.
template <const HistogramLayout& kLayout>
std::vector<float> HistogramEmbedding(std::span<const float> x) {
  const std::vector<double> z = HistogramQuadraticForm<kLayout>().Embed(x);
  return std::vector<float>(z.begin(), z.end());
}

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_BASELINES_BASELINE_ENTRY_H_
