#include "tests/testing/png_decode.h"

#include <png.h>

#include <string>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace radish::testing {

absl::StatusOr<RgbImage> DecodePngRgb(std::string_view png) {
  // libpng's simplified reader converts any colour type and bit depth.
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&image, png.data(), png.size())) {
    return absl::InvalidArgumentError(
        absl::StrCat("not a PNG: ", std::string(image.message)));
  }
  image.format = PNG_FORMAT_RGB;
  RgbImage out;
  out.width = static_cast<int>(image.width);
  out.height = static_cast<int>(image.height);
  out.rgb.resize(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, out.rgb.data(), 0, nullptr)) {
    return absl::InvalidArgumentError(
        absl::StrCat("bad PNG: ", std::string(image.message)));
  }
  return out;
}

}  // namespace radish::testing
