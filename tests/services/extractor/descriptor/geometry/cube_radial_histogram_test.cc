// The cube-map global histogram (geometry/cube_radial_histogram.h): its cell
// layout, its values, and how the cube group permutes its cells.
#include "services/extractor/descriptor/geometry/cube_radial_histogram.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "gtest/gtest.h"
#include "services/extractor/descriptor/record/poses.h"
#include "tests/testing/mesh_factory.h"

namespace radish {
namespace {

// A small triangle about c (dyadic offsets summing to zero, so its centroid
// is c up to the rounding of 1/3), of area 1.5 sqrt(2) e^2.
Mesh TriangleAround(const Vec3& c, double e = 0x1p-8) {
  Mesh m;
  m.vertices = {c + Vec3{e, 0, 0}, c + Vec3{0, e, e}, c + Vec3{-e, -e, -e}};
  m.triangles = {{0, 1, 2}};
  return m;
}

void Append(const Mesh& part, Mesh& to) {
  const uint32_t base = static_cast<uint32_t>(to.vertices.size());
  to.vertices.insert(to.vertices.end(), part.vertices.begin(),
                     part.vertices.end());
  for (const Triangle& t : part.triangles) {
    to.triangles.push_back({base + t[0], base + t[1], base + t[2]});
  }
}

Mesh Posed(const Mesh& mesh, const Mat3& r) {
  Mesh out = mesh;
  for (Vec3& v : out.vertices) v = r * v;
  return out;
}

// Small random triangles whose centroids are away from every face boundary:
// the two largest |coordinates| differ by more than margin times the largest.
Mesh JitterTriangles(uint64_t seed, int count, double margin = 1e-3) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_real_distribution<double> dist(0.2, 1.0);
  Mesh m;
  while (static_cast<int>(m.triangles.size()) < count) {
    const Vec3 c = dist(rng) * Normalized(Vec3{n(rng), n(rng), n(rng)});
    const double s = 0.02;
    const Vec3 p[3] = {c + s * Vec3{u(rng), u(rng), u(rng)},
                       c + s * Vec3{u(rng), u(rng), u(rng)},
                       c + s * Vec3{u(rng), u(rng), u(rng)}};
    const Vec3 centroid = (1.0 / 3) * (p[0] + p[1] + p[2]);
    double a[3] = {std::fabs(centroid.x), std::fabs(centroid.y),
                   std::fabs(centroid.z)};
    std::sort(a, a + 3);
    if (a[2] - a[1] < margin * a[2]) continue;
    const uint32_t base = static_cast<uint32_t>(m.vertices.size());
    m.vertices.insert(m.vertices.end(), p, p + 3);
    m.triangles.push_back({base, base + 1, base + 2});
  }
  return m;
}

TEST(CubeCellOf, FaceCentres) {
  // cells 3: the centre cell (1, 1) of each face f is (3 f + 1) * 3 + 1.
  EXPECT_EQ(CubeCellOf({1, 0, 0}, 3), 4);
  EXPECT_EQ(CubeCellOf({-1, 0, 0}, 3), 13);
  EXPECT_EQ(CubeCellOf({0, 1, 0}, 3), 22);
  EXPECT_EQ(CubeCellOf({0, -1, 0}, 3), 31);
  EXPECT_EQ(CubeCellOf({0, 0, 1}, 3), 40);
  EXPECT_EQ(CubeCellOf({0, 0, -1}, 3), 49);
  // cells 1: the face index.
  EXPECT_EQ(CubeCellOf({0.2, -3, 0.1}, 1), 3);
  EXPECT_EQ(CubeCellOf({0.2, 0.1, 7}, 1), 4);
  // cells 2: the face centre is on the cell corner t = 0, which goes up.
  EXPECT_EQ(CubeCellOf({1, 0, 0}, 2), 3);
}

TEST(CubeCellOf, RowsAndColumns) {
  // +x face: row over y, column over z.
  EXPECT_EQ(CubeCellOf({1, -0.9, 0.9}, 3), 2);
  EXPECT_EQ(CubeCellOf({1, 0.9, -0.9}, 3), 6);
  EXPECT_EQ(CubeCellOf({2, 0.9 * 2, 0}, 3), 7);
  // +y face (2): row over x, column over z.
  EXPECT_EQ(CubeCellOf({-0.5, 1, 0.5}, 3), (2 * 3 + 0) * 3 + 2);
  // -z face (5): row over x, column over y.
  EXPECT_EQ(CubeCellOf({0.9, 0.1, -1}, 3), (5 * 3 + 2) * 3 + 1);
  EXPECT_EQ(CubeCellOf({-0.1, -0.9, -1}, 4), (5 * 4 + 1) * 4 + 0);
  // t = 1 is in the last cell; a tie goes to the lowest axis.
  EXPECT_EQ(CubeCellOf({1, 1, 1}, 3), 8);
  EXPECT_EQ(CubeCellOf({-1, -1, -1}, 3), 9);
  EXPECT_EQ(CubeCellOf({0, -1, 1}, 3), (3 * 3 + 1) * 3 + 2);
  // Length does not matter; the origin goes to cell 0.
  EXPECT_EQ(CubeCellOf({30, -27, 27}, 3), 2);
  EXPECT_EQ(CubeCellOf({1e-9, -0.9e-9, 0.9e-9}, 3), 2);
  EXPECT_EQ(CubeCellOf({0, 0, 0}, 3), 0);
}

// Decoding the cell of random directions gives back the dominant axis, its
// sign and the intervals of both ratios.
TEST(CubeCellOf, DecodesToTheDirection) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0, 1);
  for (int cells : {1, 2, 3, 5, 16}) {
    std::vector<int> hits(6 * cells * cells, 0);
    for (int k = 0; k < 20000; ++k) {
      const Vec3 u{n(rng), n(rng), n(rng)};
      const int cell = CubeCellOf(u, cells);
      ASSERT_GE(cell, 0);
      ASSERT_LT(cell, 6 * cells * cells);
      ++hits[cell];
      const int face = cell / (cells * cells);
      const int i = cell / cells % cells, j = cell % cells;
      const int a = face / 2;
      const int b = a == 0 ? 1 : 0, c = a == 2 ? 1 : 2;
      for (int o = 0; o < 3; ++o) EXPECT_GE(std::fabs(u[a]), std::fabs(u[o]));
      EXPECT_EQ(u[a] < 0, face % 2 == 1);
      const double tb = u[b] / std::fabs(u[a]), tc = u[c] / std::fabs(u[a]);
      const double w = 2.0 / cells;
      EXPECT_GE(tb, -1 + i * w - 1e-12);
      EXPECT_LE(tb, -1 + (i + 1) * w + 1e-12);
      EXPECT_GE(tc, -1 + j * w - 1e-12);
      EXPECT_LE(tc, -1 + (j + 1) * w + 1e-12);
    }
    if (cells <= 5) {
      for (size_t h = 0; h < hits.size(); ++h) {
        EXPECT_GT(hits[h], 0) << "cells " << cells << " cell " << h;
      }
    }
  }
}

