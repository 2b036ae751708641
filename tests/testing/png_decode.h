// Decodes PNG bytes for tests that check pictures (thumbnails, screenshots):
// any PNG libpng reads, as 8-bit RGB.
#ifndef RADISH_TESTS_TESTING_PNG_DECODE_H_
#define RADISH_TESTS_TESTING_PNG_DECODE_H_

#include <cstdint>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"

namespace radish::testing {

struct RgbImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // width * height * 3, row-major, row 0 at the top

  const uint8_t* At(int row, int column) const {
    return rgb.data() + (static_cast<size_t>(row) * width + column) * 3;
  }
};

// InvalidArgumentError with libpng's message when the bytes are not a PNG.
absl::StatusOr<RgbImage> DecodePngRgb(std::string_view png);

}  // namespace radish::testing

#endif  // RADISH_TESTS_TESTING_PNG_DECODE_H_
