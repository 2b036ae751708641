#include "services/extractor/descriptor/render/png_encode.h"

#include <png.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "gtest/gtest.h"

namespace radish {
namespace {

struct Decoded {
  int width = 0, height = 0;
  std::vector<uint8_t> pixels;
};

// libpng's simplified reader, asking for 8-bit gray.
bool DecodeGray(const std::string& png, Decoded* out) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&image, png.data(), png.size())) {
    return false;
  }
  const bool was_gray8 = image.format == PNG_FORMAT_GRAY &&
                         PNG_IMAGE_PIXEL_SIZE(image.format) == 1;
  image.format = PNG_FORMAT_GRAY;
  out->width = static_cast<int>(image.width);
  out->height = static_cast<int>(image.height);
  out->pixels.resize(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, out->pixels.data(), 0, nullptr)) {
    return false;
  }
  return was_gray8;
}

TEST(EncodeGrayPng, DecodesToTheRoundedClampedImage) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<float> image = {0.0f,  1.0f,   0.5f,  0.25f,  -3.0f,
                                    7.0f,  nan,    0.2f,  0.999f, 0.002f,
                                    0.75f, 0.333f, 1e-9f, 0.6f,   0.8f};
  absl::StatusOr<std::string> png = EncodeGrayPng(image, 5);
  ASSERT_TRUE(png.ok()) << png.status();
  Decoded decoded;
  ASSERT_TRUE(DecodeGray(*png, &decoded));
  EXPECT_EQ(decoded.width, 5);
  EXPECT_EQ(decoded.height, 3);
  const std::vector<uint8_t> expected = {0,   255, 128, 64, 0, 255, 0,  51,
                                         255, 1,   191, 85, 0, 153, 204};
  EXPECT_EQ(decoded.pixels, expected);
}

TEST(EncodeGrayPng, KeepsEveryByteValue) {
  std::vector<float> image(256);
  for (int i = 0; i < 256; ++i) image[i] = i / 255.0f;
  absl::StatusOr<std::string> png = EncodeGrayPng(image, 16);
  ASSERT_TRUE(png.ok()) << png.status();
  Decoded decoded;
  ASSERT_TRUE(DecodeGray(*png, &decoded));
  ASSERT_EQ(decoded.pixels.size(), 256u);
  for (int i = 0; i < 256; ++i) EXPECT_EQ(decoded.pixels[i], i);
}

TEST(EncodeGrayPng, RefusesBadShapes) {
  const std::vector<float> six(6, 0.5f);
  EXPECT_EQ(EncodeGrayPng(six, 0).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(EncodeGrayPng(six, 4).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(EncodeGrayPng({}, 4).status().code(),
            absl::StatusCode::kInvalidArgument);
}

// libpng's simplified reader, asking for 8-bit RGB; true if the file was RGB.
bool DecodeRgb(const std::string& png, Decoded* out) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&image, png.data(), png.size())) {
    return false;
  }
  const bool was_rgb8 = image.format == PNG_FORMAT_RGB;
  image.format = PNG_FORMAT_RGB;
  out->width = static_cast<int>(image.width);
  out->height = static_cast<int>(image.height);
  out->pixels.resize(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, out->pixels.data(), 0, nullptr)) {
    return false;
  }
  return was_rgb8;
}

TEST(EncodeRgbPng, DecodesToTheSameBytes) {
  std::vector<uint8_t> rgb(3 * 7 * 5);  // 7 wide, 5 tall
  for (size_t i = 0; i < rgb.size(); ++i) rgb[i] = static_cast<uint8_t>(i * 37);
  absl::StatusOr<std::string> png = EncodeRgbPng(rgb, 7);
  ASSERT_TRUE(png.ok()) << png.status();
  Decoded decoded;
  ASSERT_TRUE(DecodeRgb(*png, &decoded));
  EXPECT_EQ(decoded.width, 7);
  EXPECT_EQ(decoded.height, 5);
  EXPECT_EQ(decoded.pixels, rgb);
}

TEST(EncodeRgbPng, RefusesBadShapes) {
  const std::vector<uint8_t> twelve(12, 9);  // 4 pixels
  EXPECT_EQ(EncodeRgbPng(twelve, 0).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(EncodeRgbPng(twelve, 3).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(EncodeRgbPng({}, 2).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(EncodeRgbPng(twelve, 2).ok());
}

}  // namespace
}  // namespace radish
