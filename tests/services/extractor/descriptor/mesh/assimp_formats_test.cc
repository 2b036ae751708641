// FBX (ASCII 7.4), 3DS, DirectX .x, DXF and 3MF through assimp, from files the
// tests write (tests/testing/assimp_format_writers.h): the triangles read are
// the ones written, after the node transform and assimp's change of frame
// (assimp_reader.h); every cut of a file and random damage to it is refused
// with InvalidArgument, never a crash; the format table picks assimp by
// extension and by hint.
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "services/extractor/descriptor/mesh/assimp_reader.h"
#include "services/extractor/descriptor/mesh/reader.h"
#include "tests/services/extractor/descriptor/mesh/mesh_test_util.h"
#include "tests/testing/assimp_format_writers.h"

namespace radish {
namespace {

using ::testing::HasSubstr;
using testing::Named;
using testing::PolygonMesh;
using testing::ScaleTranslate;

// A unit quad in z = 0 and a triangle standing on its first edge; every
// coordinate (and every transformed one below) is exact in float32.
PolygonMesh QuadAndTriangle() {
  PolygonMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5, 0, 1}};
  m.faces = {{0, 1, 2, 3}, {0, 4, 1}};
  return m;
}

const ScaleTranslate kNode{{2, 3, 0.5}, {10, -20, 30}};

using Corners = std::array<Vec3, 3>;

