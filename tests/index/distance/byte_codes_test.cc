#include "index/distance/byte_codes.h"

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "gtest/gtest.h"

namespace radish::index {
namespace {

TEST(ByteCodeL1, MatchesADoubleReference) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-2, 2);
  std::uniform_int_distribution<int> byte(0, 255);
  for (size_t n : {1, 7, 8, 33, 540, 1246}) {
    std::vector<float> a(n), s(n);
    std::vector<uint8_t> c(n);
    double ref = 0;
    for (size_t i = 0; i < n; ++i) {
      a[i] = u(rng);
      s[i] = u(rng) / 100;
      c[i] = static_cast<uint8_t>(byte(rng));
      ref += std::fabs(static_cast<double>(a[i]) -
                       static_cast<double>(s[i]) * c[i]);
    }
    EXPECT_NEAR(ByteCodeL1(a.data(), s.data(), c.data(), n), ref, 1e-5 * ref)
        << n;
  }
}

// The order of summation is part of the contract (as L1Sum's): lanes j,
// j + 8, j + 16, j + 24 of each 32 coordinates in four sums, then pairs, so
// the version the CPU picks gives the same bits as this order written out.
TEST(ByteCodeL1, IsBitIdenticalToItsOrderWrittenOut) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1, 1);
  std::uniform_int_distribution<int> byte(0, 255);
  for (size_t n : {0, 5, 8, 31, 32, 40, 540, 1246}) {
    std::vector<float> a(n), s(n);
    std::vector<uint8_t> c(n);
    for (size_t i = 0; i < n; ++i) {
      a[i] = u(rng);
      s[i] = u(rng) / 64;
      c[i] = static_cast<uint8_t>(byte(rng));
    }
    auto term = [&](size_t i) {
      return std::fabs(a[i] - s[i] * static_cast<float>(c[i]));
    };
    float lane[4][8] = {};
    size_t i = 0;
    for (; i + 32 <= n; i += 32) {
      for (int k = 0; k < 4; ++k) {
        for (int l = 0; l < 8; ++l) lane[k][l] += term(i + 8 * k + l);
      }
    }
    for (; i + 8 <= n; i += 8) {
      for (int l = 0; l < 8; ++l) lane[0][l] += term(i + l);
    }
    float t[8];
    for (int l = 0; l < 8; ++l) {
      t[l] = (lane[0][l] + lane[1][l]) + (lane[2][l] + lane[3][l]);
    }
    float want =
        ((t[0] + t[4]) + (t[1] + t[5])) + ((t[2] + t[6]) + (t[3] + t[7]));
    for (; i < n; ++i) want += term(i);
    EXPECT_EQ(ByteCodeL1(a.data(), s.data(), c.data(), n), want) << n;
  }
}

// Vectors of `dim` coordinates in [-scale, scale], coordinate d scaled by
// (d + 1) so that the ranges differ.
std::vector<std::vector<float>> Vectors(size_t count, size_t dim,
                                        unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<std::vector<float>> v(count, std::vector<float>(dim));
  for (auto& x : v) {
    for (size_t d = 0; d < dim; ++d) x[d] = u(rng) * static_cast<float>(d + 1);
  }
  return v;
}

std::vector<const float*> Pointers(const std::vector<std::vector<float>>& v) {
  std::vector<const float*> p;
  for (const auto& x : v) p.push_back(x.data());
  return p;
}

// The coded distance differs from the weighted L1 to the vector itself by
// at most sum_d w_d step_d / 2: each coordinate decodes within half a step.
TEST(ByteCodes, DistanceIsWithinHalfAStepPerCoordinateOfTheExact) {
  const size_t dim = 45;
  const auto fitted = Vectors(200, dim, 7);
  std::vector<float> weights(dim);
  for (size_t d = 0; d < dim; ++d) weights[d] = d < 20 ? 0.5f : 2.0f;
  const ByteCodes codes = ByteCodes::Fit(Pointers(fitted), dim, weights);
  ASSERT_EQ(codes.dim(), dim);
  double bound = 0;
  for (size_t d = 0; d < dim; ++d) {
    EXPECT_GT(codes.max_error(d), 0);
    bound += weights[d] * codes.max_error(d);
  }
  const auto queries = Vectors(20, dim, 8);
  std::vector<uint8_t> code(dim);
  std::vector<float> a(dim);
  double worst = 0;
  for (const auto& x : fitted) {
    codes.Encode(x.data(), code.data());
    for (const auto& q : queries) {
      codes.Prepare(q.data(), a.data());
      double exact = 0;
      for (size_t d = 0; d < dim; ++d) {
        exact += weights[d] * std::fabs(static_cast<double>(q[d]) - x[d]);
      }
      const double err =
          std::fabs(codes.Distance(a.data(), code.data()) - exact);
      worst = std::max(worst, err);
      EXPECT_LE(err, bound * 1.001 + 1e-4);
    }
  }
  // The bound is not loose by orders of magnitude: errors partly cancel,
  // but they are there.
  EXPECT_GT(worst, bound / 100);
}

TEST(ByteCodes, TheRangeEndsAndAConstantCoordinateDecodeExactly) {
  // Coordinate 0 constant; coordinate 1 spans [-3, 5].
  const std::vector<std::vector<float>> v = {{2, -3}, {2, 5}, {2, 1}};
  const ByteCodes codes = ByteCodes::Fit(Pointers(v), 2, {1, 1});
  EXPECT_EQ(codes.max_error(0), 0);
  std::vector<uint8_t> code(2);
  codes.Encode(v[0].data(), code.data());
  EXPECT_EQ(code[0], 0);
  EXPECT_EQ(code[1], 0);
  codes.Encode(v[1].data(), code.data());
  EXPECT_EQ(code[1], 255);
  // The range's ends decode exactly: distance from a query to them is the
  // plain L1.
  const std::vector<float> q = {0.5f, 0};
  std::vector<float> a(2);
  codes.Prepare(q.data(), a.data());
  EXPECT_NEAR(codes.Distance(a.data(), code.data()), 1.5 + 5, 1e-5);
}

TEST(ByteCodes, ValuesOutsideTheFittedRangeClampToItsEnds) {
  const std::vector<std::vector<float>> v = {{0}, {1}};
  const ByteCodes codes = ByteCodes::Fit(Pointers(v), 1, {1});
  uint8_t code;
  const float below = -4, above = 9;
  codes.Encode(&below, &code);
  EXPECT_EQ(code, 0);
  codes.Encode(&above, &code);
  EXPECT_EQ(code, 255);
}

}  // namespace
}  // namespace radish::index
