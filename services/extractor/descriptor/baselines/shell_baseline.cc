// SHELL: the shape histogram of Ankerst et al. over 120 shells about the centre
// (shape_histograms.h), with the quadratic form distance; records store
// z = Lᵀx, compared by L2 (version 2: version 1 stored x, compared by L1).
#include "services/extractor/descriptor/baselines/baseline_entry.h"

namespace radish {

const BaselineEntry& ShellBaseline() {
  static const BaselineEntry kEntry = {
      {"shell", "radish-shell/2", "shells=120,samples=2^20,qf-sigma=10", 120,
       false, DescriptorMetric::kL2},
      &DescribeHistogram<kShellLayout>,
      &HistogramDistance<kShellLayout>,
      &HistogramEmbedding<kShellLayout>};
  return kEntry;
}

}  // namespace radish
