// The cube group and how it permutes the 13 view axes (poses.h).
#include "services/extractor/descriptor/record/poses.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "services/extractor/descriptor/geometry/local_centres.h"
#include "tests/testing/mesh_factory.h"
#include "tests/testing/pose_compare.h"

namespace radish {
namespace {

using testing::Equal;
using testing::Find;
using ::testing::HasSubstr;

double Det(const Mat3& a) { return Dot(a.Row(0), Cross(a.Row(1), a.Row(2))); }

Mat3 Transpose(const Mat3& a) {
  Mat3 t;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) t.m[r][c] = a.m[c][r];
  return t;
}

TEST(CubeGroup, SizesAndPrefixes) {
  EXPECT_EQ(CubeGroup(1).size(), 1u);
  EXPECT_EQ(CubeGroup(24).size(), 24u);
  EXPECT_EQ(CubeGroup(48).size(), 48u);
  for (int bad : {-1, 0, 2, 23, 25, 47, 49, 96}) {
    EXPECT_TRUE(CubeGroup(bad).empty()) << bad;
    EXPECT_FALSE(IsValidPoseGroupSize(bad)) << bad;
  }
  const std::vector<Mat3> all = CubeGroup(48);
  const std::vector<Mat3> rotations = CubeGroup(24);
  for (size_t i = 0; i < rotations.size(); ++i) {
    EXPECT_TRUE(Equal(all[i], rotations[i])) << i;
  }
  EXPECT_TRUE(Equal(CubeGroup(1)[0], Mat3::Identity()));
}

TEST(CubeGroup, DistinctSignedPermutationsRotationsFirst) {
  const std::vector<Mat3> all = CubeGroup(48);
  for (size_t i = 0; i < all.size(); ++i) {
    // One entry of +-1 per row and per column, zeros elsewhere.
    for (int r = 0; r < 3; ++r) {
      int row_nonzero = 0, col_nonzero = 0;
      for (int c = 0; c < 3; ++c) {
        const double v = all[i].m[r][c];
        EXPECT_TRUE(v == 0 || v == 1 || v == -1) << i;
        row_nonzero += v != 0;
        col_nonzero += all[i].m[c][r] != 0;
      }
      EXPECT_EQ(row_nonzero, 1) << i;
      EXPECT_EQ(col_nonzero, 1) << i;
    }
    EXPECT_EQ(Det(all[i]), i < 24 ? 1.0 : -1.0) << i;
    EXPECT_EQ(Find(all, all[i]), static_cast<int>(i)) << "duplicate " << i;
  }
}

TEST(CubeGroup, ClosedUnderCompositionAndInverse) {
  for (int size : {24, 48}) {
    const std::vector<Mat3> group = CubeGroup(size);
    for (const Mat3& a : group) {
      EXPECT_GE(Find(group, Transpose(a)), 0);  // the inverse
      for (const Mat3& b : group) EXPECT_GE(Find(group, a * b), 0) << size;
    }
  }
  // The mirror images are the rotations times -I, in the same order.
  const std::vector<Mat3> all = CubeGroup(48);
  Mat3 minus;
  for (int i = 0; i < 3; ++i) minus.m[i][i] = -1;
  std::set<int> mirrors;
  for (int i = 0; i < 24; ++i) mirrors.insert(Find(all, minus * all[i]));
  EXPECT_EQ(*mirrors.begin(), 24);
  EXPECT_EQ(mirrors.size(), 24u);
}

TEST(StandardAndOppositeViews, OppositesLookTheOtherWay) {
  const auto& views = StandardAndOppositeViews();
  for (int i = 0; i < kViewCount; ++i) {
    const ViewCamera& c = views[i];
    const ViewCamera& o = views[kViewCount + i];
    EXPECT_EQ(c.direction, StandardViews()[i].direction);
    EXPECT_EQ(c.right, StandardViews()[i].right);
    EXPECT_EQ(o.direction, -1.0 * c.direction);
    EXPECT_EQ(o.toward_camera, -1.0 * c.toward_camera);
    // A valid camera: orthonormal and right-handed.
    EXPECT_NEAR(Norm(o.right), 1, 1e-12);
    EXPECT_NEAR(Norm(o.up), 1, 1e-12);
    EXPECT_NEAR(Dot(o.right, o.up), 0, 1e-12);
    EXPECT_NEAR(Norm(Cross(o.right, o.up) - o.toward_camera), 0, 1e-12) << i;
  }
}

TEST(MapViews, EveryPoseMapsTheViewAxesBijectively) {
  const std::vector<Mat3> group = CubeGroup(48);
  const std::vector<PosedViewMap>& maps = CubeGroupViewMaps();
  ASSERT_EQ(maps.size(), group.size());
  for (size_t r = 0; r < group.size(); ++r) {
    absl::StatusOr<PosedViewMap> map = MapViews(group[r]);
    ASSERT_TRUE(map.ok()) << map.status();
    EXPECT_EQ(*map, maps[r]);
    std::set<int> axes;
    for (int i = 0; i < kViewCount; ++i) {
      const int j = (*map)[i];
      ASSERT_GE(j, 0);
      ASSERT_LT(j, kPosedViewCount);
      axes.insert(j % kViewCount);
      // The camera looking at R * M along d_i looks at M along R^T d_i:
      // (R^T d) . p = d . (R p).
      const Vec3 d = StandardViews()[i].direction;
      const Vec3 seen = StandardAndOppositeViews()[j].direction;
      for (const Vec3& p : {Vec3{1, 0, 0}, Vec3{0.3, -2, 5}, Vec3{-1, 4, 2}}) {
        EXPECT_DOUBLE_EQ(Dot(seen, p), Dot(d, group[r] * p)) << r << " " << i;
      }
    }
    EXPECT_EQ(axes.size(), static_cast<size_t>(kViewCount)) << r;
  }
  for (int i = 0; i < kViewCount; ++i) EXPECT_EQ(maps[0][i], i);
}

TEST(MapViews, MinusIdentityMapsEachViewToItsOpposite) {
  const std::vector<Mat3> group = CubeGroup(48);
  Mat3 minus;
  for (int i = 0; i < 3; ++i) minus.m[i][i] = -1;
  const PosedViewMap& map = CubeGroupViewMaps()[Find(group, minus)];
  for (int i = 0; i < kViewCount; ++i) EXPECT_EQ(map[i], kViewCount + i);
}

TEST(MapViews, RejectsAGeneralRotation) {
  absl::StatusOr<PosedViewMap> map = MapViews(testing::RandomRotation(7));
  ASSERT_FALSE(map.ok());
  EXPECT_EQ(map.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(map.status().message(), HasSubstr("not a signed permutation"));
}

// kPermutedViews reuses the unposed mesh's gray values: the local-centre grid
// must be symmetric under every signed permutation.
TEST(LocalGray, InvariantUnderTheCubeGroup) {
  const Mesh blob = testing::AsymmetricBlob(2);
  for (int grid : {1, 2, 3, 4, 5}) {
    for (double offset : {0.0, 0.25}) {
      const std::vector<float> gray = VertexGray(blob, grid, offset);
      for (const Mat3& r : CubeGroup(48)) {
        Mesh posed = blob;
        Rotate(r, posed);
        const std::vector<float> posed_gray = VertexGray(posed, grid, offset);
        ASSERT_EQ(posed_gray.size(), gray.size());
        for (size_t v = 0; v < gray.size(); ++v) {
          ASSERT_NEAR(posed_gray[v], gray[v], 1e-6) << grid << " " << v;
        }
      }
    }
  }
  // Not trivially: a rotation off the group changes them.
  Mesh turned = blob;
  Rotate(testing::RandomRotation(3), turned);
  const std::vector<float> a = VertexGray(blob, 2, 0.25);
  const std::vector<float> b = VertexGray(turned, 2, 0.25);
  double diff = 0;
  for (size_t v = 0; v < a.size(); ++v)
    diff = std::max<double>(diff, std::abs(a[v] - b[v]));
  EXPECT_GT(diff, 0.05);
}

}  // namespace
}  // namespace radish
