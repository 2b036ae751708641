// D2: the shape distribution of Osada et al. (d2.h), L1 between the PDFs.
#include "services/extractor/descriptor/baselines/baseline_entry.h"
#include "services/extractor/descriptor/baselines/d2.h"

namespace radish {
namespace {

absl::StatusOr<std::vector<float>> DescribeD2(const Mesh& m) {
  return D2Descriptor(m);
}

double DistanceD2(std::span<const float> a, std::span<const float> b) {
  const D2Options o;
  return D2Distance(a, b, o.range / o.vertices);
}

}  // namespace

const BaselineEntry& D2Baseline() {
  static const BaselineEntry kEntry = {
      {"d2", "radish-d2/1",
       "pairs=2^20,bins=1024,vertices=64,scale=mean,range=4", 64, false,
       DescriptorMetric::kMeanL1},
      &DescribeD2,
      &DistanceD2,
      nullptr};
  return kEntry;
}

}  // namespace radish
