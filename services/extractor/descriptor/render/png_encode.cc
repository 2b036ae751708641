#include "services/extractor/descriptor/render/png_encode.h"

#include <png.h>

#include <cmath>
#include <csetjmp>
#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace radish {
namespace {

uint8_t ToByte(float v) {
  if (!(v > 0)) return 0;  // also NaN
  if (v >= 1) return 255;
  return static_cast<uint8_t>(std::lround(v * 255.0f));
}

void AppendToString(png_structp png, png_bytep data, png_size_t length) {
  auto* out = static_cast<std::string*>(png_get_io_ptr(png));
  out->append(reinterpret_cast<const char*>(data), length);
}

void Flush(png_structp) {}

// libpng reports errors by longjmp; this frame holds only trivially
// destructible locals so that the jump skips no destructor.
// `channels` is 1 (gray) or 3 (RGB), interleaved.
bool WritePng(const uint8_t* pixels, png_uint_32 width, png_uint_32 height,
              int channels, std::string* out, const char** error) {
  png_structp png =
      png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (png == nullptr) {
    *error = "png_create_write_struct failed";
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_write_struct(&png, nullptr);
    *error = "png_create_info_struct failed";
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    *error = "libpng failed while encoding";
    return false;
  }
  png_set_write_fn(png, out, AppendToString, Flush);
  png_set_IHDR(png, info, width, height, 8,
               channels == 3 ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_GRAY,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (png_uint_32 r = 0; r < height; ++r) {
    png_write_row(png, pixels + static_cast<size_t>(r) * width * channels);
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

absl::StatusOr<std::string> EncodeGrayPng(std::span<const float> image,
                                          int width) {
  if (width <= 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("PNG width must be positive, got ", width));
  }
  if (image.empty() || image.size() % static_cast<size_t>(width) != 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("PNG image of ", image.size(),
                     " values is not a whole number of rows of ", width));
  }
  const size_t height = image.size() / static_cast<size_t>(width);
  if (height > PNG_UINT_31_MAX) {
    return absl::InvalidArgumentError(
        absl::StrCat("PNG image of ", height, " rows is too tall"));
  }
  std::vector<uint8_t> pixels(image.size());
  for (size_t i = 0; i < image.size(); ++i) pixels[i] = ToByte(image[i]);
  std::string out;
  const char* error = nullptr;
  if (!WritePng(pixels.data(), static_cast<png_uint_32>(width),
                static_cast<png_uint_32>(height), 1, &out, &error)) {
    return absl::InternalError(error);
  }
  return out;
}

absl::StatusOr<std::string> EncodeRgbPng(std::span<const uint8_t> rgb,
                                         int width) {
  if (width <= 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("PNG width must be positive, got ", width));
  }
  const size_t row_bytes = 3 * static_cast<size_t>(width);
  if (rgb.empty() || rgb.size() % row_bytes != 0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "RGB image of ", rgb.size(), " bytes is not a whole number of rows of ",
        width, " pixels (3 bytes each)"));
  }
  const size_t height = rgb.size() / row_bytes;
  if (height > PNG_UINT_31_MAX) {
    return absl::InvalidArgumentError(
        absl::StrCat("PNG image of ", height, " rows is too tall"));
  }
  std::string out;
  const char* error = nullptr;
  if (!WritePng(rgb.data(), static_cast<png_uint_32>(width),
                static_cast<png_uint_32>(height), 3, &out, &error)) {
    return absl::InternalError(error);
  }
  return out;
}

}  // namespace radish
