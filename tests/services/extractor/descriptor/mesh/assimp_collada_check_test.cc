// CheckColladaArrays (assimp_collada_check.h): a COLLADA document whose
// accessors would make assimp read past an array (a crash, or stray memory
// read as coordinates) is refused with a reason; sound ones pass.
#include "services/extractor/descriptor/mesh/assimp_collada_check.h"

#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "services/extractor/descriptor/mesh/assimp_reader.h"
#include "tests/testing/mesh_writers.h"

namespace radish {
namespace {

using ::testing::HasSubstr;

std::string TriangleDae() {
  Mesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.triangles = {{0, 1, 2}};
  return testing::WriteDae(m);
}

// `dae` with the first `from` replaced by `to`.
std::string With(std::string dae, const std::string& from,
                 const std::string& to) {
  const size_t at = dae.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) dae.replace(at, from.size(), to);
  return dae;
}

TEST(CheckColladaArrays, SoundDocumentsPass) {
  EXPECT_TRUE(CheckColladaArrays(TriangleDae()).ok());
  // Single quotes and spaces around '=' are XML too.
  EXPECT_TRUE(
      CheckColladaArrays(With(TriangleDae(), "count=\"9\"", "count = '9'"))
          .ok());
}

TEST(CheckColladaArrays, ArrayWithoutCountIsRefused) {
  // The damaged file fuzzing found: assimp 5.2 crashed on it.
  const std::string dae = With(TriangleDae(), "count=\"9\"", "coun?=\"9\"");
  absl::Status s = CheckColladaArrays(dae);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(s.message()),
              HasSubstr("float_array \"pa\" has no count"));
  EXPECT_EQ(ReadWithAssimp(dae, "dae", {}, "t").status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(CheckColladaArrays, AccessorNeedingMoreThanItsArrayIsRefused) {
  // 6 values announced and held, the accessor reads 3 x 3.
  std::string dae = With(TriangleDae(), "count=\"9\">0 0 0 1 0 0 0 1 0",
                         "count=\"6\">0 0 0 1 0 0");
  absl::Status s = CheckColladaArrays(dae);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(s.message()), HasSubstr("needs 9 values"));
  EXPECT_EQ(ReadWithAssimp(dae, "dae", {}, "t").status().code(),
            absl::StatusCode::kInvalidArgument);
  // An offset pushes it past the end too.
  s = CheckColladaArrays(
      With(TriangleDae(), "stride=\"3\"", "stride=\"3\" offset=\"1\""));
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
}

TEST(CheckColladaArrays, ArrayHoldingFewerValuesThanItsCountIsRefused) {
  absl::Status s = CheckColladaArrays(
      With(TriangleDae(), "0 0 0 1 0 0 0 1 0", "0 0 0 1 0 0 0 1"));
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(s.message()),
              HasSubstr("announces 9 values and holds 8"));
}

TEST(CheckColladaArrays, IndexListWithANonDigitIsRefused) {
  // Fuzzing found "<p>0,1 2 </p>" making assimp 5.2 loop until memory ran
  // out.
  const std::string dae = With(TriangleDae(), "<p>0 1 2 </p>", "<p>0,1 2 </p>");
  absl::Status s = CheckColladaArrays(dae);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(s.message()), HasSubstr("p index list holds ','"));
  EXPECT_EQ(ReadWithAssimp(dae, "dae", {}, "t").status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(CheckColladaArrays, UnreadableNumbersAreRefused) {
  EXPECT_EQ(
      CheckColladaArrays(With(TriangleDae(), "count=\"9\"", "count=\"9x\""))
          .code(),
      absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(
      CheckColladaArrays(With(TriangleDae(), "stride=\"3\"", "stride=\"-3\""))
          .code(),
      absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace radish
