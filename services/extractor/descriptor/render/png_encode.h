// Encodes a float image as an 8-bit grayscale PNG in memory, for debug dumps
// of rendered views and for tests. Stateless; safe to call from any thread.
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RENDER_PNG_ENCODE_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RENDER_PNG_ENCODE_H_

#include <span>
#include <string>

#include "absl/status/statusor.h"

namespace radish {

// `image` is row-major, row 0 at the top, `width` floats per row; its height is
// image.size() / width (so a stack of views encodes as one tall image). Each
// value is clamped to [0, 1] and stored as round(255 * v); NaN is stored as 0.
// Errors: InvalidArgumentError for width <= 0, an empty image or a size that
// is not a multiple of width; InternalError if libpng fails.
absl::StatusOr<std::string> EncodeGrayPng(std::span<const float> image,
                                          int width);

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RENDER_PNG_ENCODE_H_
