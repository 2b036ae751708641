// Describer::DescribePoses: one descriptor per element of the cube group, by
// rendering every pose (the reference) or by permuting 26 views rendered once.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "services/extractor/descriptor/describe.h"
#include "services/extractor/descriptor/geometry/pose_align.h"
#include "services/extractor/descriptor/geometry/min_enclosing_ball.h"
#include "services/extractor/descriptor/mesh/reader.h"
#include "tests/testing/mesh_factory.h"
#include "tests/testing/pose_compare.h"
#include "tests/testing/shared_data.h"

namespace radish {
namespace {

using ::testing::HasSubstr;
using testing::RelativeL1;

// |L_perm - L_rend|_1 / |L_rend|_1 per pose, measured with
// tests/bench/pose_agreement on all 300 dev meshes x 47 poses (CPU renderer,
// W 256; docs/retrieval.md): median 1.0e-3, p95 4.9e-3 (align none, N 3,
// o 0) and 9.2e-4, 3.6e-3, max 0.025 (cpca, N 2, o 0.25). The difference is
// pixel sampling of the body-diagonal views, whose in-plane rotation is a
// multiple of 60°; face and edge views turn by multiples of 90° and agree to
// float rounding except where a silhouette edge ties. The 12 dev meshes below
// measured median 9.4e-4, p95 3.0e-3, max 4.1e-3; the boxes, with long
// straight silhouettes, a median of 3.2e-3. Bounds: about 3x those.
constexpr double kPoseMaxRelL1 = 0.03;
constexpr double kShapeMedianRelL1 = 0.008;
constexpr double kDevMedianRelL1 = 0.003;
constexpr double kDevP95RelL1 = 0.01;
constexpr double kGlobalTolerance = 1e-6;

std::unique_ptr<Describer> MakeDescriber() {
  auto d = Describer::Create(RendererKind::kCpu);
  EXPECT_TRUE(d.ok()) << d.status();
  return d.ok() ? *std::move(d) : nullptr;
}

double MaxAbsDifference(const std::vector<float>& a,
                        const std::vector<float>& b) {
  double m = 0;
  for (size_t k = 0; k < a.size(); ++k)
    m = std::max(m, std::fabs(double(a[k]) - b[k]));
  return m;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

DescriptorParams TolerantParams(Alignment align) {
  DescriptorParams p;
  p.grid = 2;
  p.gray_offset = 0.25;
  p.align = align;
  return p;
}

// Permuted against rendered for every pose of the group: returns the
// per-pose relative L1 differences of L (pose 0 excluded: equal by
// construction, checked separately).
std::vector<double> ComparePoseMethods(Describer& describer, const Mesh& mesh,
                                       const DescriptorParams& params,
                                       const std::string& label) {
  auto rendered =
      describer.DescribePoses(mesh, params, 48, PoseMethod::kRendered);
  auto permuted =
      describer.DescribePoses(mesh, params, 48, PoseMethod::kPermutedViews);
  EXPECT_TRUE(rendered.ok()) << rendered.status();
  EXPECT_TRUE(permuted.ok()) << permuted.status();
  std::vector<double> rel;
  if (!rendered.ok() || !permuted.ok()) return rel;
  EXPECT_EQ(rendered->size(), 48u);
  EXPECT_EQ(permuted->size(), 48u);
  for (size_t r = 0; r < rendered->size(); ++r) {
    const Descriptor& a = (*permuted)[r];
    const Descriptor& b = (*rendered)[r];
    EXPECT_LE(MaxAbsDifference(a.global, b.global), kGlobalTolerance)
        << label << " pose " << r;
    if (r == 0) {
      EXPECT_EQ(a.local, b.local) << label;
      continue;
    }
    rel.push_back(RelativeL1(a.local, b.local));
    EXPECT_LE(rel.back(), kPoseMaxRelL1) << label << " pose " << r;
  }
  return rel;
}

TEST(DescribePoses, OneDescriptorPerGroupElement) {
  auto describer = MakeDescriber();
  const DescriptorParams params = TolerantParams(Alignment::kCpca);
  for (PoseMethod method :
       {PoseMethod::kRendered, PoseMethod::kPermutedViews}) {
    for (int size : {1, 24, 48}) {
      auto poses = describer->DescribePoses(testing::AsymmetricBlob(2), params,
                                            size, method);
      ASSERT_TRUE(poses.ok()) << poses.status();
      ASSERT_EQ(poses->size(), static_cast<size_t>(size));
      for (const Descriptor& d : *poses) {
        EXPECT_EQ(d.params, params);
        EXPECT_EQ(d.global.size(), 72u);
        EXPECT_EQ(d.local.size(), 468u);
        EXPECT_EQ(d.facts.triangles, (*poses)[0].facts.triangles);
      }
    }
  }
}

TEST(DescribePoses, IdentityIsDescribeBitForBit) {
  auto describer = MakeDescriber();
  const Mesh meshes[] = {testing::AsymmetricBlob(3),
                         testing::Box({1, 0.6, 0.3}, {0.2, -0.1, 0.4})};
  for (const Mesh& mesh : meshes) {
    for (Alignment align : {Alignment::kNone, Alignment::kCpca}) {
      for (const DescriptorParams& params :
           {DescriptorParams{}, TolerantParams(align)}) {
        DescriptorParams p = params;
        p.align = align;
        auto d = describer->Describe(mesh, p);
        ASSERT_TRUE(d.ok()) << d.status();
        for (PoseMethod method :
             {PoseMethod::kRendered, PoseMethod::kPermutedViews}) {
          for (int size : {1, 48}) {
            auto poses = describer->DescribePoses(mesh, p, size, method);
            ASSERT_TRUE(poses.ok()) << poses.status();
            const Descriptor& first = (*poses)[0];
            EXPECT_EQ(first.global, d->global);
            EXPECT_EQ(first.local, d->local);
            EXPECT_EQ(first.version, d->version);
            EXPECT_EQ(first.facts.vertices, d->facts.vertices);
            EXPECT_EQ(first.facts.total_area, d->facts.total_area);
            EXPECT_EQ(first.facts.bounding_ball.radius,
                      d->facts.bounding_ball.radius);
          }
        }
      }
    }
  }
}

// The reference itself: pose r is the descriptor of R * (normalised, aligned
// mesh). Describe() of that mesh normalises it again (a ball of radius 1
// about 0, up to rounding), hence a tolerance.
TEST(DescribePoses, RenderedPoseIsTheDescriptorOfThePosedMesh) {
  auto describer = MakeDescriber();
  Mesh mesh = testing::AsymmetricBlob(3);
  const DescriptorParams params = TolerantParams(Alignment::kCpca);
  auto poses =
      describer->DescribePoses(mesh, params, 48, PoseMethod::kRendered);
  ASSERT_TRUE(poses.ok()) << poses.status();

  std::vector<Vec3> points(mesh.vertices);
  const Ball ball = MinEnclosingBall(points);
  TranslateAndScale(ball.center, 1.0 / ball.radius, mesh);
  Rotate(ComputeAlignment(mesh, Alignment::kCpca), mesh);
  DescriptorParams unaligned = params;
  unaligned.align = Alignment::kNone;
  const std::vector<Mat3> group = CubeGroup(48);
  for (int r : {1, 5, 13, 23, 24, 30, 47}) {
    Mesh posed = mesh;
    Rotate(group[r], posed);
    auto d = describer->Describe(posed, unaligned);
    ASSERT_TRUE(d.ok()) << d.status();
    EXPECT_LT(MaxAbsDifference((*poses)[r].global, d->global), 1e-4) << r;
    EXPECT_LT(RelativeL1((*poses)[r].local, d->local), 1e-3) << r;
  }
}

TEST(DescribePoses, PermutedViewsMatchRenderedOnAnalyticShapes) {
  auto describer = MakeDescriber();
  const struct {
    const char* name;
    Mesh mesh;
  } cases[] = {
      {"box", testing::Box({1, 0.6, 0.3})},
      {"offset box", testing::Box({0.9, 0.5, 0.7}, {0.3, 0.1, -0.2})},
      {"blob", testing::AsymmetricBlob(3)},
      {"torus", testing::Torus(1, 0.3, 48, 24)},
  };
  for (const auto& c : cases) {
    for (Alignment align : {Alignment::kNone, Alignment::kCpca}) {
      std::vector<double> rel =
          ComparePoseMethods(*describer, c.mesh, TolerantParams(align), c.name);
      ASSERT_EQ(rel.size(), 47u);
      EXPECT_LE(Median(rel), kShapeMedianRelL1) << c.name;
    }
  }
}

// The agreement is not trivial: the poses of an asymmetric shape differ from
// each other far more than the two methods differ.
TEST(DescribePoses, PosesOfAnAsymmetricShapeDiffer) {
  auto describer = MakeDescriber();
  auto poses = describer->DescribePoses(testing::AsymmetricBlob(3),
                                        TolerantParams(Alignment::kCpca), 48,
                                        PoseMethod::kPermutedViews);
  ASSERT_TRUE(poses.ok()) << poses.status();
  for (size_t r = 1; r < poses->size(); ++r) {
    EXPECT_GT(RelativeL1((*poses)[r].local, (*poses)[0].local),
              3 * kPoseMaxRelL1)
        << r;
    EXPECT_GT(MaxAbsDifference((*poses)[r].global, (*poses)[0].global), 0.01)
        << r;
  }
}

TEST(DescribePoses, PermutedViewsMatchRenderedOnDevMeshes) {
  RADISH_REQUIRE_SHARED_DATA(dev);
  const std::vector<std::string> models = testing::ShapesDevModels(dev);
  ASSERT_GE(models.size(), 12u);
  auto describer = MakeDescriber();
  std::vector<double> all;
  // Every 25th model: 12 meshes of different classes.
  for (size_t i = 0; i < models.size(); i += 25) {
    auto mesh = ReadMeshFile(dev + "/meshes/" + models[i] + ".obj");
    ASSERT_TRUE(mesh.ok()) << mesh.status();
    for (Alignment align : {Alignment::kNone, Alignment::kCpca}) {
      std::vector<double> rel = ComparePoseMethods(
          *describer, *mesh, TolerantParams(align), models[i]);
      all.insert(all.end(), rel.begin(), rel.end());
    }
  }
  std::sort(all.begin(), all.end());
  std::printf("dev poses: %zu, rel L1 median %.3g p95 %.3g max %.3g\n",
              all.size(), all[all.size() / 2], all[all.size() * 95 / 100],
              all.back());
  EXPECT_LE(all[all.size() / 2], kDevMedianRelL1);
  EXPECT_LE(all[all.size() * 95 / 100], kDevP95RelL1);
}

TEST(DescribePoses, Deterministic) {
  auto a = MakeDescriber();
  auto b = MakeDescriber();
  const Mesh mesh = testing::AsymmetricBlob(3);
  const DescriptorParams params = TolerantParams(Alignment::kCpca);
  for (PoseMethod method :
       {PoseMethod::kRendered, PoseMethod::kPermutedViews}) {
    auto first = a->DescribePoses(mesh, params, 48, method);
    auto again = a->DescribePoses(mesh, params, 48, method);
    auto fresh = b->DescribePoses(mesh, params, 48, method);
    ASSERT_TRUE(first.ok() && again.ok() && fresh.ok());
    for (size_t r = 0; r < first->size(); ++r) {
      EXPECT_EQ((*first)[r].global, (*again)[r].global);
      EXPECT_EQ((*first)[r].local, (*again)[r].local);
      EXPECT_EQ((*first)[r].global, (*fresh)[r].global);
      EXPECT_EQ((*first)[r].local, (*fresh)[r].local);
    }
  }
}

TEST(DescribePoses, StageTimesCoverThePoses) {
  auto describer = MakeDescriber();
  StageTimes times;
  times.render_ms = 1e9;  // reset by the call
  auto poses = describer->DescribePoses(testing::AsymmetricBlob(2), {}, 48,
                                        PoseMethod::kPermutedViews, &times);
  ASSERT_TRUE(poses.ok());
  EXPECT_GT(times.render_ms, 0);
  EXPECT_LT(times.render_ms, 1e9);
  EXPECT_GT(times.global_ms, 0);
}

TEST(DescribePoses, BadInputIsInvalidArgument) {
  auto describer = MakeDescriber();
  for (PoseMethod method :
       {PoseMethod::kRendered, PoseMethod::kPermutedViews}) {
    for (int size : {-1, 0, 2, 23, 25, 47, 49}) {
      auto poses = describer->DescribePoses(testing::AsymmetricBlob(1), {},
                                            size, method);
      ASSERT_FALSE(poses.ok()) << size;
      EXPECT_EQ(poses.status().code(), absl::StatusCode::kInvalidArgument);
      EXPECT_THAT(poses.status().message(), HasSubstr("1, 24 or 48"));
    }
    DescriptorParams bad;
    bad.bin_degrees = 7;
    auto poses =
        describer->DescribePoses(testing::AsymmetricBlob(1), bad, 48, method);
    EXPECT_EQ(poses.status().code(), absl::StatusCode::kInvalidArgument);
    Mesh broken = testing::AsymmetricBlob(1);
    broken.triangles.push_back({0, 1, 999999});
    poses = describer->DescribePoses(broken, {}, 48, method);
    EXPECT_EQ(poses.status().code(), absl::StatusCode::kInvalidArgument);
  }
}

// Measured (docs/descriptor.md): poses add nothing on top of two frames, so
// DescribePoses refuses them rather than define 48 x frames descriptors.
TEST(DescribePoses, SeveralFramesAreRefused) {
  auto describer = MakeDescriber();
  DescriptorParams p;
  p.frames = {Alignment::kNone, Alignment::kCpca};
  for (PoseMethod method :
       {PoseMethod::kRendered, PoseMethod::kPermutedViews}) {
    auto poses =
        describer->DescribePoses(testing::AsymmetricBlob(1), p, 24, method);
    EXPECT_EQ(poses.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(poses.status().message(), HasSubstr("single frame"));
  }
  // One frame equal to align is the plain descriptor and is allowed.
  p.frames = {Alignment::kNone};
  EXPECT_TRUE(describer->DescribePoses(testing::AsymmetricBlob(1), p, 24).ok());
}

TEST(DescribePoses, SqrtValuesApplyToEveryPose) {
  auto describer = MakeDescriber();
  const Mesh mesh = testing::AsymmetricBlob(1);
  DescriptorParams raw = TolerantParams(Alignment::kCpca);
  DescriptorParams rooted = raw;
  rooted.sqrt_values = true;
  for (PoseMethod method :
       {PoseMethod::kRendered, PoseMethod::kPermutedViews}) {
    auto r = describer->DescribePoses(mesh, raw, 24, method);
    auto s = describer->DescribePoses(mesh, rooted, 24, method);
    ASSERT_TRUE(r.ok() && s.ok());
    ASSERT_EQ(r->size(), s->size());
    for (size_t k = 0; k < r->size(); ++k) {
      const Descriptor &a = (*r)[k], &b = (*s)[k];
      ASSERT_EQ(a.global.size(), b.global.size());
      ASSERT_EQ(a.local.size(), b.local.size());
      for (size_t i = 0; i < a.global.size(); ++i)
        ASSERT_EQ(b.global[i], std::sqrt(std::max(a.global[i], 0.0f))) << k;
      for (size_t i = 0; i < a.local.size(); ++i)
        ASSERT_EQ(b.local[i], std::sqrt(std::max(a.local[i], 0.0f))) << k;
    }
    // Pose 0 is still Describe() bit for bit.
    auto d = describer->Describe(mesh, rooted);
    ASSERT_TRUE(d.ok());
    EXPECT_EQ((*s)[0].local, d->local);
    EXPECT_EQ((*s)[0].global, d->global);
  }
}

}  // namespace
}  // namespace radish