// The triangles as corner positions, each turned to start at its least
// corner (so the winding counts, not where a face starts), sorted. With a
// `quantum`, coordinates are first rounded to its multiples (for transforms
// that float32 cannot carry exactly).
std::vector<std::array<double, 9>> Canonical(std::vector<Corners> triangles,
                                             double quantum = 0) {
  const auto key = [](const Vec3& v) { return std::array{v.x, v.y, v.z}; };
  std::vector<std::array<double, 9>> out;
  for (Corners& c : triangles) {
    if (quantum > 0) {
      for (Vec3& v : c) {
        for (int i = 0; i < 3; ++i) v[i] = std::round(v[i] / quantum) * quantum;
      }
    }
    const size_t first = std::min_element(c.begin(), c.end(),
                                          [&](const Vec3& a, const Vec3& b) {
                                            return key(a) < key(b);
                                          }) -
                         c.begin();
    std::rotate(c.begin(), c.begin() + first, c.end());
    out.push_back({c[0].x, c[0].y, c[0].z, c[1].x, c[1].y, c[1].z, c[2].x,
                   c[2].y, c[2].z});
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<Corners> CornersOf(const Mesh& m) {
  std::vector<Corners> out;
  for (const Triangle& t : m.triangles) {
    out.push_back({m.vertices[t[0]], m.vertices[t[1]], m.vertices[t[2]]});
  }
  return out;
}

// What the reader should return: each polygon (its corners reversed first
// when `reverse`) fan-triangulated from its first corner, assimp's choice
// for a convex quad, every corner mapped by `to_world`.
std::vector<Corners> Expected(const PolygonMesh& m,
                              const std::function<Vec3(Vec3)>& to_world,
                              bool reverse = false) {
  std::vector<Corners> out;
  for (std::vector<uint32_t> f : m.faces) {
    if (reverse) std::reverse(f.begin(), f.end());
    for (size_t i = 1; i + 1 < f.size(); ++i) {
      out.push_back({to_world(m.vertices[f[0]]), to_world(m.vertices[f[i]]),
                     to_world(m.vertices[f[i + 1]])});
    }
  }
  return out;
}

Vec3 Moved(Vec3 p, const ScaleTranslate& t) {
  return {t.scale.x * p.x + t.translation.x, t.scale.y * p.y + t.translation.y,
          t.scale.z * p.z + t.translation.z};
}
// assimp's turn of a Z-up file into its Y-up frame.
Vec3 ZUpToYUp(Vec3 p) { return {p.x, p.z, -p.y}; }

TEST(AssimpFormats, FbxAppliesTheModelsTranslationAndScaling) {
  const PolygonMesh m = QuadAndTriangle();
  absl::StatusOr<Mesh> read =
      ReadWithAssimp(testing::WriteFbxAscii(m, kNode), "fbx", {}, "t");
  ASSERT_TRUE(read.ok()) << read.status();
  EXPECT_EQ(Canonical(CornersOf(*read)),
            Canonical(Expected(m, [](Vec3 p) { return Moved(p, kNode); })));
}

TEST(AssimpFormats, FbxModelChainAppliesRotationAndTheParentsTransform) {
  // The child: kNode's scaling and translation; its parent: a quarter turn
  // about z, (x, y, z) -> (-y, x, z), then x + 100.
  const PolygonMesh m = QuadAndTriangle();
  const std::vector<testing::FbxModel> chain = {
      {{{1, 1, 1}, {100, 0, 0}}, {0, 0, 90}}, {kNode, {0, 0, 0}}};
  absl::StatusOr<Mesh> read =
      ReadWithAssimp(testing::WriteFbxAscii(m, chain), "fbx", {}, "t");
  ASSERT_TRUE(read.ok()) << read.status();
  const auto to_world = [](Vec3 p) {
    const Vec3 q = Moved(p, kNode);
    return Vec3{100 - q.y, q.x, q.z};
  };
  EXPECT_EQ(Canonical(CornersOf(*read), 1e-4),
            Canonical(Expected(m, to_world), 1e-4));
}

TEST(AssimpFormats, ThreeDsIsTurnedFromZUpToYUp) {
  const PolygonMesh m = QuadAndTriangle();
  absl::StatusOr<Mesh> read =
      ReadWithAssimp(testing::Write3ds(m), "3ds", {}, "t");
  ASSERT_TRUE(read.ok()) << read.status();
  EXPECT_EQ(Canonical(CornersOf(*read)), Canonical(Expected(m, ZUpToYUp)));
}

TEST(AssimpFormats, ThreeDsMeshMatrixLeavesWorldVerticesInPlace) {
  // 3DS stores vertices in world coordinates; MESH_MATRIX is only the
  // object's frame, which assimp undoes and applies again.
  const PolygonMesh m = QuadAndTriangle();
  absl::StatusOr<Mesh> read =
      ReadWithAssimp(testing::Write3ds(m, &kNode), "3ds", {}, "t");
  ASSERT_TRUE(read.ok()) << read.status();
  EXPECT_EQ(Canonical(CornersOf(*read), 1e-4),
            Canonical(Expected(m, ZUpToYUp), 1e-4));
}

TEST(AssimpFormats, ThreeDsOverUint16CountsIsWrittenAsSeveralObjects) {
  // 70000 triangles of unshared corners: 210000 vertices, four objects.
  PolygonMesh m;
  for (int i = 0; i < 70000; ++i) {
    const double x = i;
    const uint32_t b = static_cast<uint32_t>(m.vertices.size());
    m.vertices.insert(m.vertices.end(), {{x, 0, 0}, {x + 1, 0, 0}, {x, 1, 0}});
    m.faces.push_back({b, b + 1, b + 2});
  }
  absl::StatusOr<Mesh> read =
      ReadWithAssimp(testing::Write3ds(m), "3ds", {}, "t");
  ASSERT_TRUE(read.ok()) << read.status();
  EXPECT_EQ(Canonical(CornersOf(*read)), Canonical(Expected(m, ZUpToYUp)));
}

TEST(AssimpFormats, DirectXFrameMatrixAppliesAndZIsMirroredIntoRightHanded) {
  const PolygonMesh m = QuadAndTriangle();
  absl::StatusOr<Mesh> read =
      ReadWithAssimp(testing::WriteDirectX(m, kNode), "x", {}, "t");
  ASSERT_TRUE(read.ok()) << read.status();
  const auto to_world = [](Vec3 p) {
    const Vec3 q = Moved(p, kNode);
    return Vec3{q.x, q.y, -q.z};
  };
  EXPECT_EQ(Canonical(CornersOf(*read)),
            Canonical(Expected(m, to_world, /*reverse=*/true)));
}

TEST(AssimpFormats, DirectXMatrixOfBareIntegersIsRefusedNotMisread) {
  // assimp reads "2,0" as 2.0 (a decimal comma): the 16 numbers run short.
  std::string x = testing::WriteDirectX(QuadAndTriangle(), kNode);
  const size_t start = x.find("FrameTransformMatrix {") + 22;
  const size_t end = x.find(";;", start);
  x.replace(start, end - start, "2,0,0,0,0,3,0,0,0,0,1,0,10,20,30,1");
  absl::StatusOr<Mesh> m = ReadMesh(x, Named("bare.x"));
  EXPECT_EQ(m.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(m.status().message()),
              HasSubstr("assimp cannot read it"));
}

TEST(AssimpFormats, ThreeMfBuildItemPlacesItsObjectInTheFilesFrame) {
  const PolygonMesh m = QuadAndTriangle();
  for (bool deflate : {false, true}) {
    SCOPED_TRACE(deflate ? "deflated" : "stored");
    absl::StatusOr<Mesh> read =
        ReadWithAssimp(testing::Write3mf(m, kNode, deflate), "3mf", {}, "t");
    ASSERT_TRUE(read.ok()) << read.status();
    EXPECT_EQ(Canonical(CornersOf(*read)),
              Canonical(Expected(m, [](Vec3 p) { return Moved(p, kNode); })));
  }
}

TEST(AssimpFormats, ThreeMfEntryFailingItsCrcIsRefusedNotAborted) {
  // assimp (Debian's, assertions on) would abort the process on it.
  std::string stored = testing::Write3mf(QuadAndTriangle(), kNode);
  stored[stored.find("<vertex x=\"1\"") + 10] = '7';
  absl::StatusOr<Mesh> m = ReadMesh(stored, Named("crc.3mf"));
  EXPECT_EQ(m.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(m.status().message()),
              HasSubstr("entry \"3D/3dmodel.model\" fails its CRC-32 check"));
  // A deflated entry whose compressed bytes are damaged: its CRC or its
  // inflation fails.
  std::string deflated = testing::Write3mf(QuadAndTriangle(), kNode, true);
  const size_t model = deflated.find("3D/3dmodel.model") + 16;
  deflated[model + 40] = static_cast<char>(deflated[model + 40] ^ 0x5a);
  m = ReadMesh(deflated, Named("crc.3mf"));
  EXPECT_EQ(m.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(m.status().message()), HasSubstr("3D/3dmodel.model"));
}

TEST(AssimpFormats, ThreeMfOverTheByteLimitOnceInflatedIsRefused) {
  // 1000 copies of one quad deflate to a fraction of their text.
  PolygonMesh m;
  for (uint32_t i = 0; i < 1000; ++i) {
    m.vertices.insert(m.vertices.end(),
                      {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}});
    m.faces.push_back({4 * i, 4 * i + 1, 4 * i + 2, 4 * i + 3});
  }
  const std::string zip = testing::Write3mf(m, kNode, /*deflate=*/true);
  MeshLimits limits;
  limits.max_bytes = 2 * zip.size();
  absl::StatusOr<Mesh> read = ReadWithAssimp(zip, "3mf", limits, "t");
  EXPECT_EQ(read.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(read.status().message()),
              HasSubstr("inflates to over"));
  limits.max_bytes = 100 * zip.size();
  EXPECT_TRUE(ReadWithAssimp(zip, "3mf", limits, "t").ok());
}

TEST(AssimpFormats, DxfFacesAreReadAndLinesDroppedWithOneWarning) {
  const PolygonMesh m = QuadAndTriangle();
  testing::CapturedLog log;
  absl::StatusOr<Mesh> read = ReadMesh(
      testing::WriteDxf(m, {{Vec3{0, 0, 0}, Vec3{5, 5, 5}}}), Named("d.dxf"));
  ASSERT_TRUE(read.ok()) << read.status();
  EXPECT_EQ(Canonical(CornersOf(*read)), Canonical(Expected(m, ZUpToYUp)));
  EXPECT_EQ(log.Count("warning"), 1) << log.text();
  EXPECT_THAT(log.text(), HasSubstr("\"d.dxf\": 1 point and line"));
}

TEST(AssimpFormats, DxfOfLinesAloneIsRefused) {
  absl::StatusOr<Mesh> read = ReadMesh(
      testing::WriteDxf({}, {{Vec3{0, 0, 0}, Vec3{5, 5, 5}}}), Named("d.dxf"));
  EXPECT_EQ(read.status().code(), absl::StatusCode::kInvalidArgument);
}

struct Written {
  const char* format;
  std::string bytes;
};

std::vector<Written> EveryFormat() {
  const PolygonMesh m = QuadAndTriangle();
  return {{"fbx", testing::WriteFbxAscii(m, kNode)},
          {"3ds", testing::Write3ds(m)},
          {"x", testing::WriteDirectX(m, kNode)},
          {"dxf", testing::WriteDxf(m, {{Vec3{0, 0, 0}, Vec3{1, 1, 1}}})},
          {"3mf", testing::Write3mf(m, kNode)},
          {"3mf", testing::Write3mf(m, kNode, /*deflate=*/true)}};
}

TEST(AssimpFormats, TheTablePicksAssimpByExtensionAndByHint) {
  for (const Written& w : EveryFormat()) {
    SCOPED_TRACE(w.format);
    const std::string upper_name =
        absl::StrCat("scene.", absl::AsciiStrToUpper(w.format));
    absl::StatusOr<FormatDecision> d =
        DecideMeshFormat(w.bytes, Named(upper_name));
    ASSERT_TRUE(d.ok()) << d.status();
    EXPECT_EQ(MeshFormatName(d->format), w.format);
    EXPECT_THAT(d->rule, HasSubstr("extension"));
    absl::StatusOr<Mesh> by_extension = ReadMesh(w.bytes, Named(upper_name));
    ASSERT_TRUE(by_extension.ok()) << by_extension.status();
    EXPECT_EQ(by_extension->triangles.size(), 3u);
    // The hint wins over a file name that says something else.
    ReadOptions hinted = Named("scene.obj");
    hinted.format_hint = w.format;
    absl::StatusOr<Mesh> by_hint = ReadMesh(w.bytes, hinted);
    ASSERT_TRUE(by_hint.ok()) << by_hint.status();
    EXPECT_EQ(Canonical(CornersOf(*by_hint)),
              Canonical(CornersOf(*by_extension)));
    // Without a hint or an extension assimp's formats are not guessed.
    EXPECT_EQ(ReadMesh(w.bytes, Named("scene")).status().code(),
              absl::StatusCode::kInvalidArgument);
  }
}

TEST(AssimpFormats, EveryCutOfAFileIsRefused) {
  for (const Written& w : EveryFormat()) {
    SCOPED_TRACE(w.format);
    ReadOptions o;
    o.format_hint = w.format;
    // Up to the last byte of content: only trailing blanks may go.
    const size_t content = absl::StripTrailingAsciiWhitespace(w.bytes).size();
    for (size_t n = 0; n < content; ++n) {
      absl::StatusOr<Mesh> m = ReadMesh(w.bytes.substr(0, n), o);
      ASSERT_EQ(m.status().code(), absl::StatusCode::kInvalidArgument)
          << "cut at " << n << " of " << w.bytes.size() << ": " << m.status();
    }
    EXPECT_TRUE(ReadMesh(w.bytes.substr(0, content), o).ok());
  }
}

TEST(AssimpFormats, DamagedFilesAreReadOrRefusedNeverCrash) {
  std::mt19937 rng(20);
  for (const Written& w : EveryFormat()) {
    SCOPED_TRACE(w.format);
    ReadOptions o;
    o.format_hint = w.format;
    const testing::CapturedLog quiet;  // damaged faces may read as lines
    int refused = 0;
    for (int i = 0; i < 300; ++i) {
      std::string b = w.bytes;
      for (int k = 0; k < 3; ++k) {
        b[rng() % b.size()] = static_cast<char>(rng());
      }
      absl::StatusOr<Mesh> m = ReadMesh(b, o);
      if (!m.ok()) {
        ASSERT_EQ(m.status().code(), absl::StatusCode::kInvalidArgument)
            << m.status();
        EXPECT_THAT(m.status().message(), HasSubstr("by assimp"));
        ++refused;
      }
    }
    EXPECT_GT(refused, 0);  // the damage was seen at least once
  }
}

TEST(AssimpFormats, GarbageIsRefusedWithAssimpsReason) {
  for (const Written& w : EveryFormat()) {
    SCOPED_TRACE(w.format);
    ReadOptions o;
    o.format_hint = w.format;
    absl::StatusOr<Mesh> m = ReadMesh("this is not a scene\n0\nEOF\n", o);
    EXPECT_EQ(m.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(std::string(m.status().message()),
                ::testing::AnyOf(HasSubstr("assimp cannot read it"),
                                 HasSubstr("no triangles"),
                                 HasSubstr("zip package is damaged")));
  }
}

TEST(AssimpFormats, CutDxfNamesTheMissingEofGroup) {
  const std::string dxf = testing::WriteDxf(QuadAndTriangle());
  absl::StatusOr<Mesh> m =
      ReadMesh(dxf.substr(0, dxf.size() / 2), Named("a.dxf"));
  EXPECT_EQ(m.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(m.status().message(), HasSubstr("EOF group"));
}

}  // namespace
}  // namespace radish