TEST(CubeRadialHistogram, SizeAndRange) {
  const Mesh sphere = testing::Icosphere(2);
  EXPECT_EQ(CubeRadialHistogram(sphere, 1).size(), 6u);
  EXPECT_EQ(CubeRadialHistogram(sphere, 3).size(), 54u);
  EXPECT_EQ(CubeRadialHistogram(sphere, kMaxCubeCells).size(), 6u * 16 * 16);
  EXPECT_TRUE(CubeRadialHistogram(sphere, 0).empty());
  EXPECT_TRUE(CubeRadialHistogram(sphere, -2).empty());
  EXPECT_TRUE(CubeRadialHistogram(sphere, kMaxCubeCells + 1).empty());
  const std::vector<float> empty = CubeRadialHistogram(Mesh{}, 2);
  EXPECT_EQ(empty, std::vector<float>(24, 0.0f));
}

TEST(CubeRadialHistogram, OneTriangleIsItsCentroidDistanceInItsCell) {
  const struct {
    Vec3 centroid;
    int cells;
    int cell;
  } cases[] = {
      {{0.5, 0, 0}, 3, 4},
      {{-0.25, 0.0625, 0.0625}, 3, 13},
      {{0.5, -0.4375, 0.4375}, 3, 2},
      {{0.125, 0.75, -0.5}, 4, CubeCellOf({0.125, 0.75, -0.5}, 4)},
      {{0, 0, -2}, 2, (5 * 2 + 1) * 2 + 1},
  };
  for (const auto& c : cases) {
    const std::vector<float> g =
        CubeRadialHistogram(TriangleAround(c.centroid), c.cells);
    ASSERT_EQ(g.size(), 6u * c.cells * c.cells);
    for (int k = 0; k < static_cast<int>(g.size()); ++k) {
      if (k == c.cell) {
        EXPECT_FLOAT_EQ(g[k], Norm(c.centroid)) << k;
      } else {
        EXPECT_EQ(g[k], 0) << k;
      }
    }
  }
}

