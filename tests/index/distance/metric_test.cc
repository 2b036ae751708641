#include "index/distance/metric.h"

#include <cmath>
#include <random>
#include <vector>

#include "gtest/gtest.h"

namespace radish::index {
namespace {

TEST(Metric, L1SumMatchesADoubleReference) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-2, 2);
  for (size_t n : {1, 7, 72, 468, 1000}) {
    std::vector<float> a(n), b(n);
    double ref = 0;
    for (size_t i = 0; i < n; ++i) {
      a[i] = u(rng);
      b[i] = u(rng);
      ref += std::fabs(static_cast<double>(a[i]) - b[i]);
    }
    EXPECT_NEAR(L1Sum(a.data(), b.data(), n), ref, 1e-5 * ref) << n;
  }
}

// L1Sum's order of summation is part of its contract (metric.cc): lanes
// j, j + 8, j + 16, j + 24 of each 32 floats in four sums, then pairs. A
// scalar sum in that order must give its bits, whichever clone runs.
TEST(Metric, L1SumIsBitIdenticalToItsOrderWrittenOut) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1, 1);
  for (size_t n : {0, 5, 8, 31, 32, 40, 72, 468, 540, 1246}) {
    std::vector<float> a(n), b(n);
    for (size_t i = 0; i < n; ++i) {
      a[i] = u(rng);
      b[i] = u(rng);
    }
    float lane[4][8] = {};
    size_t i = 0;
    for (; i + 32 <= n; i += 32) {
      for (size_t j = 0; j < 32; ++j) {
        lane[j / 8][j % 8] += std::fabs(a[i + j] - b[i + j]);
      }
    }
    for (; i + 8 <= n; i += 8) {
      for (size_t j = 0; j < 8; ++j)
        lane[0][j] += std::fabs(a[i + j] - b[i + j]);
    }
    float s[8];
    for (size_t j = 0; j < 8; ++j) {
      s[j] = (lane[0][j] + lane[1][j]) + (lane[2][j] + lane[3][j]);
    }
    float ref =
        ((s[0] + s[4]) + (s[1] + s[5])) + ((s[2] + s[6]) + (s[3] + s[7]));
    for (; i < n; ++i) ref += std::fabs(a[i] - b[i]);
    EXPECT_EQ(L1Sum(a.data(), b.data(), n), ref) << n;
  }
}

TEST(Metric, RowDistancesAreMeansOfAbsoluteDifferences) {
  std::vector<float> a = {1, 2, 0, 0, 0};  // G = {1, 2}, L = {0, 0, 0}
  std::vector<float> b = {0, 0, 3, 0, 0};
  ComponentDistances d = RowDistances(a.data(), b.data(), 2, 3);
  EXPECT_DOUBLE_EQ(d.d_g, 1.5);
  EXPECT_DOUBLE_EQ(d.d_l, 1.0);
  EXPECT_DOUBLE_EQ(Score(Component::kHybrid, d, {3, 0.5}), 0.5 + 2.0);
  EXPECT_DOUBLE_EQ(Score(Component::kGlobal, d, {3, 0.5}), 1.5);
  EXPECT_DOUBLE_EQ(Score(Component::kLocal, d, {3, 0.5}), 1.0);
  // A zero normaliser drops its component instead of dividing by zero.
  EXPECT_DOUBLE_EQ(Score(Component::kHybrid, d, {0, 0.5}), 2.0);
}

TEST(Metric, ScoreRowsIsBitIdenticalToScore) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0, 1);
  const size_t g = 72, l = 468, dim = g + l, n = 50;
  std::vector<float> q(dim), rows(n * dim);
  for (float& v : q) v = u(rng);
  for (float& v : rows) v = u(rng);
  const Normalisers m{0.37, 0.021};
  for (Component c :
       {Component::kHybrid, Component::kGlobal, Component::kLocal}) {
    std::vector<double> out(n);
    ScoreRowsDispatch(c, q.data(), rows.data(), n, dim, g, l, m, out.data());
    for (size_t r = 0; r < n; ++r) {
      EXPECT_EQ(
          out[r],
          Score(c, RowDistances(q.data(), rows.data() + r * dim, g, l), m))
          << ComponentName(c) << " row " << r;
    }
  }
}

TEST(Metric, ComponentNamesRoundTrip) {
  for (Component c :
       {Component::kHybrid, Component::kGlobal, Component::kLocal}) {
    EXPECT_EQ(ParseComponent(ComponentName(c)), c);
  }
  EXPECT_FALSE(ParseComponent("l2").has_value());
}

}  // namespace
}  // namespace radish::index
