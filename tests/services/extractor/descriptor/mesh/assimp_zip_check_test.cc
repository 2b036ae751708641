// CheckThreeMfPackage (assimp_zip_check.h): the packages assimp would abort
// the process on are refused with a reason before assimp sees them, and
// sound ones pass, stored or deflated.
#include "services/extractor/descriptor/mesh/assimp_zip_check.h"

#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "services/extractor/descriptor/mesh/assimp_reader.h"
#include "tests/testing/assimp_format_writers.h"

namespace radish {
namespace {

using ::testing::HasSubstr;

constexpr uint64_t kLimit = 1 << 20;

testing::PolygonMesh Triangle() {
  testing::PolygonMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.faces = {{0, 1, 2}};
  return m;
}

// A package whose root relationship names `target`.
std::string PackageNaming(const std::string& target) {
  const std::string model = R"(<?xml version="1.0" encoding="UTF-8"?>
<model unit="millimeter" xmlns="http://schemas.microsoft.com/3dmanufacturing/core/2015/02"><resources><object id="1" type="model"><mesh><vertices><vertex x="0" y="0" z="0"/><vertex x="1" y="0" z="0"/><vertex x="0" y="1" z="0"/></vertices><triangles><triangle v1="0" v2="1" v3="2"/></triangles></mesh></object></resources><build><item objectid="1"/></build></model>)";
  const std::string rels = absl::StrCat(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?><Relationships "
      "xmlns=\"http://schemas.openxmlformats.org/package/2006/"
      "relationships\"><Relationship Target='",
      target,
      "' Id=\"rel0\" Type=\"http://schemas.microsoft.com/3dmanufacturing/"
      "2013/01/3dmodel\"/></Relationships>");
  return testing::StoredZip(
      {{"_rels/.rels", rels}, {"3D/3dmodel.model", model}});
}

TEST(CheckThreeMfPackage, SoundPackagesPass) {
  EXPECT_TRUE(CheckThreeMfPackage(testing::Write3mf(Triangle()), kLimit).ok());
  EXPECT_TRUE(
      CheckThreeMfPackage(testing::Write3mf(Triangle(), {}, true), kLimit)
          .ok());
  // Single quotes, and the target's leading slash, as assimp reads them.
  const std::string quoted = PackageNaming("/3D/3dmodel.model");
  EXPECT_TRUE(CheckThreeMfPackage(quoted, kLimit).ok());
  EXPECT_TRUE(ReadWithAssimp(quoted, "3mf", {}, "t").ok());
}

TEST(CheckThreeMfPackage, RootRelationshipNamingAMissingPartIsRefused) {
  // Without the check assimp asserts (aborts) in D3MFOpcPackage.
  const std::string zip = PackageNaming("/3D/elsewhere.model");
  absl::Status s = CheckThreeMfPackage(zip, kLimit);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(s.message()),
              HasSubstr("\"3D/elsewhere.model\", which the archive does not"));
  EXPECT_EQ(ReadWithAssimp(zip, "3mf", {}, "t").status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(CheckThreeMfPackage, RelsWithoutAModelRelationshipIsRefused) {
  for (const char* rels :
       {"<Relationships></Relationships>",
        "<Relationships><Relationship Target=\"/3D/3dmodel.model\" "
        "Type=\"http://example.com/thumbnail\"/></Relationships>"}) {
    const std::string zip = testing::StoredZip(
        {{"_rels/.rels", rels}, {"3D/3dmodel.model", "<model/>"}});
    absl::Status s = CheckThreeMfPackage(zip, kLimit);
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(std::string(s.message()), HasSubstr("names no 3D model part"));
  }
}

TEST(CheckThreeMfPackage, LocalHeaderDisagreeingWithTheDirectoryIsRefused) {
  std::string zip = testing::Write3mf(Triangle());
  // The model's local header: 30 bytes, then the name.
  size_t name = zip.find("3D/3dmodel.model");
  while (name != std::string::npos &&
         (name < 30 || zip.compare(name - 30, 4, "PK\x03\x04") != 0)) {
    name = zip.find("3D/3dmodel.model", name + 1);
  }
  ASSERT_NE(name, std::string::npos);
  zip[name - 30 + 25] = '\x7f';  // high byte of its uncompressed size
  absl::Status s = CheckThreeMfPackage(zip, kLimit);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(s.message()), HasSubstr("local header disagrees"));
  EXPECT_EQ(ReadWithAssimp(zip, "3mf", {}, "t").status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(CheckThreeMfPackage, GapBeforeTheEndRecordIsRefused) {
  std::string zip = testing::Write3mf(Triangle());
  ASSERT_GT(zip.size(), 22u);
  zip.insert(zip.end() - 22, 'x');
  absl::Status s = CheckThreeMfPackage(zip, kLimit);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(s.message()), HasSubstr("does not end where"));
}

TEST(CheckThreeMfPackage, EveryCutIsRefused) {
  for (bool deflate : {false, true}) {
    const std::string zip = testing::Write3mf(Triangle(), {}, deflate);
    for (size_t n = 0; n < zip.size(); ++n) {
      ASSERT_EQ(CheckThreeMfPackage(zip.substr(0, n), kLimit).code(),
                absl::StatusCode::kInvalidArgument)
          << "cut at " << n << " of " << zip.size();
    }
  }
}

}  // namespace
}  // namespace radish
