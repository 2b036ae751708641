// Encodes images as PNG in memory: float images as 8-bit grayscale (debug
// dumps of rendered views, tests), 8-bit RGB ones as they are (thumbnails).
// Stateless; safe to call from any thread.
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RENDER_PNG_ENCODE_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RENDER_PNG_ENCODE_H_

#include <cstdint>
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

// `rgb` is row-major, row 0 at the top, 3 bytes (R, G, B) per pixel and
// `width` pixels per row; its height is rgb.size() / (3 * width).
// Errors: InvalidArgumentError for width <= 0, an empty image or a size that
// is not a whole number of rows; InternalError if libpng fails.
absl::StatusOr<std::string> EncodeRgbPng(std::span<const uint8_t> rgb,
                                         int width);

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RENDER_PNG_ENCODE_H_
