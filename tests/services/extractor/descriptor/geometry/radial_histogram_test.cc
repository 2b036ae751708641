#include "services/extractor/descriptor/geometry/radial_histogram.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "tests/testing/mesh_factory.h"

namespace radish {
namespace {

// A small triangle whose centroid is exactly c: dyadic offsets that sum to
// zero, so that (a + b + c) / 3 is computed without rounding when c has few
// bits.
Mesh TriangleAround(const Vec3& c, double e = 0x1p-10) {
  Mesh m;
  m.vertices = {c + Vec3{e, 0, 0}, c + Vec3{0, e, e}, c + Vec3{-e, -e, -e}};
  m.triangles = {{0, 1, 2}};
  return m;
}

// The single nonzero bin of a one-triangle mesh, as (row, column).
std::pair<int, int> OnlyBin(const Mesh& mesh, double bin) {
  const std::vector<float> g = GlobalRadialHistogram(mesh, bin);
  const int cols = static_cast<int>(2 * 180 / bin);
  int found = -1;
  for (int i = 0; i < static_cast<int>(g.size()); ++i) {
    if (g[i] != 0) {
      EXPECT_EQ(found, -1) << "two nonzero bins";
      found = i;
    }
  }
  if (found < 0) return {-1, -1};
  return {found / cols, found % cols};
}

// The bins the spec's formulas give, in double, for directions nowhere near
// an edge.
std::pair<int, int> ReferenceBin(const Vec3& c, double bin) {
  const double phi = std::acos(c.y / Norm(c)) * 180 / std::numbers::pi;
  double theta = std::atan2(c.z, c.x) * 180 / std::numbers::pi;
  if (theta < 0) theta += 360;
  return {
      std::min(static_cast<int>(phi / bin), static_cast<int>(180 / bin) - 1),
      static_cast<int>(theta / bin)};
}

using Bin = std::pair<int, int>;

TEST(GlobalRadialHistogram, BinSizeGivesTheValueCount) {
  const Mesh sphere = testing::Icosphere(2);
  EXPECT_EQ(GlobalRadialHistogram(sphere, 30).size(), 72u);
  EXPECT_EQ(GlobalRadialHistogram(sphere, 15).size(), 288u);
  EXPECT_EQ(GlobalRadialHistogram(sphere, 45).size(), 32u);
  EXPECT_EQ(GlobalRadialHistogram(sphere, 180).size(), 2u);
  EXPECT_EQ(GlobalRadialHistogram(Mesh{}, 30).size(), 72u);
}

TEST(GlobalRadialHistogram, BinSizeMustDivide180) {
  EXPECT_TRUE(IsValidBinDegrees(30));
  EXPECT_TRUE(IsValidBinDegrees(36));
  EXPECT_TRUE(IsValidBinDegrees(7.5));
  for (double bad : {0.0, -30.0, 7.0, 200.0, 360.0, std::nan("")}) {
    EXPECT_FALSE(IsValidBinDegrees(bad)) << bad;
    EXPECT_TRUE(GlobalRadialHistogram(testing::Icosphere(1), bad).empty());
  }
}

// Centroids of flat triangles lie inside the sphere: at least at the
// distance of the triangle's plane, sqrt(R^2 - rho^2) for circumradius rho
// (the vertices are on the sphere). So every bin is within
// [sqrt(R^2 - rho_max^2), R], plus float rounding of the result.
void ExpectSphereBins(double radius) {
  const Mesh sphere = testing::Icosphere(6, radius);
  double rho_max = 0;
  for (const Triangle& t : sphere.triangles) {
    const Vec3 &a = sphere.vertices[t[0]], &b = sphere.vertices[t[1]],
               &c = sphere.vertices[t[2]];
    const double area = TriangleArea(sphere, t);
    rho_max =
        std::max(rho_max, Norm(b - a) * Norm(c - b) * Norm(a - c) / (4 * area));
  }
  const double lower = std::sqrt(radius * radius - rho_max * rho_max);
  ASSERT_LT(radius - lower, 1e-4 * radius);  // The bound is not vacuous.
  const std::vector<float> g = GlobalRadialHistogram(sphere, 30);
  ASSERT_EQ(g.size(), 72u);
  for (size_t i = 0; i < g.size(); ++i) {
    EXPECT_GE(g[i], lower * (1 - 1e-7)) << "bin " << i;
    EXPECT_LE(g[i], radius * (1 + 1e-7)) << "bin " << i;
  }
}

TEST(GlobalRadialHistogram, UnitSphereIsOneInEveryBin) { ExpectSphereBins(1); }

TEST(GlobalRadialHistogram, HalfSphereRadiusIsHalfInEveryBin) {
  ExpectSphereBins(0.5);
}

TEST(GlobalRadialHistogram, SingleTriangleValueIsItsCentroidDistance) {
  const Vec3 c = {0.25, 0.5, -0.375};
  const std::vector<float> g = GlobalRadialHistogram(TriangleAround(c), 30);
  const auto [i, j] = ReferenceBin(c, 30);
  for (int k = 0; k < 72; ++k) {
    EXPECT_EQ(g[k], k == i * 12 + j ? static_cast<float>(Norm(c)) : 0.0f) << k;
  }
}

TEST(GlobalRadialHistogram, AxesAndDiagonalsLandInTheBinStartingThere) {
  struct Case {
    Vec3 c;
    double bin;
    Bin expected;
  };
  const Case cases[] = {
      {{0, 1, 0}, 30, {0, 0}},        // phi = 0, theta = 0 on the y axis.
      {{0, -1, 0}, 30, {5, 0}},       // phi = 180: the last row.
      {{0, -1, 0}, 45, {3, 0}},       // phi = 180: the last row.
      {{1, 0, 0}, 30, {3, 0}},        // phi = 90 starts row 3.
      {{0, 0, 1}, 30, {3, 3}},        // theta = 90.
      {{-1, 0, 0}, 30, {3, 6}},       // theta = 180.
      {{0, 0, -1}, 30, {3, 9}},       // theta = 270.
      {{1, 1, 0}, 45, {1, 0}},        // phi = 45.
      {{1, -1, 0}, 45, {3, 0}},       // phi = 135.
      {{3, 5, 4}, 45, {1, 1}},        // phi = 45: |(3, 4)| = 5 exactly.
      {{1, 0, 1}, 45, {2, 1}},        // theta = 45.
      {{-1, 0, 1}, 45, {2, 3}},       // theta = 135.
      {{-1, 0, -1}, 45, {2, 5}},      // theta = 225.
      {{1, 0, -1}, 45, {2, 7}},       // theta = 315.
      {{-1, 0, -1}, 15, {6, 15}},     // theta = 225 with 15° bins.
      {{0.5, 0.5, 0.5}, 15, {3, 3}},  // theta = 45; phi = 54.7.
  };
  for (const Case& k : cases) {
    EXPECT_EQ(OnlyBin(TriangleAround(k.c), k.bin), k.expected)
        << "centroid (" << k.c.x << ", " << k.c.y << ", " << k.c.z << ") bin "
        << k.bin;
  }
}

TEST(GlobalRadialHistogram, JustShortOfAnEdgeStaysBelowIt) {
  const double tiny = 0x1p-60;  // atan2 of it rounds the sum onto the edge.
  struct Case {
    Vec3 c;
    double bin;
    Bin expected;
  };
  const Case cases[] = {
      {{1, 0, -tiny}, 30, {3, 11}},  // theta just below 360: last column.
      {{1, 0, tiny}, 30, {3, 0}},    // theta just above 0.
      {{tiny, 0, 1}, 30, {3, 2}},    // theta just below 90.
      {{-tiny, 0, 1}, 30, {3, 3}},   // theta just above 90.
      {{-1, 0, tiny}, 30, {3, 5}},   // theta just below 180.
      {{-1, 0, -tiny}, 30, {3, 6}},  // theta just above 180.
      {{-tiny, 0, -1}, 30, {3, 8}},  // theta just below 270.
      {{1, tiny, 0}, 30, {2, 0}},    // phi just below 90.
      {{1, -tiny, 0}, 30, {3, 0}},   // phi just above 90.
      {{tiny, -1, 0}, 30, {5, 0}},   // phi just below 180.
      {{1, 0, -(1 - 0x1p-52)}, 45, {2, 7}},  // theta just above 315.
      {{1 - 0x1p-52, 0, -1}, 45, {2, 6}},    // theta just below 315.
  };
  for (const Case& k : cases) {
    EXPECT_EQ(OnlyBin(TriangleAround(k.c, 0x1p-20), k.bin), k.expected)
        << "centroid (" << k.c.x << ", " << k.c.y << ", " << k.c.z << ") bin "
        << k.bin;
  }
}

TEST(GlobalRadialHistogram, CentroidAtTheOriginGoesToBinZero) {
  // Its value is its distance, 0, so the bin stays 0 but gets the area.
  Mesh m = TriangleAround({0, 0, 0});
  const std::vector<float> alone = GlobalRadialHistogram(m, 30);
  EXPECT_TRUE(
      std::all_of(alone.begin(), alone.end(), [](float v) { return v == 0; }));
  // With a triangle of distance 1 in bin (0, 0), the origin's area halves
  // the mean; elsewhere it would not.
  const Mesh up = TriangleAround({0, 1, 0});
  m.vertices.insert(m.vertices.end(), up.vertices.begin(), up.vertices.end());
  m.triangles.push_back({3, 4, 5});
  EXPECT_FLOAT_EQ(GlobalRadialHistogram(m, 30)[0], 0.5f);
  // Below 1e-12 from the origin, whatever its direction.
  EXPECT_EQ(OnlyBin(TriangleAround({0, -0x1p-41, 0}, 0x1p-50), 30),
            (Bin{0, 0}));
  EXPECT_EQ(OnlyBin(TriangleAround({0, -0x1p-39, 0}, 0x1p-50), 30),
            (Bin{5, 0}));
}

TEST(GlobalRadialHistogram, MatchesTheSpecFormulasAwayFromEdges) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> g(0, 1);
  for (double bin : {15.0, 30.0, 45.0, 36.0}) {
    for (int k = 0; k < 2000; ++k) {
      const Vec3 c = {g(rng), g(rng), g(rng)};
      EXPECT_EQ(OnlyBin(TriangleAround(c, 1e-6), bin), ReferenceBin(c, bin))
          << c.x << " " << c.y << " " << c.z << " bin " << bin;
    }
  }
}

TEST(GlobalRadialHistogram, BinsWithNoAreaAreZero) {
  // The upper half of a sphere: rows with phi > 90 get nothing.
  const Mesh sphere = testing::Icosphere(3);
  Mesh upper;
  upper.vertices = sphere.vertices;
  for (const Triangle& t : sphere.triangles) {
    const double y = sphere.vertices[t[0]].y + sphere.vertices[t[1]].y +
                     sphere.vertices[t[2]].y;
    if (y > 0.3) upper.triangles.push_back(t);
  }
  const std::vector<float> g = GlobalRadialHistogram(upper, 30);
  for (int i = 0; i < 72; ++i) {
    if (i >= 3 * 12) {
      EXPECT_EQ(g[i], 0) << i;
    } else if (i < 12) {
      EXPECT_GT(g[i], 0.99) << i;
    }
  }
  // Zero-area triangles weigh nothing, even far away.
  Mesh degenerate = TriangleAround({0, 1, 0});
  degenerate.vertices.push_back({0, -5, 0});
  degenerate.triangles.push_back({3, 3, 3});
  degenerate.triangles.push_back({0, 0, 3});
  EXPECT_EQ(OnlyBin(degenerate, 30), (Bin{0, 0}));
}

TEST(GlobalRadialHistogram, AreaWeightsTheMean) {
  // Two triangles in one bin: distances 1 and 2, areas 1 : 4.
  Mesh m = TriangleAround({0, 1, 0}, 0x1p-10);
  const Mesh far = TriangleAround({0, 2, 0}, 0x1p-9);
  m.vertices.insert(m.vertices.end(), far.vertices.begin(), far.vertices.end());
  m.triangles.push_back({3, 4, 5});
  EXPECT_FLOAT_EQ(GlobalRadialHistogram(m, 30)[0], (1 + 4 * 2) / 5.0f);
}

}  // namespace
}  // namespace radish
