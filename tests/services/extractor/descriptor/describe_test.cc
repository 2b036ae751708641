// The whole pipeline: invariances, formats, the real data set, bad input.
#include "services/extractor/descriptor/describe.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "services/extractor/descriptor/mesh/reader.h"
#include "tests/testing/mesh_factory.h"
#include "tests/testing/mesh_writers.h"
#include "tests/testing/shared_data.h"

namespace radish {
namespace {

using ::testing::HasSubstr;

std::unique_ptr<Describer> MakeDescriber() {
  auto d = Describer::Create(RendererKind::kCpu);
  EXPECT_TRUE(d.ok()) << d.status();
  return d.ok() ? *std::move(d) : nullptr;
}

// Largest |a - b| relative to the largest |a| of the vector (moments near 0
// have no meaningful relative error of their own).
double RelativeDifference(const std::vector<float>& a,
                          const std::vector<float>& b) {
  double scale = 0, diff = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    scale = std::max(scale, std::abs(static_cast<double>(a[i])));
    diff = std::max(diff, std::abs(static_cast<double>(a[i]) - b[i]));
  }
  return scale > 0 ? diff / scale : diff;
}

TEST(Describe, RecordHasTheSpecShape) {
  auto describer = MakeDescriber();
  auto d = describer->Describe(testing::AsymmetricBlob(2), {});
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->version, "radish-rd/1");
  EXPECT_EQ(d->global.size(), 72u);
  EXPECT_EQ(d->local.size(), 468u);
  for (float g : d->global) {
    EXPECT_GE(g, 0.0f);
    EXPECT_LE(g, 1.0f + 1e-6f);
  }
  EXPECT_EQ(d->facts.triangles, testing::AsymmetricBlob(2).triangles.size());
  EXPECT_GT(d->facts.total_area, 0);
  EXPECT_GT(d->facts.bounding_ball.radius, 0);
}

TEST(Describe, InvariantToTranslationAndUniformScale) {
  auto describer = MakeDescriber();
  const Mesh base = testing::AsymmetricBlob(3);
  auto d0 = describer->Describe(base, {});
  ASSERT_TRUE(d0.ok());
  const struct {
    Vec3 shift;
    double scale;
  } cases[] = {{{10, -3, 2.5}, 1.0}, {{0, 0, 0}, 37.5}, {{-100, 40, 7}, 0.01}};
  for (const auto& c : cases) {
    Mesh moved = base;
    for (Vec3& v : moved.vertices) v = c.scale * v + c.shift;
    auto d1 = describer->Describe(moved, {});
    ASSERT_TRUE(d1.ok());
    EXPECT_LT(RelativeDifference(d0->global, d1->global), 1e-4) << c.scale;
    EXPECT_LT(RelativeDifference(d0->local, d1->local), 1e-4) << c.scale;
  }
}

// Tolerance under rotation with alignment: rotating moves the mesh off the
// pixel grid, so rasterisation differs at silhouette edges; measured on this
// blob the largest relative difference stays below a few 1e-3.
TEST(Describe, AlignedDescriptorsAreRotationInvariant) {
  auto describer = MakeDescriber();
  const Mesh base = testing::AsymmetricBlob(3);
  for (Alignment align : {Alignment::kPca, Alignment::kCpca}) {
    DescriptorParams params;
    params.align = align;
    auto d0 = describer->Describe(base, params);
    ASSERT_TRUE(d0.ok());
    for (uint64_t seed = 1; seed <= 5; ++seed) {
      Mesh rotated = base;
      Rotate(testing::RandomRotation(seed), rotated);
      auto d1 = describer->Describe(rotated, params);
      ASSERT_TRUE(d1.ok());
      EXPECT_LT(RelativeDifference(d0->global, d1->global), 2e-3)
          << AlignmentName(align) << " seed " << seed;
      EXPECT_LT(RelativeDifference(d0->local, d1->local), 2e-2)
          << AlignmentName(align) << " seed " << seed;
    }
  }
}

TEST(Describe, UnalignedDescriptorSeesRotation) {
  // The control for the test above: without alignment a rotation changes G.
  auto describer = MakeDescriber();
  const Mesh base = testing::AsymmetricBlob(3);
  Mesh rotated = base;
  Rotate(testing::RandomRotation(3), rotated);
  auto d0 = describer->Describe(base, {});
  auto d1 = describer->Describe(rotated, {});
  ASSERT_TRUE(d0.ok() && d1.ok());
  EXPECT_GT(RelativeDifference(d0->global, d1->global), 0.05);
}

