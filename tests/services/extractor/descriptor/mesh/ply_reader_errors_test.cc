// ReadPly on bad input: truncated, out of range, counts the input cannot
// hold, unknown header parts, missing coordinates, wrong counts, limits;
// every refusal's message is checked. Then random damage to valid files:
// never a crash, either a mesh or a reason.
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "gtest/gtest.h"
#include "services/extractor/descriptor/mesh/ply_reader.h"
#include "tests/services/extractor/descriptor/mesh/mesh_test_util.h"
#include "tests/services/extractor/descriptor/mesh/ply_test_inputs.h"
#include "tests/services/extractor/descriptor/mesh/reader_test_inputs.h"
#include "tests/testing/mesh_factory.h"
#include "tests/testing/mesh_writers.h"

namespace radish {
namespace {

using testing::IsInvalid;
using testing::kXyzFloat;
using testing::PlyBytes;
using testing::PlyHead;
using testing::WritePly;

absl::Status PlyStatus(const std::string& bytes, MeshLimits limits = {}) {
  return ReadPly(bytes, limits).status();
}

// Four vertices and two faces in ASCII, `faces` the face lines.
std::string SmallAscii(const std::string& faces, int face_count = 2) {
  return PlyHead("ascii", absl::StrCat("element vertex 4\n", kXyzFloat,
                                       "element face ", face_count,
                                       "\nproperty list uchar int "
                                       "vertex_indices\n")) +
         "0 0 0\n1 0 0\n0 1 0\n0 0 1\n" + faces;
}

TEST(ReadPlyErrors, TruncatedDataNamesTheElementAndRecord) {
  const Mesh mesh = testing::Icosphere(1);  // 42 vertices, 80 faces
  const std::string bin = WritePly(mesh, {});
  const size_t body = bin.find("end_header\n") + 11;
  // 12 bytes a vertex, 13 a face: cut inside face 57.
  EXPECT_INVALID(PlyStatus(bin.substr(0, body + 42 * 12 + 57 * 13 + 5)),
                 "PLY header announces 80 faces, file ends after 57 "
                 "(truncated?)");
  // Inside the vertices the counts no longer fit the bytes left.
  EXPECT_INVALID(PlyStatus(bin.substr(0, body + 10 * 12 + 4)),
                 "PLY header announces 42 vertices and 80 faces, more than "
                 "the remaining 124 bytes can hold (truncated?)");
  const std::string ascii = WritePly(mesh, {"ascii", "double"});
  EXPECT_INVALID(PlyStatus(ascii.substr(0, ascii.rfind("\n3 ") + 6)),
                 "PLY header announces 80 faces, file ends after 79");
  EXPECT_INVALID(PlyStatus(SmallAscii("3 0 1 2\n3 0")),
                 "PLY header announces 2 faces, file ends after 1");
  EXPECT_INVALID(PlyStatus(bin.substr(0, body - 3)), "no end_header line");
}

TEST(ReadPlyErrors, IndicesOutOfRangeSayWhere) {
  EXPECT_INVALID(PlyStatus(SmallAscii("3 0 1 2\n3 0 1 4\n")),
                 "PLY face 1 refers to vertex 4 of 4 (on line 15)");
  EXPECT_INVALID(PlyStatus(SmallAscii("3 0 -1 2\n3 0 1 2\n")),
                 "PLY face 0 refers to vertex -1 of 4");
  const std::string head =
      PlyHead("binary_little_endian",
              absl::StrCat("element vertex 3\n", kXyzFloat,
                           "element tristrips 1\nproperty list int int "
                           "vertex_indices\n"));
  PlyBytes bin(false, head);
  for (int i = 0; i < 9; ++i) bin.Add(float(i == 3 || i == 7));
  bin.Add(int32_t{4}, int32_t{0}, int32_t{1}, int32_t{-2}, int32_t{2});
  EXPECT_INVALID(PlyStatus(bin.str()),
                 absl::StrCat("PLY tristrips 0 refers to vertex -2 of 3 (at "
                              "byte ",
                              head.size() + 36 + 12, ")"));
}

TEST(ReadPlyErrors, CountsTheInputCannotHoldAreRefusedBeforeReading) {
  EXPECT_INVALID(
      PlyStatus(PlyHead("binary_big_endian",
                        absl::StrCat("element vertex 4000000000\n", kXyzFloat,
                                     "element face 1\nproperty list uchar "
                                     "int vertex_indices\n"))),
      "PLY header announces 4000000000 vertices and 1 faces, more than the "
      "remaining 0 bytes can hold (truncated?)");
  EXPECT_INVALID(
      PlyStatus(SmallAscii("200 0 1 2\n3 0 1 2\n")),
      "PLY header announces 2 faces, file ends after 0 (truncated?): "
      "face 0 has a list of 200 values on line 14, more than the "
      "remaining 15 bytes can hold");
  const std::string head = PlyHead(
      "binary_little_endian",
      absl::StrCat("element vertex 3\n", kXyzFloat,
                   "element face 1\nproperty list int uint vertex_indices\n"));
  PlyBytes bin(false, head);
  for (int i = 0; i < 9; ++i) bin.Add(float(i == 3 || i == 7));
  bin.Add(int32_t{-3}, 0u, 1u, 2u);
  EXPECT_INVALID(PlyStatus(bin.str()), "PLY face 0: list has a count of -3");
}

TEST(ReadPlyErrors, UnknownFormatsTypesAndKeywordsNameTheLine) {
  const std::string vertex = absl::StrCat("element vertex 1\n", kXyzFloat);
  EXPECT_INVALID(
      PlyStatus("ply\nformat binary 1.0\n" + vertex + "end_header\n"),
      "PLY header line 2: format is not ascii, "
      "binary_little_endian or binary_big_endian");
  EXPECT_INVALID(PlyStatus("ply\nformat ascii 2.0\n" + vertex + "end_header\n"),
                 "PLY header line 2: PLY version \"2.0\" is not supported");
  EXPECT_INVALID(
      PlyStatus(PlyHead("ascii", "element vertex 1\nproperty int128 x\n")),
      "PLY header line 4: unknown type in \"property int128 x\"");
  EXPECT_INVALID(PlyStatus(PlyHead("ascii", "elemnt vertex 1\n")),
                 "PLY header line 3: unknown keyword \"elemnt\"");
  EXPECT_INVALID(PlyStatus(PlyHead("ascii", "property float x\n")),
                 "PLY header line 3: property before any element");
  EXPECT_INVALID(PlyStatus(PlyHead("ascii", "element vertex -3\n")),
                 "element \"vertex\" count \"-3\" is not a non-negative "
                 "integer");
  EXPECT_INVALID(
      PlyStatus(PlyHead("ascii", vertex +
                                     "element face 1\nproperty list float int "
                                     "vertex_indices\n")),
      "list \"vertex_indices\" has a count of a floating-point type");
  EXPECT_INVALID(PlyStatus("plx\nformat ascii 1.0\nend_header\n"),
                 "does not start with a \"ply\" line");
  EXPECT_INVALID(
      PlyStatus("ply\nformat ascii 1.0\nformat ascii 1.0\nend_header\n"),
      "PLY header line 3: a second format line");
  EXPECT_INVALID(PlyStatus("ply\nelement vertex 0\nend_header\n"),
                 "end_header before any format line");
}

TEST(ReadPlyErrors, MissingVerticesCoordinatesOrIndicesAreRefused) {
  const std::string face =
      "element face 1\nproperty list uchar int vertex_indices\n";
  EXPECT_INVALID(PlyStatus(PlyHead("ascii", face) + "3 0 1 2\n"),
                 "PLY header has no vertex element with x, y and z");
  EXPECT_INVALID(PlyStatus(PlyHead("ascii",
                                   "element vertex 1\nproperty float x\n"
                                   "property float y\n")),
                 "(element \"vertex\" on line 3 has no \"z\")");
  EXPECT_INVALID(PlyStatus(PlyHead("ascii",
                                   "element vertex 1\nproperty float x\n"
                                   "property float y\nproperty list uchar "
                                   "float z\n")),
                 "PLY vertex property \"z\" (element on line 3) is a list");
  EXPECT_INVALID(PlyStatus(PlyHead(
                     "ascii", absl::StrCat("element vertex 1\n", kXyzFloat,
                                           "element vertex 1\n", kXyzFloat))),
                 "PLY header has two vertex elements (lines 3 and 7)");
  EXPECT_INVALID(
      PlyStatus(PlyHead("ascii", absl::StrCat("element vertex 1\n", kXyzFloat,
                                              "element face 1\nproperty "
                                              "list uchar int corners\n"))),
      "PLY element \"face\" (line 7) has no vertex_indices list");
  EXPECT_INVALID(
      PlyStatus(PlyHead("ascii", absl::StrCat("element vertex 1\n", kXyzFloat,
                                              "element face 1\nproperty "
                                              "int vertex_indices\n"))),
      "PLY face property \"vertex_indices\" (element on line 7) is a scalar");
}

TEST(ReadPlyErrors, TextThatIsNoNumberAndShortFacesAreRefused) {
  const std::string head =
      PlyHead("ascii", absl::StrCat("element vertex 3\n", kXyzFloat,
                                    "element face 1\nproperty list uchar int "
                                    "vertex_indices\n"));
  EXPECT_INVALID(PlyStatus(head + "0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n"),
                 "PLY vertex 1: expected a number, found \"zero\" on line 11 "
                 "(NaN, Inf and text are not numbers here)");
  EXPECT_INVALID(PlyStatus(head + "0 0 0\n1 0 0\n0 1 nan\n3 0 1 2\n"),
                 "PLY vertex 2: expected a number, found \"nan\" on line 12");
  EXPECT_INVALID(PlyStatus(head + "0 0 0\n1 0 0\n0 1 0\nx 0 1 2\n"),
                 "PLY face 0: expected an integer, found \"x\" on line 13");
  EXPECT_INVALID(PlyStatus(head + "0 0 0\n1 0 0\n0 1 0\n3 0 1.5 2\n"),
                 "PLY face 0: expected an integer, found \"1.5\"");
  EXPECT_INVALID(PlyStatus(head + "0 0 0\n1 0 0\n0 1 0\n2 0 1\n"),
                 "PLY face 0 has 2 vertices; a face needs at least 3");
  // Binary faces leave the fast path (one-byte counts, int indices) at an
  // unusual face, and the general one says what is wrong with it.
  PlyBytes faces(false, PlyHead("binary_little_endian",
                                absl::StrCat("element vertex 3\n", kXyzFloat,
                                             "element face 2\nproperty list "
                                             "uchar int vertex_indices\n")));
  for (int i = 0; i < 9; ++i) faces.Add(float(i == 3 || i == 7));
  faces.Add(uint8_t{3}, 0, 1, 2, uint8_t{2}, 0, 1);
  EXPECT_INVALID(PlyStatus(faces.str()),
                 "PLY face 1 has 2 vertices; a face needs at least 3");
  // A float index in binary must be whole too.
  PlyBytes bin(false, PlyHead("binary_little_endian",
                              absl::StrCat("element vertex 3\n", kXyzFloat,
                                           "element face 1\nproperty list "
                                           "uchar float vertex_indices\n")));
  for (int i = 0; i < 9; ++i) bin.Add(float(i == 3 || i == 7));
  bin.Add(uint8_t{3}, 0.f, 1.5f, 2.f);
  EXPECT_INVALID(PlyStatus(bin.str()), "PLY face 0: expected an integer");
}

TEST(ReadPlyErrors, DataThatReadsAsOneMoreRecordMeansAWrongCount) {
  const Mesh mesh = testing::Icosphere(1);
  for (const char* format : {"ascii", "binary_big_endian"}) {
    std::string ply = WritePly(mesh, {format, "double"});
    ply.replace(ply.find("element face 80"), 15, "element face 79");
    EXPECT_INVALID(PlyStatus(ply),
                   "PLY file has data after the 42 vertices and 79 faces its "
                   "header announces: from ")
        << format;
    EXPECT_INVALID(PlyStatus(ply),
                   "it reads as one more face, so the "
                   "header's count of faces is wrong")
        << format;
  }
  // Vertices last: one more vertex.
  const std::string ply =
      PlyHead("ascii", absl::StrCat("element face 1\nproperty list uchar int "
                                    "vertex_indices\nelement vertex 3\n",
                                    kXyzFloat)) +
      "3 0 1 2\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n";
  EXPECT_INVALID(PlyStatus(ply), "from line 14 on it reads as one more vertex");
}

TEST(ReadPlyErrors, FaceLimitHoldsBeforeAndAfterTriangulation) {
  MeshLimits limits;
  limits.max_faces = 5;
  const Mesh box = testing::Box({1, 1, 1});  // 12 triangles
  EXPECT_INVALID(PlyStatus(WritePly(box, {}), limits),
                 "PLY header announces 12 faces, over the limit of 5 "
                 "triangles");
  // Three quads: 6 triangles.
  EXPECT_INVALID(
      PlyStatus(SmallAscii("4 0 1 2 3\n4 0 1 2 3\n4 0 1 2 3\n", 3), limits),
      "6 triangles, over the limit of 5");
  const std::string strips =
      PlyHead("ascii", absl::StrCat("element vertex 4\n", kXyzFloat,
                                    "element tristrips 1\nproperty list uchar "
                                    "int vertex_indices\n")) +
      "0 0 0\n1 0 0\n0 1 0\n0 0 1\n8 0 1 2 3 0 1 2 3\n";
  EXPECT_INVALID(PlyStatus(strips, limits), "6 triangles, over the limit of 5");
  limits.max_faces = 6;
  EXPECT_TRUE(ReadPly(strips, limits).ok());
}

// Random byte changes and cuts of valid files (ASCII and binary, with extra
// properties and a tristrips element): every answer is a mesh whose indices
// are in range, or InvalidArgumentError with a reason.
TEST(ReadPlyErrors, DamagedFilesGiveAMeshOrAReasonNeverACrash) {
  const Mesh mesh = testing::Icosphere(1);
  const std::vector<std::string> valid = {
      WritePly(mesh, {"ascii", "double"}),
      WritePly(mesh, {"binary_little_endian", "float", "uchar", "int"}),
      WritePly(mesh, {"binary_big_endian", "short", "ushort", "uint"}),
      SmallAscii("3 0 1 2\n4 0 1 2 3\n")};
  std::mt19937_64 random(20);
  MeshLimits limits;
  limits.max_faces = 10'000;
  int ok = 0, refused = 0;
  const testing::CapturedLog log;  // the warnings of damaged files
  for (const std::string& original : valid) {
    for (int trial = 0; trial < 1500; ++trial) {
      std::string bytes = original;
      const int kind = trial % 3;
      if (kind == 0) {
        bytes.resize(random() % bytes.size());
      } else {
        const int changes = 1 + random() % 4;
        for (int c = 0; c < changes; ++c) {
          const size_t at = random() % bytes.size();
          bytes[at] = kind == 1 ? static_cast<char>(random())
                                : bytes[at] ^ (1 << (random() % 8));
        }
      }
      const absl::StatusOr<Mesh> m = ReadPly(bytes, limits);
      if (m.ok()) {
        ++ok;
        ASSERT_LE(m->triangles.size(), limits.max_faces);
        for (const Triangle& t : m->triangles) {
          for (const uint32_t v : t) ASSERT_LT(v, m->vertices.size());
        }
      } else {
        ++refused;
        ASSERT_EQ(m.status().code(), absl::StatusCode::kInvalidArgument)
            << m.status();
        ASSERT_FALSE(m.status().message().empty());
      }
    }
  }
  // Both kinds of answer occur, so the damage reached the data.
  EXPECT_GT(ok, 0);
  EXPECT_GT(refused, 0);
}

}  // namespace
}  // namespace radish