TEST(CubeRadialHistogram, AreaWeightedMeanAndZeroAreaIgnored) {
  // Two triangles in the +x face centre cell at distances 0.5 and 0.75, of
  // areas in the ratio 1 : 4.
  Mesh m = TriangleAround({0.5, 0, 0}, 0x1p-8);
  Append(TriangleAround({0.75, 0.0625, 0}, 0x1p-7), m);
  // Zero-area triangles: one in the same cell, one alone in -y's.
  Mesh line;
  line.vertices = {{0.9, 0, 0}, {0.95, 0, 0}, {1, 0, 0}};
  line.triangles = {{0, 1, 2}, {0, 0, 0}};
  Append(line, m);
  Mesh point;
  point.vertices = {{0, -0.5, 0}};
  point.triangles = {{0, 0, 0}};
  Append(point, m);
  const std::vector<float> g = CubeRadialHistogram(m, 3);
  const double d2 = Norm(Vec3{0.75, 0.0625, 0});
  EXPECT_NEAR(g[4], (0.5 * 1 + d2 * 4) / 5, 1e-6);
  for (int k = 0; k < 54; ++k) {
    if (k != 4) {
      EXPECT_EQ(g[k], 0) << k;
    }
  }
}

TEST(CubeRadialHistogram, CentroidAtTheOriginCountsInCellZero) {
  // Cell 0 is +x's (t_y, t_z) = (-1, -1) corner. A triangle about the origin
  // (distance 0) pulls that cell's mean down by its area.
  Mesh m = TriangleAround({0.5, -0.4375, -0.4375});
  const double d = Norm(Vec3{0.5, -0.4375, -0.4375});
  EXPECT_FLOAT_EQ(CubeRadialHistogram(m, 3)[0], d);
  Append(TriangleAround({0, 0, 0}), m);
  EXPECT_FLOAT_EQ(CubeRadialHistogram(m, 3)[0], d / 2);
}

TEST(CubeRadialHistogram, SphereFillsEveryCellWithItsRadius) {
  const std::vector<float> g =
      CubeRadialHistogram(testing::Icosphere(4, 0.8), 4);
  for (size_t k = 0; k < g.size(); ++k) {
    EXPECT_NEAR(g[k], 0.8, 0.002) << k;
  }
}

TEST(CubeCellPermutation, IdentityAndBijections) {
  const std::vector<Mat3> group = CubeGroup(48);
  for (int cells : {1, 2, 3, 4, 7, kMaxCubeCells}) {
    const int n = 6 * cells * cells;
    const std::vector<int> id = CubeCellPermutation(Mat3::Identity(), cells);
    ASSERT_EQ(id.size(), static_cast<size_t>(n));
    for (int c = 0; c < n; ++c) EXPECT_EQ(id[c], c);
    for (size_t r = 0; r < group.size(); ++r) {
      const std::vector<int> p = CubeCellPermutation(group[r], cells);
      ASSERT_EQ(p.size(), static_cast<size_t>(n)) << r;
      std::vector<int> seen(n, 0);
      for (int c = 0; c < n; ++c) {
        ASSERT_GE(p[c], 0);
        ASSERT_LT(p[c], n);
        ++seen[p[c]];
      }
      for (int c = 0; c < n; ++c) {
        EXPECT_EQ(seen[c], 1) << "cells " << cells << " pose " << r;
      }
      if (r > 0 && cells > 1) {
        EXPECT_NE(p, id) << "pose " << r << " moves no cell";
      }
    }
  }
}

