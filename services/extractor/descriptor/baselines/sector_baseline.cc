// SECTOR: the shape histogram of Ankerst et al. over 120 Fibonacci sectors
// (shape_histograms.h), with the quadratic form distance; records store
// z = Lᵀx, compared by L2 (version 2: version 1 stored x, compared by L1).
#include "services/extractor/descriptor/baselines/baseline_entry.h"

namespace radish {

const BaselineEntry& SectorBaseline() {
  static const BaselineEntry kEntry = {
      {"sector", "radish-sector/2",
       "sectors=120,fibonacci,samples=2^20,qf-sigma=10", 120, true,
       DescriptorMetric::kL2},
      &DescribeHistogram<kSectorLayout>,
      &HistogramDistance<kSectorLayout>,
      &HistogramEmbedding<kSectorLayout>};
  return kEntry;
}

}  // namespace radish