TEST(Describe, EveryFormatGivesTheSameDescriptorAsObj) {
  auto describer = MakeDescriber();
  // Binary formats carry float32, so compare meshes rounded to float.
  const Mesh mesh = testing::RoundToFloat(testing::AsymmetricBlob(2));
  auto obj = ReadMesh(testing::WriteObj(mesh), {.format_hint = "obj"});
  ASSERT_TRUE(obj.ok()) << obj.status();
  auto reference = describer->Describe(*obj, {});
  ASSERT_TRUE(reference.ok());
  const std::map<std::string, std::string> files = {
      {"a.off", testing::WriteOff(mesh)},
      {"a.ply", testing::WritePlyAscii(mesh)},
      {"b.ply", testing::WritePlyBinary(mesh)},
      {"a.stl", testing::WriteStlAscii(mesh)},
      {"b.stl", testing::WriteStlBinary(mesh)}};
  for (const auto& [name, bytes] : files) {
    auto m = ReadMesh(bytes, {.filename = name});
    ASSERT_TRUE(m.ok()) << name << ": " << m.status();
    EXPECT_EQ(m->triangles.size(), mesh.triangles.size()) << name;
    auto d = describer->Describe(*m, {});
    ASSERT_TRUE(d.ok()) << name;
    EXPECT_LT(RelativeDifference(reference->global, d->global), 1e-5) << name;
    EXPECT_LT(RelativeDifference(reference->local, d->local), 1e-5) << name;
  }
}

