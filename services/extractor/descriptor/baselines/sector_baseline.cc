// SECTOR: the shape histogram of Ankerst et al. over 120 Fibonacci sectors
// (shape_histograms.h), with the quadratic form distance.
#include "services/extractor/descriptor/baselines/baseline_entry.h"

namespace radish {

const BaselineEntry& SectorBaseline() {
  static const BaselineEntry kEntry = {
      {"sector", "radish-sector/1",
       "sectors=120,fibonacci,samples=2^20,qf-sigma=10", 120, true},
      &DescribeHistogram<kSectorLayout>,
      &HistogramDistance<kSectorLayout>};
  return kEntry;
}

}  // namespace radish
