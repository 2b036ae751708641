// OFF as users write it (issue 20 item 2): comments anywhere, face colours,
// text after the announced data (a warning), and the wrong-count error.
#include <string>

#include "absl/status/status.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "services/extractor/descriptor/mesh/reader.h"
#include "tests/services/extractor/descriptor/mesh/mesh_test_util.h"

namespace radish {
namespace {

using ::testing::HasSubstr;

using testing::Named;

using testing::CapturedLog;

// A tetrahedron: 4 vertices, 4 faces.
constexpr char kVertices[] = "0 0 0\n1 0 0\n0 1 0\n0 0 1\n";
constexpr char kFaces[] = "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";

void ExpectTetrahedron(const absl::StatusOr<Mesh>& m, const std::string& what) {
  ASSERT_TRUE(m.ok()) << what << ": " << m.status();
  ASSERT_EQ(m->vertices.size(), 4u) << what;
  ASSERT_EQ(m->triangles.size(), 4u) << what;
  EXPECT_EQ(m->vertices[1].x, 1.0) << what;
  EXPECT_EQ(m->vertices[3].z, 1.0) << what;
  EXPECT_EQ(m->triangles[0], (Triangle{0, 2, 1})) << what;
  EXPECT_EQ(m->triangles[3], (Triangle{1, 2, 3})) << what;
}

TEST(ReadOff, ReadsCommentsAnywhere) {
  const std::string off =
      "# made by hand\nOFF # keyword\n# before the counts\n"
      "4 4 0 # the counts\n# after the counts\n\n"
      "0 0 0 # vertex 0\n1 0 0\n  # among the vertices\n0 1 0\t# tab\n"
      "0 0 1#glued\n# between vertices and faces\n"
      "3 0 2 1 # face 0\n# among the faces\n3 0 1 3\n3 0 3 2\n\n"
      "3 1 2 3 # last\n# after the last face\n";
  ExpectTetrahedron(ReadMesh(off, Named("c.off")), "comments");
  // A comment right after counts on the keyword line, CRLF line ends.
  ExpectTetrahedron(
      ReadMesh("OFF 4 4 0 # counts\r\n0 0 0\r\n1 0 0 # v\r\n0 1 0\r\n0 0 1\r\n"
               "3 0 2 1\r\n3 0 1 3 #f\r\n3 0 3 2\r\n3 1 2 3\r\n",
               Named("crlf.off")),
      "crlf");
}

TEST(ReadOff, IgnoresFaceColours) {
  ExpectTetrahedron(
      ReadMesh(std::string("OFF\n4 4 0\n") + kVertices +
                   "3 0 2 1 255 0 0\n3 0 1 3 0 255 0 255\n3 0 3 2 0 0 255\n"
                   "3 1 2 3 10 20 30\n",
               Named("int.off")),
      "integer colours");
  ExpectTetrahedron(
      ReadMesh(
          std::string("COFF\n4 4 0\n") +
              "0 0 0 1 0 0 1\n1 0 0 0 1 0 1\n0 1 0 0 0 1 1\n0 0 1 1 1 1 1\n"
              "3 0 2 1 0.5 0.25 0.125\n3 0 1 3 1.0 0.0 0.0 0.75\n"
              "3 0 3 2 0 0 1\n3 1 2 3 0.2 0.2 0.2 # grey\n",
          Named("float.off")),
      "float colours");
}

TEST(ReadOff, ReadsDoublePrecision) {
  absl::StatusOr<Mesh> m =
      ReadMesh("OFF\n3 1 0\n0 0 0\n0.1 0 0\n0 1.0000000000000002 0\n3 0 1 2\n",
               Named("d.off"));
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->vertices[1].x, 0.1);
  EXPECT_EQ(m->vertices[2].y, 1.0000000000000002);
}

TEST(ReadOff, WarnsOnceAboutTextAfterTheAnnouncedData) {
  // An editor's filter script appended to the file (lines 11 on).
  const std::string off = std::string("OFF\n4 4 0\n") + kVertices + kFaces +
                          "\n{ appearance { +edge }\n"
                          "  filter = smooth 3\n"
                          "}\n";
  CapturedLog log;
  ExpectTetrahedron(ReadMesh(off, Named("script.off")), "script");
  EXPECT_EQ(log.Count("warning"), 1) << log.text();
  EXPECT_THAT(log.text(), HasSubstr("\"script.off\""));
  EXPECT_THAT(log.text(), HasSubstr("from line 12 on"));
  EXPECT_THAT(log.text(), HasSubstr("{ appearance"));
}

TEST(ReadOff, SaysNothingAboutTrailingBlanksAndComments) {
  CapturedLog log;
  ExpectTetrahedron(ReadMesh(std::string("OFF\n4 4 0\n") + kVertices + kFaces +
                                 "\n\n# end of file\n   \n",
                             Named("quiet.off")),
                    "quiet");
  EXPECT_EQ(log.text(), "");
}

TEST(ReadOff, ExtraFacesOrVerticesMeanTheHeaderCountIsWrong) {
  const std::string header = "OFF\n4 3 0\n";
  absl::Status s =
      ReadMesh(header + kVertices + kFaces, Named("w.off")).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(s.message()),
              HasSubstr("after the 4 vertices and 3 faces its header "
                        "announces: line 10 reads as another face, so the "
                        "header's face count is wrong"));
  // After the faces, a line of coordinates.
  s = ReadMesh(
          std::string("OFF\n4 4 0\n") + kVertices + kFaces + "0.5 0.5 0.5\n",
          Named("w.off"))
          .status();
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(s.message()),
              HasSubstr("line 11 reads as another vertex, so the header's "
                        "counts are wrong"));
}

TEST(ReadOff, NamesTheLineOfAShortFace) {
  const absl::Status s = ReadMesh(std::string("OFF\n4 4 0\n") + kVertices +
                                      "3 0 2 1\n4 0 1 3\n3 0 3 2\n3 1 2 3\n",
                                  Named("s.off"))
                             .status();
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(s.message()),
              HasSubstr("OFF face 1 on line 8 announces 4 vertices, the line "
                        "has 3"));
}

}  // namespace
}  // namespace radish
