// The record of the default profile (record/profile.h), as the benchmarks
// describe with it. docs/retrieval.md says why it is the default.
#ifndef RADISH_TESTS_BENCH_DEFAULT_RECORD_H_
#define RADISH_TESTS_BENCH_DEFAULT_RECORD_H_

#include "services/extractor/descriptor/record/descriptor.h"
#include "services/extractor/descriptor/record/profile.h"

namespace radish::bench {

inline DescriptorParams DefaultRecordParams() {
  return ProfileNamed(kDefaultProfile)->params;
}

}  // namespace radish::bench

#endif  // RADISH_TESTS_BENCH_DEFAULT_RECORD_H_
