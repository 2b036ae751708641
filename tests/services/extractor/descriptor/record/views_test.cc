#include "services/extractor/descriptor/record/views.h"

#include <cmath>
#include <set>
#include <string>

#include "gtest/gtest.h"

namespace radish {
namespace {

constexpr double kEps = 1e-12;

void ExpectNear(const Vec3& a, const Vec3& b) {
  EXPECT_NEAR(a.x, b.x, kEps);
  EXPECT_NEAR(a.y, b.y, kEps);
  EXPECT_NEAR(a.z, b.z, kEps);
}

TEST(StandardViews, DirectionsInSpecOrder) {
  const Vec3 spec[kViewCount] = {
      {1, 1, 1}, {-1, 1, 1}, {-1, -1, 1}, {1, -1, 1}, {1, 0, 0},
      {0, 1, 0}, {0, 0, 1},  {1, 0, -1},  {0, 1, -1}, {1, 1, 0},
      {0, 1, 1}, {1, 0, 1},  {1, -1, 0}};
  for (int i = 0; i < kViewCount; ++i) {
    EXPECT_EQ(StandardViews()[i].direction, spec[i]) << "view " << i;
  }
}

TEST(StandardViews, BasesAreRightHandedOrthonormalLookingAtTheOrigin) {
  for (int i = 0; i < kViewCount; ++i) {
    SCOPED_TRACE(ViewName(i));
    const ViewCamera& v = StandardViews()[i];
    EXPECT_NEAR(Norm(v.right), 1, kEps);
    EXPECT_NEAR(Norm(v.up), 1, kEps);
    EXPECT_NEAR(Norm(v.toward_camera), 1, kEps);
    EXPECT_NEAR(Dot(v.right, v.up), 0, kEps);
    EXPECT_NEAR(Dot(v.right, v.toward_camera), 0, kEps);
    EXPECT_NEAR(Dot(v.up, v.toward_camera), 0, kEps);
    ExpectNear(v.toward_camera, Normalized(v.direction));
    // Screen x, screen y and the direction to the camera form a right-handed
    // frame, as in a standard lookAt.
    ExpectNear(Cross(v.right, v.up), v.toward_camera);
  }
}

TEST(StandardViews, UpIsPlusYExceptLookingDownY) {
  for (int i = 0; i < kViewCount; ++i) {
    const ViewCamera& v = StandardViews()[i];
    if (i == 5) continue;
    // The up hint +y, made orthogonal to the view direction.
    const Vec3 y{0, 1, 0};
    ExpectNear(v.up, Normalized(y - Dot(y, v.toward_camera) * v.toward_camera));
  }
  const ViewCamera& down_y = StandardViews()[5];
  ExpectNear(down_y.up, {0, 0, -1});
  ExpectNear(down_y.right, {1, 0, 0});
}

TEST(StandardViews, AxisViewsLookAsExpected) {
  // Along +z: +x is right, +y is up.
  ExpectNear(StandardViews()[6].right, {1, 0, 0});
  ExpectNear(StandardViews()[6].up, {0, 1, 0});
  // Along +x: -z is right.
  ExpectNear(StandardViews()[4].right, {0, 0, -1});
  ExpectNear(StandardViews()[4].up, {0, 1, 0});
}

TEST(ViewName, NamesDirections) {
  EXPECT_EQ(ViewName(0), "00_p1_p1_p1");
  EXPECT_EQ(ViewName(2), "02_m1_m1_p1");
  EXPECT_EQ(ViewName(5), "05_0_p1_0");
  EXPECT_EQ(ViewName(7), "07_p1_0_m1");
  EXPECT_EQ(ViewName(12), "12_p1_m1_0");
  std::set<std::string> names;
  for (int i = 0; i < kViewCount; ++i) names.insert(ViewName(i));
  EXPECT_EQ(names.size(), static_cast<size_t>(kViewCount));
}

}  // namespace
}  // namespace radish
