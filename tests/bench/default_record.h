// The record of the CLI's --profile radish (clients/radish/profile.cc, which
// sets the same values as proto fields; the CLI stays free of the descriptor
// library), as the benchmarks describe with it. docs/retrieval.md says why.
#ifndef RADISH_TESTS_BENCH_DEFAULT_RECORD_H_
#define RADISH_TESTS_BENCH_DEFAULT_RECORD_H_

#include "services/extractor/descriptor/record/descriptor.h"

namespace radish::bench {

inline DescriptorParams DefaultRecordParams() {
  DescriptorParams p;
  p.align = Alignment::kCpca;
  p.sqrt_values = true;
  p.grid = 2;
  p.gray_offset = 0.25;
  p.views = 26;
  p.cube_cells = 3;
  p.harmonic_shells = 16;
  p.harmonic_bands = 16;
  p.harmonic_scale = 4;
  p.pose_group = 48;
  return p;
}

}  // namespace radish::bench

#endif  // RADISH_TESTS_BENCH_DEFAULT_RECORD_H_
