// SPIDER: the shape histogram of Ankerst et al. over 6 shells x 20 sectors
// (shape_histograms.h), with the quadratic form distance; records store
// z = Lᵀx, compared by L2 (version 2: version 1 stored x, compared by L1).
#include "services/extractor/descriptor/baselines/baseline_entry.h"

namespace radish {

const BaselineEntry& SpiderBaseline() {
  static const BaselineEntry kEntry = {
      {"spider", "radish-spider/2",
       "shells=6,sectors=20,samples=2^20,qf-sigma=10", 120, true,
       DescriptorMetric::kL2},
      &DescribeHistogram<kSpiderLayout>,
      &HistogramDistance<kSpiderLayout>,
      &HistogramEmbedding<kSpiderLayout>};
  return kEntry;
}

}  // namespace radish