// G(R1 R2 M)[c] = G(R2 M)[p1[c]] = G(M)[p2[p1[c]]].
TEST(CubeCellPermutation, ComposesAsTheGroup) {
  const std::vector<Mat3> group = CubeGroup(48);
  for (size_t i = 0; i < group.size(); i += 5) {
    for (size_t j = 0; j < group.size(); j += 3) {
      const std::vector<int> p1 = CubeCellPermutation(group[i], 3);
      const std::vector<int> p2 = CubeCellPermutation(group[j], 3);
      const std::vector<int> p12 = CubeCellPermutation(group[i] * group[j], 3);
      ASSERT_EQ(p12.size(), 54u);
      for (int c = 0; c < 54; ++c) EXPECT_EQ(p12[c], p2[p1[c]]) << i << j;
    }
  }
}

TEST(CubeCellPermutation, PosedHistogramIsThePermutedHistogram) {
  const Mesh mesh = JitterTriangles(17, 3000);
  const std::vector<Mat3> group = CubeGroup(48);
  for (int cells : {1, 2, 3, 4}) {
    const std::vector<float> g = CubeRadialHistogram(mesh, cells);
    // Every cell seen: the permutation is checked everywhere.
    EXPECT_EQ(std::count(g.begin(), g.end(), 0.0f), 0) << cells;
    for (size_t r = 0; r < group.size(); ++r) {
      const std::vector<int> p = CubeCellPermutation(group[r], cells);
      const std::vector<float> posed =
          CubeRadialHistogram(Posed(mesh, group[r]), cells);
      ASSERT_EQ(p.size(), g.size());
      ASSERT_EQ(posed.size(), g.size());
      for (size_t c = 0; c < g.size(); ++c) {
        EXPECT_EQ(posed[c], g[p[c]])
            << "cells " << cells << " pose " << r << " cell " << c;
      }
    }
  }
}

// The permutation is not trivial: an asymmetric mesh's posed histograms
// differ from the canonical one.
TEST(CubeCellPermutation, PosesOfAnAsymmetricMeshDiffer) {
  const Mesh mesh = JitterTriangles(5, 2000);
  const std::vector<float> g = CubeRadialHistogram(mesh, 3);
  const std::vector<Mat3> group = CubeGroup(48);
  for (size_t r = 1; r < group.size(); ++r) {
    EXPECT_NE(CubeRadialHistogram(Posed(mesh, group[r]), 3), g) << r;
  }
}

TEST(CubeCellPermutation, NotASignedPermutationIsEmpty) {
  Mat3 scaled = Mat3::Identity();
  scaled.m[1][1] = 2;
  Mat3 half = Mat3::Identity();
  half.m[0][0] = 0.5;
  Mat3 two_in_a_row = Mat3::Identity();
  two_in_a_row.m[0][1] = 1;
  Mat3 zero_row = Mat3::Identity();
  zero_row.m[2][2] = 0;
  // Every row has one +-1, but two rows share a column: singular.
  Mat3 same_column = Mat3::FromRows({1, 0, 0}, {-1, 0, 0}, {0, 0, 1});
  Mat3 all_zero = Mat3::FromRows({}, {}, {});
  Mat3 nan = Mat3::Identity();
  nan.m[0][0] = std::nan("");
  for (const Mat3& bad :
       {testing::RandomRotation(1), testing::RandomRotation(2), scaled, half,
        two_in_a_row, zero_row, same_column, all_zero, nan}) {
    EXPECT_TRUE(CubeCellPermutation(bad, 3).empty())
        << bad.m[0][0] << " " << bad.m[0][1] << " " << bad.m[0][2] << " / "
        << bad.m[1][0] << " " << bad.m[1][1] << " " << bad.m[1][2] << " / "
        << bad.m[2][0] << " " << bad.m[2][1] << " " << bad.m[2][2];
  }
  EXPECT_TRUE(CubeCellPermutation(Mat3::Identity(), 0).empty());
  EXPECT_TRUE(CubeCellPermutation(Mat3::Identity(), kMaxCubeCells + 1).empty());
}

}  // namespace
}  // namespace radish
