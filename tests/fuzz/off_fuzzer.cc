// Fuzzes radish's OFF reader (off_reader.h).
#include <cstddef>
#include <cstdint>

#include "services/extractor/descriptor/mesh/off_reader.h"
#include "tests/fuzz/fuzz_checks.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace radish;
  fuzz::CheckReaderResult(ReadOff(fuzz::AsBytes(data, size), fuzz::kFuzzLimits),
                          fuzz::kFuzzLimits);
  return 0;
}
