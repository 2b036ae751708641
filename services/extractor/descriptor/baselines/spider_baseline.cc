// SPIDER: the shape histogram of Ankerst et al. over 6 shells x 20 sectors
// (shape_histograms.h), with the quadratic form distance.
#include "services/extractor/descriptor/baselines/baseline_entry.h"

namespace radish {

const BaselineEntry& SpiderBaseline() {
  static const BaselineEntry kEntry = {
      {"spider", "radish-spider/1",
       "shells=6,sectors=20,samples=2^20,qf-sigma=10", 120, true},
      &DescribeHistogram<kSpiderLayout>,
      &HistogramDistance<kSpiderLayout>};
  return kEntry;
}

}  // namespace radish