TEST(Describe, RejectsBadParametersWithoutComputing) {
  auto describer = MakeDescriber();
  const Mesh mesh = testing::Box({1, 1, 1});
  DescriptorParams p;
  p.bin_degrees = 7;
  EXPECT_THAT(describer->Describe(mesh, p).status().message(),
              HasSubstr("bin_degrees"));
  p = {};
  p.grid = 0;
  EXPECT_EQ(describer->Describe(mesh, p).status().code(),
            absl::StatusCode::kInvalidArgument);
  p = {};
  p.gray_offset = 1.5;
  EXPECT_EQ(describer->Describe(mesh, p).status().code(),
            absl::StatusCode::kInvalidArgument);
  p = {};
  p.views = 12;
  EXPECT_EQ(describer->Describe(mesh, p).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(Describe, RejectsDegenerateMeshesBuiltInMemory) {
  auto describer = MakeDescriber();
  Mesh flat;
  flat.vertices = {{1, 1, 1}, {1, 1, 1}, {1, 1, 1}};
  flat.triangles = {{0, 1, 2}};
  EXPECT_EQ(describer->Describe(flat, {}).status().code(),
            absl::StatusCode::kInvalidArgument);
  Mesh empty;
  EXPECT_EQ(describer->Describe(empty, {}).status().code(),
            absl::StatusCode::kInvalidArgument);
}

// Concatenation of the single-frame descriptors of `frames`, in order.
std::pair<std::vector<float>, std::vector<float>> ConcatenatedFrames(
    Describer& describer, const Mesh& mesh, DescriptorParams params,
    const std::vector<Alignment>& frames) {
  std::vector<float> g, l;
  params.frames = {};
  for (Alignment a : frames) {
    params.align = a;
    auto d = describer.Describe(mesh, params);
    EXPECT_TRUE(d.ok()) << d.status();
    if (!d.ok()) return {};
    g.insert(g.end(), d->global.begin(), d->global.end());
    l.insert(l.end(), d->local.begin(), d->local.end());
  }
  return {g, l};
}

TEST(Describe, FramesConcatenateTheSingleFrameDescriptorsExactly) {
  auto describer = MakeDescriber();
  const Mesh mesh = testing::AsymmetricBlob(2);
  DescriptorParams params;
  params.frames = {Alignment::kNone, Alignment::kCpca};
  auto d = describer->Describe(mesh, params);
  ASSERT_TRUE(d.ok()) << d.status();
  ASSERT_EQ(d->global.size(), 144u);
  ASSERT_EQ(d->local.size(), 936u);
  const auto [g, l] =
      ConcatenatedFrames(*describer, mesh, params, params.frames);
  EXPECT_EQ(d->global, g);  // bit for bit
  EXPECT_EQ(d->local, l);
  EXPECT_TRUE(d->params == params);
  auto none = describer->Describe(mesh, {});
  ASSERT_TRUE(none.ok());
  EXPECT_EQ(d->facts.triangles, none->facts.triangles);
  EXPECT_EQ(d->facts.total_area, none->facts.total_area);
  // The blob is asymmetric, so the cpca half differs from the none half: a
  // frame described twice would not pass.
  EXPECT_NE(std::vector<float>(d->local.begin(), d->local.begin() + 468),
            std::vector<float>(d->local.begin() + 468, d->local.end()));
}

TEST(Describe, ThreeFramesKeepTheirOrderAndOtherParams) {
  auto describer = MakeDescriber();
  const Mesh mesh = testing::AsymmetricBlob(1);
  DescriptorParams params;
  params.grid = 2;
  params.gray_offset = 0.25;
  params.image_size = 64;
  params.align = Alignment::kCpca;
  params.frames = {Alignment::kCpca, Alignment::kNone, Alignment::kPca};
  auto d = describer->Describe(mesh, params);
  ASSERT_TRUE(d.ok()) << d.status();
  ASSERT_EQ(d->global.size(), 216u);
  ASSERT_EQ(d->local.size(), 1404u);
  const auto [g, l] =
      ConcatenatedFrames(*describer, mesh, params, params.frames);
  EXPECT_EQ(d->global, g);
  EXPECT_EQ(d->local, l);
}

TEST(Describe, SqrtValuesAreTheSquareRootsOfTheRawValues) {
  auto describer = MakeDescriber();
  const Mesh mesh = testing::AsymmetricBlob(2);
  for (bool two_frames : {false, true}) {
    DescriptorParams raw;
    if (two_frames) raw.frames = {Alignment::kNone, Alignment::kCpca};
    DescriptorParams rooted = raw;
    rooted.sqrt_values = true;
    auto r = describer->Describe(mesh, raw);
    auto s = describer->Describe(mesh, rooted);
    ASSERT_TRUE(r.ok() && s.ok());
    ASSERT_EQ(s->global.size(), r->global.size());
    ASSERT_EQ(s->local.size(), r->local.size());
    int changed = 0;
    for (size_t i = 0; i < r->global.size(); ++i) {
      EXPECT_EQ(s->global[i], std::sqrt(std::max(r->global[i], 0.0f))) << i;
      changed += s->global[i] != r->global[i];
    }
    for (size_t i = 0; i < r->local.size(); ++i) {
      EXPECT_EQ(s->local[i], std::sqrt(std::max(r->local[i], 0.0f))) << i;
      changed += s->local[i] != r->local[i];
    }
    // Values other than 0 and 1 move, so sqrt was not skipped.
    EXPECT_GT(changed, 100) << two_frames;
  }
}

TEST(Describe, RejectsBadFramesWithoutComputing) {
  auto describer = MakeDescriber();
  const Mesh mesh = testing::Box({1, 1, 1});
  DescriptorParams p;
  p.frames = {Alignment::kNone, Alignment::kNone};
  auto d = describer->Describe(mesh, p);
  EXPECT_EQ(d.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(d.status().message(), HasSubstr("frames"));
  p.frames = {Alignment::kPca, Alignment::kNone};  // align is none
  EXPECT_THAT(describer->Describe(mesh, p).status().message(),
              HasSubstr("first frame"));
  EXPECT_EQ(describer->RenderViews(mesh, p).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(Describe, DevSetDescribesEveryMesh) {
  RADISH_REQUIRE_SHARED_DATA(dir);
  auto describer = MakeDescriber();
  int described = 0;
  std::vector<std::string> failures;
  for (const std::string& id : testing::ShapesDevModels(dir)) {
    const std::string path = dir + "/meshes/" + id + ".obj";
    auto mesh = ReadMeshFile(path);
    if (!mesh.ok()) {
      failures.push_back(id + ": " + std::string(mesh.status().message()));
      continue;
    }
    auto d = describer->Describe(*std::move(mesh), {});
    if (!d.ok()) {
      failures.push_back(id + ": " + std::string(d.status().message()));
      continue;
    }
    bool finite = true;
    for (float v : d->global) finite &= std::isfinite(v);
    for (float v : d->local) finite &= std::isfinite(v);
    EXPECT_TRUE(finite) << id;
    EXPECT_GT(d->local[0], 0.0f) << id << ": an empty first view";
    ++described;
  }
  // Every mesh of the dev set is a valid triangle mesh (its README's sanity
  // check), so none may fail.
  EXPECT_EQ(described, 300) << ::testing::PrintToString(failures);
}

}  // namespace
}  // namespace radish

#include "services/extractor/descriptor/geometry/local_centres.h"

namespace radish {
namespace {

// Through the whole pipeline: the pixel under a visible vertex's projection
// holds that vertex's gray g(d(v)), up to the change of the interpolated gray
// over half a pixel (|grad g| <= about 2 per unit here; half a pixel diagonal
// is 0.0055 at W = 256, so 0.02 leaves room; a wrong axis, sign or image
// orientation moves it by 0.1 to 1).
TEST(Describe, RenderedGrayAtAVertexIsItsDistanceToTheNearestCentre) {
  auto describer = MakeDescriber();
  const Mesh sphere = testing::Icosphere(
      4);  // centred unit sphere: normalising is the identity
  DescriptorParams params;
  params.gray_offset = 0.25;
  auto views = describer->RenderViews(sphere, params);
  ASSERT_TRUE(views.ok()) << views.status();
  const std::vector<float> gray =
      VertexGray(sphere, params.grid, params.gray_offset);
  const int w = views->width;
  int checked = 0;
  for (int v = 0; v < kViewCount; ++v) {
    const ViewCamera& cam = StandardViews()[v];
    for (size_t i = 0; i < sphere.vertices.size(); ++i) {
      const Vec3& p = sphere.vertices[i];
      if (Dot(p, cam.toward_camera) < 0.3) continue;  // hidden or at the rim
      const double sx = Dot(p, cam.right), sy = Dot(p, cam.up);
      const int col = static_cast<int>((sx + 1) / 2 * w);
      const int row = static_cast<int>((1 - sy) / 2 * w);
      const float pixel =
          views->pixels[static_cast<size_t>(v) * w * w + row * w + col];
      EXPECT_NEAR(pixel, gray[i], 0.02) << "view " << v << " vertex " << i;
      ++checked;
    }
  }
  EXPECT_GT(checked, 13 * 800);  // about 900 vertices face each camera
}

}  // namespace
}  // namespace radish
