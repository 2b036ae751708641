// Posing a whole record without its mesh (RecordPosePermutations, poses.h),
// and the descriptor parameters it needs (views 26, a cube-map G, harmonic
// shell energies, pose_group; descriptor.h).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "services/extractor/descriptor/describe.h"
#include "services/extractor/descriptor/record/descriptor.h"
#include "services/extractor/descriptor/geometry/cube_radial_histogram.h"
#include "services/extractor/descriptor/geometry/harmonic_shells.h"
#include "services/extractor/descriptor/geometry/min_enclosing_ball.h"
#include "services/extractor/descriptor/mesh/reader.h"
#include "services/extractor/descriptor/moments/zernike.h"
#include "services/extractor/descriptor/record/poses.h"
#include "tests/testing/mesh_factory.h"
#include "tests/testing/pose_compare.h"
#include "tests/testing/shared_data.h"

namespace radish {
namespace {

using testing::Equal;
using testing::Find;
using ::testing::HasSubstr;
using testing::RelativeL1;

// Bounds on |L_permuted - L_rendered|_1 / |L_rendered|_1: the same
// pixel-sampling difference of the body-diagonal views as in
// describe_poses_test.cc, whose per-pose bound (0.03, from all 300 dev meshes
// x 47 poses) is kept. Medians over the poses, measured here with sqrt
// values (CPU renderer, W 256): blob 6.2e-4 (max 9.3e-4), the 3 dev meshes
// 7.4e-4 (max 8.7e-4); bounds about 4x.
constexpr double kPoseMaxRelL1 = 0.03;
constexpr double kMedianRelL1 = 0.003;
// G's cube cells of R * mesh are those of mesh up to the rounding of
// renormalising (sqrt values in [0, 1]).
constexpr double kCubeTolerance = 1e-5;
// The harmonic energies: the samples rotate with the mesh exactly.
constexpr double kHarmonicRelTolerance = 1e-4;

constexpr int kCubeCells = 3;
constexpr int kCubeSize = 6 * kCubeCells * kCubeCells;       // 54
constexpr int kHarmonicSize = 16 * 16;                       // 256
constexpr int kGlobalSize = kCubeSize + kHarmonicSize;       // 310
constexpr int kLocalSize = kPosedViewCount * kZernikeCount;  // 936

DescriptorParams PosableParams() {
  DescriptorParams p;
  p.align = Alignment::kNone;
  p.grid = 2;
  p.gray_offset = 0.25;
  p.views = 26;
  p.cube_cells = kCubeCells;
  p.harmonic_shells = 16;
  p.harmonic_bands = 16;
  p.harmonic_scale = 4;
  p.pose_group = 48;
  p.sqrt_values = true;
  return p;
}

std::unique_ptr<Describer> MakeDescriber() {
  auto d = Describer::Create(RendererKind::kCpu);
  EXPECT_TRUE(d.ok()) << d.status();
  return d.ok() ? *std::move(d) : nullptr;
}

Mesh Posed(const Mesh& mesh, const Mat3& r) {
  Mesh out = mesh;
  for (Vec3& v : out.vertices) v = r * v;
  return out;
}

// record[permutation[i]], G then L.
Descriptor Permuted(const Descriptor& d, const RecordPermutation& p) {
  Descriptor out = d;
  const size_t g = d.global.size();
  for (size_t i = 0; i < p.size(); ++i) {
    const float v = p[i] < g ? d.global[p[i]] : d.local[p[i] - g];
    (i < g ? out.global[i] : out.local[i - g]) = v;
  }
  return out;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

// Describe(R * mesh) against Describe(mesh) permuted, for the poses listed:
// G's cube cells to kCubeTolerance, the harmonic values to
// kHarmonicRelTolerance, L per pose to kPoseMaxRelL1. Returns L's relative
// differences (pose 0 excluded: checked to be exact).
// With `asymmetric`, also that the unpermuted records differ by far more.
std::vector<double> ComparePosedRecords(Describer& describer, const Mesh& mesh,
                                        const std::vector<int>& poses,
                                        bool asymmetric,
                                        const std::string& label) {
  const DescriptorParams params = PosableParams();
  const std::vector<RecordPermutation> perms = RecordPosePermutations(params);
  const std::vector<Mat3> group = CubeGroup(48);
  EXPECT_EQ(perms.size(), 48u);
  auto canonical = describer.Describe(mesh, params);
  EXPECT_TRUE(canonical.ok()) << canonical.status();
  std::vector<double> rel;
  if (!canonical.ok() || perms.size() != 48) return rel;
  EXPECT_EQ(canonical->global.size(), static_cast<size_t>(kGlobalSize));
  EXPECT_EQ(canonical->local.size(), static_cast<size_t>(kLocalSize));
  for (int r : poses) {
    auto posed = describer.Describe(Posed(mesh, group[r]), params);
    EXPECT_TRUE(posed.ok()) << posed.status();
    if (!posed.ok()) continue;
    const Descriptor want = Permuted(*canonical, perms[r]);
    double cube = 0, harmonic = 0;
    for (int c = 0; c < kCubeSize; ++c) {
      cube =
          std::max<double>(cube, std::fabs(posed->global[c] - want.global[c]));
    }
    for (int h = kCubeSize; h < kGlobalSize; ++h) {
      const double a = posed->global[h], b = want.global[h];
      harmonic = std::max(harmonic, std::fabs(a - b) / std::max(b, 1e-3));
    }
    EXPECT_LE(cube, kCubeTolerance) << label << " pose " << r;
    EXPECT_LE(harmonic, kHarmonicRelTolerance) << label << " pose " << r;
    if (r == 0) {
      EXPECT_EQ(posed->global, canonical->global) << label;
      EXPECT_EQ(posed->local, canonical->local) << label;
      continue;
    }
    rel.push_back(RelativeL1(posed->local, want.local));
    EXPECT_LE(rel.back(), kPoseMaxRelL1) << label << " pose " << r;
    // Not trivially so: without the permutation the records differ by far
    // more.
    if (asymmetric) {
      EXPECT_GT(RelativeL1(posed->local, canonical->local), 3 * kPoseMaxRelL1)
          << label << " pose " << r;
    }
  }
  return rel;
}

TEST(RecordPosePermutations, BijectionsOfTheWholeRecordIdentityFirst) {
  const DescriptorParams params = PosableParams();
  ASSERT_TRUE(ValidateParams(params).ok()) << ValidateParams(params);
  ASSERT_EQ(params.global_size(), kGlobalSize);
  ASSERT_EQ(params.local_size(), kLocalSize);
  const std::vector<RecordPermutation> perms = RecordPosePermutations(params);
  ASSERT_EQ(perms.size(), 48u);
  const size_t n = kGlobalSize + kLocalSize;
  for (size_t r = 0; r < perms.size(); ++r) {
    const RecordPermutation& p = perms[r];
    ASSERT_EQ(p.size(), n) << r;
    std::vector<int> seen(n, 0);
    for (size_t i = 0; i < n; ++i) {
      ASSERT_LT(p[i], n) << r;
      ++seen[p[i]];
    }
    for (size_t i = 0; i < n; ++i) ASSERT_EQ(seen[i], 1) << r << " " << i;
    for (size_t i = 0; i < n; ++i) {
      if (r == 0) {
        EXPECT_EQ(p[i], i);
      }
      // Each part stays in its place; the harmonic values do not move.
      if (i < kCubeSize) {
        EXPECT_LT(p[i], static_cast<uint32_t>(kCubeSize)) << r;
      } else if (i < kGlobalSize) {
        EXPECT_EQ(p[i], i) << r;
      } else {
        EXPECT_GE(p[i], static_cast<uint32_t>(kGlobalSize)) << r;
      }
    }
  }
}

TEST(RecordPosePermutations, CellsByCubeCellPermutationViewsAsBlocks) {
  const std::vector<RecordPermutation> perms =
      RecordPosePermutations(PosableParams());
  ASSERT_EQ(perms.size(), 48u);
  const std::vector<Mat3> group = CubeGroup(48);
  const std::vector<PosedViewMap>& maps = CubeGroupViewMaps();
  for (size_t r = 0; r < perms.size(); ++r) {
    const std::vector<int> cells = CubeCellPermutation(group[r], kCubeCells);
    ASSERT_EQ(cells.size(), static_cast<size_t>(kCubeSize));
    for (int c = 0; c < kCubeSize; ++c) EXPECT_EQ(perms[r][c], cells[c]) << r;
    for (int i = 0; i < kPosedViewCount; ++i) {
      const uint32_t from =
          (perms[r][kGlobalSize + i * kZernikeCount] - kGlobalSize) /
          kZernikeCount;
      // A standard view goes where MapViews says, its opposite opposite.
      if (i < kViewCount) {
        EXPECT_EQ(from, static_cast<uint32_t>(maps[r][i])) << r << " " << i;
      } else {
        EXPECT_EQ(from,
                  static_cast<uint32_t>((maps[r][i - kViewCount] + kViewCount) %
                                        kPosedViewCount))
            << r << " " << i;
      }
      for (int m = 0; m < kZernikeCount; ++m) {
        EXPECT_EQ(perms[r][kGlobalSize + i * kZernikeCount + m],
                  kGlobalSize + from * kZernikeCount + m)
            << r << " " << i << " " << m;
      }
    }
  }
}

// Posing by R1 R2 = posing by R2 then by R1: the permutations are an action
// of the group, which ties the cells, the views and their opposites together.
TEST(RecordPosePermutations, ComposeAsTheGroup) {
  const std::vector<RecordPermutation> perms =
      RecordPosePermutations(PosableParams());
  ASSERT_EQ(perms.size(), 48u);
  const std::vector<Mat3> group = CubeGroup(48);
  for (size_t i = 0; i < group.size(); ++i) {
    for (size_t j = 0; j < group.size(); ++j) {
      const int k = Find(group, group[i] * group[j]);
      ASSERT_GE(k, 0);
      // posed_ij[c] = posed_j[p_i[c]] = record[p_j[p_i[c]]].
      for (size_t c = 0; c < perms[k].size(); ++c) {
        ASSERT_EQ(perms[k][c], perms[j][perms[i][c]])
            << i << " * " << j << " value " << c;
      }
    }
  }
}

TEST(RecordPosePermutations, GroupSizesAndUnposableParams) {
  DescriptorParams p = PosableParams();
  const std::vector<RecordPermutation> all = RecordPosePermutations(p);
  p.pose_group = 24;
  const std::vector<RecordPermutation> rotations = RecordPosePermutations(p);
  ASSERT_EQ(rotations.size(), 24u);
  for (size_t r = 0; r < rotations.size(); ++r) EXPECT_EQ(rotations[r], all[r]);
  // Without harmonics the record is G then L directly.
  p.harmonic_shells = 0;
  const std::vector<RecordPermutation> plain = RecordPosePermutations(p);
  ASSERT_EQ(plain.size(), 24u);
  EXPECT_EQ(plain[1].size(), static_cast<size_t>(kCubeSize + kLocalSize));
  for (int c = 0; c < kCubeSize; ++c) EXPECT_EQ(plain[1][c], all[1][c]);
  EXPECT_EQ(plain[1][kCubeSize], all[1][kGlobalSize] - kHarmonicSize);

  p = PosableParams();
  p.pose_group = 1;
  EXPECT_TRUE(RecordPosePermutations(p).empty());
  p = PosableParams();
  p.views = 13;  // invalid with pose_group 48
  EXPECT_TRUE(RecordPosePermutations(p).empty());
  EXPECT_TRUE(RecordPosePermutations(DescriptorParams{}).empty());
}

TEST(Describe, PosableRecordIsSqrtCubeThenScaledHarmonics) {
  auto describer = MakeDescriber();
  const DescriptorParams params = PosableParams();
  Mesh mesh = testing::AsymmetricBlob(2);
  auto d = describer->Describe(mesh, params);
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->params, params);
  ASSERT_EQ(d->global.size(), static_cast<size_t>(params.global_size()));
  ASSERT_EQ(d->local.size(), static_cast<size_t>(params.local_size()));

  // The same normalisation (every vertex is referenced) and align none.
  const Ball ball = MinEnclosingBall(mesh.vertices);
  TranslateAndScale(ball.center, 1.0 / ball.radius, mesh);
  const std::vector<float> cube = CubeRadialHistogram(mesh, kCubeCells);
  const std::vector<float> harmonics =
      HarmonicShellEnergies(mesh, {16, 16, 4096});
  ASSERT_EQ(cube.size(), static_cast<size_t>(kCubeSize));
  ASSERT_EQ(harmonics.size(), static_cast<size_t>(kHarmonicSize));
  for (int c = 0; c < kCubeSize; ++c) {
    EXPECT_EQ(d->global[c], std::sqrt(std::max(cube[c], 0.0f))) << c;
  }
  // Appended after the square roots, which they do not take.
  for (int h = 0; h < kHarmonicSize; ++h) {
    EXPECT_EQ(d->global[kCubeSize + h], 4 * harmonics[h]) << h;
  }
  // L: 26 views, the first 13 the standard ones, as a 13-view record has them.
  DescriptorParams thirteen = params;
  thirteen.views = 13;
  thirteen.pose_group = 1;
  auto d13 = describer->Describe(testing::AsymmetricBlob(2), thirteen);
  ASSERT_TRUE(d13.ok()) << d13.status();
  ASSERT_EQ(d13->local.size(), static_cast<size_t>(kViewCount * kZernikeCount));
  EXPECT_TRUE(
      std::equal(d13->local.begin(), d13->local.end(), d->local.begin()));
  EXPECT_EQ(d13->global, d->global);
}

TEST(Describe, PosedMeshIsThePermutedRecordOnAnAsymmetricShape) {
  auto describer = MakeDescriber();
  std::vector<int> poses;
  for (int r = 0; r < 48; ++r) poses.push_back(r);
  const std::vector<double> rel = ComparePosedRecords(
      *describer, testing::AsymmetricBlob(3), poses, true, "blob");
  ASSERT_EQ(rel.size(), 47u);
  const double median = Median(rel);
  std::printf("blob: rel L1 median %.3g max %.3g\n", median,
              *std::max_element(rel.begin(), rel.end()));
  EXPECT_LE(median, kMedianRelL1);
}

TEST(Describe, PosedMeshIsThePermutedRecordOnDevMeshes) {
  RADISH_REQUIRE_SHARED_DATA(dev);
  const std::vector<std::string> models = testing::ShapesDevModels(dev);
  ASSERT_GE(models.size(), 300u);
  auto describer = MakeDescriber();
  // A rotation and a mirror of each kind: face, edge and body-diagonal
  // turns.
  const std::vector<int> poses = {0, 1, 5, 9, 13, 17, 23, 24, 30, 38, 47};
  std::vector<double> all;
  for (size_t i : {7u, 111u, 222u}) {
    auto mesh = ReadMeshFile(dev + "/meshes/" + models[i] + ".obj");
    ASSERT_TRUE(mesh.ok()) << mesh.status();
    const std::vector<double> rel =
        ComparePosedRecords(*describer, *mesh, poses, false, models[i]);
    all.insert(all.end(), rel.begin(), rel.end());
  }
  ASSERT_EQ(all.size(), 30u);
  std::printf("dev: rel L1 median %.3g max %.3g\n", Median(all),
              *std::max_element(all.begin(), all.end()));
  EXPECT_LE(Median(all), kMedianRelL1);
}

TEST(ValidateParams, PosableParamsAndTheirLimits) {
  EXPECT_TRUE(ValidateParams(PosableParams()).ok());
  DescriptorParams p = PosableParams();
  p.pose_group = 24;
  EXPECT_TRUE(ValidateParams(p).ok());
  // Each new field alone, with spec's record otherwise.
  p = {};
  p.views = 26;
  EXPECT_TRUE(ValidateParams(p).ok());
  p = {};
  p.cube_cells = kMaxCubeCells;
  EXPECT_TRUE(ValidateParams(p).ok());
  p = {};
  p.harmonic_shells = 64;
  p.harmonic_bands = 32;
  EXPECT_TRUE(ValidateParams(p).ok());
  // Bands and scale matter only with shells.
  p = {};
  p.harmonic_scale = 0;
  p.harmonic_bands = 0;
  EXPECT_TRUE(ValidateParams(p).ok());

  const struct {
    const char* what;
    void (*change)(DescriptorParams&);
    const char* message;
  } cases[] = {
      {"poses with 13 views", [](DescriptorParams& q) { q.views = 13; },
       "views 26"},
      {"poses without a cube map",
       [](DescriptorParams& q) { q.cube_cells = 0; }, "cube_cells > 0"},
      {"poses with two frames",
       [](DescriptorParams& q) {
         q.frames = {Alignment::kNone, Alignment::kCpca};
       },
       "one frame"},
      {"views 14", [](DescriptorParams& q) { q.views = 14; }, "views is 14"},
      {"views 0", [](DescriptorParams& q) { q.views = 0; }, "views is 0"},
      {"negative cube_cells", [](DescriptorParams& q) { q.cube_cells = -1; },
       "cube_cells is -1"},
      {"too many cube_cells",
       [](DescriptorParams& q) { q.cube_cells = kMaxCubeCells + 1; },
       "cube_cells is 17"},
      {"harmonic_scale 0", [](DescriptorParams& q) { q.harmonic_scale = 0; },
       "harmonic_scale 0"},
      {"negative harmonic_scale",
       [](DescriptorParams& q) { q.harmonic_scale = -1; }, "harmonic_scale"},
      {"NaN harmonic_scale",
       [](DescriptorParams& q) { q.harmonic_scale = std::nan(""); },
       "harmonic_scale"},
      {"harmonic_bands 0", [](DescriptorParams& q) { q.harmonic_bands = 0; },
       "harmonic_bands is 0"},
      {"harmonic_bands 33", [](DescriptorParams& q) { q.harmonic_bands = 33; },
       "harmonic_bands is 33"},
      {"harmonic_shells 65",
       [](DescriptorParams& q) { q.harmonic_shells = 65; },
       "harmonic_shells is 65"},
      {"negative harmonic_shells",
       [](DescriptorParams& q) { q.harmonic_shells = -1; },
       "harmonic_shells is -1"},
      {"pose_group 2", [](DescriptorParams& q) { q.pose_group = 2; },
       "pose_group is 2"},
      {"pose_group 0", [](DescriptorParams& q) { q.pose_group = 0; },
       "pose_group is 0"},
  };
  for (const auto& c : cases) {
    DescriptorParams q = PosableParams();
    c.change(q);
    const absl::Status s = ValidateParams(q);
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << c.what;
    EXPECT_THAT(s.message(), HasSubstr(c.message)) << c.what;
  }
}

TEST(ParamsKey, NewFieldsRoundTrip) {
  const DescriptorParams p = PosableParams();
  EXPECT_EQ(ParamsKey(p),
            "bin=30,grid=2,offset=0.25,width=256,align=none,values=sqrt,"
            "cube=3,harmonics=16x16x4,poses=48,views=26");
  absl::StatusOr<DescriptorParams> back = ParseParamsKey(ParamsKey(p));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_TRUE(*back == p);
  EXPECT_EQ(back->views, 26);
  EXPECT_EQ(back->cube_cells, 3);
  EXPECT_EQ(back->harmonic_shells, 16);
  EXPECT_EQ(back->harmonic_bands, 16);
  EXPECT_EQ(back->harmonic_scale, 4);
  EXPECT_EQ(back->pose_group, 48);
  EXPECT_TRUE(back->sqrt_values);
  EXPECT_EQ(ParamsKey(*back), ParamsKey(p));

  // Each field alone, and a fractional scale.
  DescriptorParams q;
  q.cube_cells = 5;
  EXPECT_EQ(ParamsKey(q),
            "bin=30,grid=3,offset=0,width=256,align=none,cube=5,views=13");
  q = {};
  q.harmonic_shells = 8;
  q.harmonic_bands = 4;
  q.harmonic_scale = 0.5;
  EXPECT_EQ(ParamsKey(q),
            "bin=30,grid=3,offset=0,width=256,align=none,harmonics=8x4x0.5,"
            "views=13");
  back = ParseParamsKey(ParamsKey(q));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_TRUE(*back == q);
  EXPECT_EQ(back->harmonic_scale, 0.5);
  // The fields may come in any order.
  back = ParseParamsKey(
      "views=26,poses=24,harmonics=2x3x1.5,cube=2,align=none,width=128,"
      "offset=0.25,grid=2,bin=30");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->pose_group, 24);
  EXPECT_EQ(back->cube_cells, 2);
  EXPECT_EQ(back->harmonic_shells, 2);
  EXPECT_EQ(back->harmonic_bands, 3);
  EXPECT_EQ(back->harmonic_scale, 1.5);
  EXPECT_EQ(back->image_size, 128);
  EXPECT_FALSE(back->sqrt_values);
}

TEST(ParamsKey, OldKeysAreUnchanged) {
  EXPECT_EQ(ParamsKey(DescriptorParams{}),
            "bin=30,grid=3,offset=0,width=256,align=none,views=13");
  DescriptorParams p;
  p.sqrt_values = true;
  EXPECT_EQ(ParamsKey(p),
            "bin=30,grid=3,offset=0,width=256,align=none,values=sqrt,views=13");
  // Bands and scale without shells are not part of the identity.
  p = {};
  p.harmonic_bands = 8;
  p.harmonic_scale = 3;
  EXPECT_EQ(ParamsKey(p), ParamsKey(DescriptorParams{}));
  EXPECT_TRUE(p == DescriptorParams{});
  absl::StatusOr<DescriptorParams> back =
      ParseParamsKey("bin=30,grid=3,offset=0,width=256,align=none,views=13");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->cube_cells, 0);
  EXPECT_EQ(back->harmonic_shells, 0);
  EXPECT_EQ(back->pose_group, 1);
  EXPECT_EQ(back->views, 13);
  EXPECT_TRUE(*back == DescriptorParams{});
  EXPECT_EQ(DescriptorParams{}.global_size(), 72);
  EXPECT_EQ(DescriptorParams{}.local_size(), 468);
}

