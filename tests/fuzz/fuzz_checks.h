// What every fuzz target asserts about a reader's answer. A mesh reader must
// either return a mesh whose triangles all name existing vertices, within the
// face limit, or InvalidArgumentError with a reason (spec §1.1); anything else
// aborts, which libFuzzer and corpus_driver both report as a failure.
#ifndef RADISH_TESTS_FUZZ_FUZZ_CHECKS_H_
#define RADISH_TESTS_FUZZ_FUZZ_CHECKS_H_

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "services/extractor/descriptor/mesh/mesh.h"
#include "services/extractor/descriptor/mesh/reader.h"

namespace radish::fuzz {

// Small limits keep each execution fast; the byte limit is above libFuzzer's
// usual -max_len so that it is only hit by inputs made to hit it.
inline constexpr MeshLimits kFuzzLimits{.max_bytes = 1 << 20,
                                        .max_faces = 20'000};

inline std::string_view AsBytes(const uint8_t* data, size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// Prints `what` and the status, then aborts.
[[noreturn]] void Violation(std::string_view what, const absl::Status& status);

// A refusal must be InvalidArgumentError with a non-empty message.
void CheckRefusal(const absl::Status& status);

// The reader contract above, for ReadObj, ReadStl and ReadPly
// (which do not run ValidateMesh themselves).
void CheckReaderResult(const absl::StatusOr<Mesh>& mesh,
                       const MeshLimits& limits);

}  // namespace radish::fuzz

#endif  // RADISH_TESTS_FUZZ_FUZZ_CHECKS_H_
