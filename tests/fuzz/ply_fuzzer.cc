// Fuzzes radish's PLY reader (ply_reader.h): the header parser, the ASCII
// and binary body readers of either byte order, tristrips and the check of
// data after the last element.
#include <cstddef>
#include <cstdint>

#include "services/extractor/descriptor/mesh/ply_reader.h"
#include "tests/fuzz/fuzz_checks.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace radish;
  fuzz::CheckReaderResult(ReadPly(fuzz::AsBytes(data, size), fuzz::kFuzzLimits),
                          fuzz::kFuzzLimits);
  return 0;
}