TEST(ParseParamsKey, RefusesRepeatedAndMalformedNewFields) {
  const std::string head = "bin=30,grid=2,offset=0.25,width=256,align=none,";
  for (const char* tail :
       {"cube=3,cube=3,views=26", "cube=3,cube=4,views=26",
        "harmonics=16x16x4,harmonics=16x16x4,views=26",
        "poses=48,poses=48,views=26", "values=sqrt,values=sqrt,views=26",
        "cube=,views=26", "cube=three,views=26", "poses=,views=26",
        "harmonics=16x16,views=26", "harmonics=16x16x4x1,views=26",
        "harmonics=16xx4,views=26", "harmonics=,views=26",
        "cube=3,views=26,views=26", "cube=3,views=26,grid=2"}) {
    const std::string key = head + tail;
    EXPECT_EQ(ParseParamsKey(key).status().code(),
              absl::StatusCode::kInvalidArgument)
        << key;
  }
  EXPECT_THAT(
      ParseParamsKey(head + "cube=3,cube=3,views=26").status().message(),
      HasSubstr("twice"));
  // A required field twice with another missing is refused too.
  EXPECT_FALSE(
      ParseParamsKey("bin=30,bin=30,offset=0,width=256,align=none,views=13")
          .ok());
}

}  // namespace
}  // namespace radish
