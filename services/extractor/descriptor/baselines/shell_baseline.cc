// SHELL: the shape histogram of Ankerst et al. over 120 shells about the centre
// (shape_histograms.h), with the quadratic form distance.
#include "services/extractor/descriptor/baselines/baseline_entry.h"

namespace radish {

const BaselineEntry& ShellBaseline() {
  static const BaselineEntry kEntry = {
      {"shell", "radish-shell/1", "shells=120,samples=2^20,qf-sigma=10", 120,
       false},
      &DescribeHistogram<kShellLayout>,
      &HistogramDistance<kShellLayout>};
  return kEntry;
}

}  // namespace radish
