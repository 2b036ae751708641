#include "clients/radish/eval/distance_matrix.h"

#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace radish::eval {
namespace {

using ::testing::HasSubstr;

std::string TempPath(const std::string& name) {
  return (std::filesystem::path(::testing::TempDir()) / name).string();
}

TEST(DistanceMatrix, EncodesLittleEndianRowMajor) {
  DistanceMatrix m(2);
  m.at(0, 1) = 1.0f;   // 0x3f800000
  m.at(1, 0) = -2.0f;  // 0xc0000000
  const std::string bytes = EncodeDistanceMatrix(m);
  ASSERT_EQ(bytes.size(), 16u);
  EXPECT_EQ(bytes.substr(4, 4), std::string("\x00\x00\x80\x3f", 4));
  EXPECT_EQ(bytes.substr(8, 4), std::string("\x00\x00\x00\xc0", 4));
  EXPECT_EQ(bytes.substr(0, 4), std::string(4, '\0'));
}

TEST(DistanceMatrix, RoundTripsThroughAFileBitForBit) {
  DistanceMatrix m(3);
  float v = 0.125f;
  for (size_t i = 0; i < 3; ++i) {
    for (size_t j = 0; j < 3; ++j) m.at(i, j) = (v *= -1.7f);
  }
  m.at(2, 0) = std::numeric_limits<float>::infinity();
  m.at(0, 2) = std::numeric_limits<float>::denorm_min();
  const std::string path = TempPath("round_trip.f32");
  ASSERT_TRUE(WriteDistanceMatrixFile(m, path).ok());
  EXPECT_EQ(std::filesystem::file_size(path), 36u);
  absl::StatusOr<DistanceMatrix> back = ReadDistanceMatrixFile(path, 3);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->values(), m.values());
}

TEST(DistanceMatrix, RejectsAFileOfTheWrongSize) {
  const std::string path = TempPath("short.f32");
  {
    std::ofstream out(path, std::ios::binary);
    out << std::string(4 * 4 * 4, '\0');  // a 4 × 4 matrix
  }
  absl::StatusOr<DistanceMatrix> m = ReadDistanceMatrixFile(path, 3);
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(
      m.status().message(),
      HasSubstr(
          "short.f32 is 64 bytes; 3 models need 3 × 3 × 4 = 36 (it would fit 4 "
          "models)"));
  absl::StatusOr<DistanceMatrix> odd =
      DecodeDistanceMatrix(std::string(37, '\0'), 3, "x");
  ASSERT_FALSE(odd.ok());
  EXPECT_THAT(odd.status().message(),
              HasSubstr("x is 37 bytes; 3 models need"));
  EXPECT_THAT(odd.status().message(), ::testing::Not(HasSubstr("would fit")));
}

TEST(DistanceMatrix, ReadingAMissingFileNamesIt) {
  absl::StatusOr<DistanceMatrix> m =
      ReadDistanceMatrixFile("/nonexistent/m.f32", 3);
  ASSERT_FALSE(m.ok());
  EXPECT_THAT(m.status().message(), HasSubstr("/nonexistent/m.f32"));
}

TEST(DistanceMatrix, FromValuesChecksTheCount) {
  EXPECT_TRUE(DistanceMatrix::FromValues(2, {0, 1, 1, 0}).ok());
  absl::StatusOr<DistanceMatrix> bad = DistanceMatrix::FromValues(2, {0, 1, 1});
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(bad.status().message(), HasSubstr("needs 4 values, got 3"));
}

}  // namespace
}  // namespace radish::eval
