#include "services/extractor/descriptor/moments/zernike.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <functional>
#include <numbers>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "gtest/gtest.h"

namespace radish {
namespace {

using Image = std::vector<float>;

// Pixel centre of (r, c), exactly as spec §1.6 states it.
double PixelX(int c, int w) { return -1.0 + (2.0 * c + 1.0) / w; }
double PixelY(int r, int w) { return 1.0 - (2.0 * r + 1.0) / w; }

double Factorial(int n) { return n <= 1 ? 1.0 : n * Factorial(n - 1); }

// Textbook R_nm(rho), written independently of the library.
double Radial(int n, int m, double rho) {
  double sum = 0;
  for (int s = 0; s <= (n - m) / 2; ++s) {
    sum += std::pow(-1.0, s) * Factorial(n - s) /
           (Factorial(s) * Factorial((n + m) / 2 - s) *
            Factorial((n - m) / 2 - s)) *
           std::pow(rho, n - 2 * s);
  }
  return sum;
}

// A_n0 (n even) of f = 1 on r1 <= rho <= r2:
// (n+1)/pi * 2pi * int R_n0(rho) rho drho, integrated term by term.
double AnnulusA(int n, double r1, double r2) {
  double sum = 0;
  for (int s = 0; s <= n / 2; ++s) {
    const int e = n - 2 * s + 2;
    sum += std::pow(-1.0, s) * Factorial(n - s) /
           (Factorial(s) * Factorial(n / 2 - s) * Factorial(n / 2 - s)) *
           (std::pow(r2, e) - std::pow(r1, e)) / e;
  }
  return 2.0 * (n + 1) * sum;
}

std::vector<float> Fast(const Image& image, int w) {
  std::vector<float> out(kZernikeCount, -1.0f);
  ZernikeMoments(w).Compute(image, out);
  return out;
}

Image Fill(int w, const std::function<float(double x, double y)>& f) {
  Image image(static_cast<size_t>(w) * w);
  for (int r = 0; r < w; ++r) {
    for (int c = 0; c < w; ++c) {
      image[static_cast<size_t>(r) * w + c] = f(PixelX(c, w), PixelY(r, w));
    }
  }
  return image;
}

// Uniform noise everywhere, corners outside the disk included.
Image Random(int w, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  Image image(static_cast<size_t>(w) * w);
  for (float& v : image) v = u(rng);
  return image;
}

// About 1% of pixels set, and the rest zero, so rows start and end anywhere.
Image Sparse(int w, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  Image image(static_cast<size_t>(w) * w, 0.0f);
  for (float& v : image) {
    if (u(rng) < 0.01f) v = u(rng);
  }
  if (!image.empty()) image[image.size() / 2] = 0.75f;  // at least one pixel
  return image;
}

// Rendered-like: background 0, a silhouette of overlapping ellipses (one
// crossing the disk edge) with smooth gray in [0.2, 1].
Image Blobs(int w, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  struct Ellipse {
    double cx, cy, ax, ay;
  };
  std::vector<Ellipse> blobs;
  for (int i = 0; i < 3; ++i) {
    blobs.push_back(
        {0.6 * u(rng), 0.6 * u(rng), 0.3 + 0.2 * u(rng), 0.3 + 0.2 * u(rng)});
  }
  blobs.push_back({0.8, -0.5, 0.4, 0.3});
  const double gx = u(rng);
  const double gy = u(rng);
  return Fill(w, [&](double x, double y) {
    for (const Ellipse& e : blobs) {
      const double dx = (x - e.cx) / e.ax;
      const double dy = (y - e.cy) / e.ay;
      if (dx * dx + dy * dy <= 1) {
        return static_cast<float>(0.6 +
                                  0.4 * std::sin(2 * gx * x + 3 * gy * y));
      }
    }
    return 0.0f;
  });
}

// Nonzero only on one side of the centre, so the folded column range does not
// start at the centre.
Image OneSided(int w, bool right) {
  return Fill(w, [&](double x, double y) {
    const bool inside = right ? (x > 0.2 && x < 0.7) : (x < -0.1 && x > -0.9);
    return inside ? static_cast<float>(0.5 + 0.25 * y) : 0.0f;
  });
}

// |fast - ref| <= 1e-6 |ref| + 1e-9 max|ref|: the relative bound is float
// rounding of the output with margin; the absolute floor covers moments that
// cancel to almost nothing (the fast path's double rounding is ~1e-13 max).
void ExpectMatches(const std::vector<float>& fast,
                   const std::vector<double>& ref, const std::string& what) {
  ASSERT_EQ(fast.size(), ref.size());
  const double scale = *std::max_element(ref.begin(), ref.end());
  for (size_t i = 0; i < ref.size(); ++i) {
    EXPECT_NEAR(fast[i], ref[i], 1e-6 * std::abs(ref[i]) + 1e-9 * scale)
        << what << ", moment " << i;
  }
}

TEST(ZernikeIndex, OrdersByNThenM) {
  int expected = 0;
  for (int n = 0; n <= kZernikeOrder; ++n) {
    for (int m = n % 2; m <= n; m += 2) {
      EXPECT_EQ(ZernikeIndex(n, m), expected) << "n=" << n << " m=" << m;
      ++expected;
    }
  }
  EXPECT_EQ(expected, kZernikeCount);
  static_assert(ZernikeIndex(0, 0) == 0);
  static_assert(ZernikeIndex(1, 1) == 1);
  static_assert(ZernikeIndex(2, 2) == 3);
  static_assert(ZernikeIndex(4, 2) == 7);
  static_assert(ZernikeIndex(10, 0) == 30);
  static_assert(ZernikeIndex(10, 10) == 35);
}

class ZernikeMatchesReferenceTest : public ::testing::TestWithParam<int> {};

TEST_P(ZernikeMatchesReferenceTest, OnRandomSparseAndRenderedImages) {
  const int w = GetParam();
  const std::vector<std::pair<std::string, Image>> images = {
      {"random", Random(w, 1)},
      {"sparse", Sparse(w, 2)},
      {"blobs", Blobs(w, 3)},
      {"blobs2", Blobs(w, 4)},
      {"left", OneSided(w, false)},
      {"right", OneSided(w, true)},
      {"ones", Image(static_cast<size_t>(w) * w, 1.0f)},
  };
  const ZernikeMoments zernike(w);
  for (const auto& [name, image] : images) {
    std::vector<float> fast(kZernikeCount);
    zernike.Compute(image, fast);
    ExpectMatches(fast, ZernikeMagnitudesReference(image, w),
                  name + " W=" + std::to_string(w));
  }
}

// 1..3 and the odd ones exercise the centre row and column (x or y = 0).
INSTANTIATE_TEST_SUITE_P(Widths, ZernikeMatchesReferenceTest,
                         ::testing::Values(1, 2, 3, 63, 64, 65, 128, 256, 512));

TEST(ZernikeMoments, ZeroImageGivesZeros) {
  for (int w : {1, 64, 65, 256}) {
    const std::vector<float> out = Fast(Image(static_cast<size_t>(w) * w), w);
    for (int i = 0; i < kZernikeCount; ++i) EXPECT_EQ(out[i], 0.0f) << i;
  }
}

TEST(ZernikeMoments, IgnoresPixelsOutsideTheDisk) {
  const int w = 64;
  const Image corners = Fill(
      w, [](double x, double y) { return x * x + y * y > 1 ? 1.0f : 0.0f; });
  const std::vector<float> out = Fast(corners, w);
  for (int i = 0; i < kZernikeCount; ++i) EXPECT_EQ(out[i], 0.0f) << i;
}

// The pixelised disk misses the continuous one by the lattice-point
// discrepancy of a circle of R = rW/2 pixels, O(R^(2/3)) pixels of area
// (2/W)^2 each, weighted by |V_nm| <= 1 and (n+1)/pi: hence a tolerance of
// c (n+1) W^(-4/3) r^(2/3) per boundary circle. c = 2 holds with margin >= 2
// for W = 64..1024 and the radii below (measured); the midpoint error of the
// smooth interior, O(W^-2), is smaller.
double PixelisationTolerance(int n, int w, double r1, double r2) {
  const double circles = (r1 > 0 ? std::cbrt(r1 * r1) : 0) + std::cbrt(r2 * r2);
  return 2.0 * (n + 1) * std::pow(w, -4.0 / 3.0) * circles;
}

// Error of every moment of f = 1 on r1 <= rho <= r2 against the continuous
// value; returns the largest absolute error.
double CheckAnnulus(int w, double r1, double r2) {
  const Image image = Fill(w, [&](double x, double y) {
    const double q = x * x + y * y;
    return q >= r1 * r1 && q <= r2 * r2 ? 1.0f : 0.0f;
  });
  const std::vector<float> out = Fast(image, w);
  double worst = 0;
  for (int n = 0; n <= kZernikeOrder; ++n) {
    for (int m = n % 2; m <= n; m += 2) {
      const double exact = m == 0 ? std::abs(AnnulusA(n, r1, r2)) : 0.0;
      const double error = std::abs(out[ZernikeIndex(n, m)] - exact);
      EXPECT_LE(error, PixelisationTolerance(n, w, r1, r2))
          << "W=" << w << " r1=" << r1 << " r2=" << r2 << " n=" << n
          << " m=" << m << " |A|=" << out[ZernikeIndex(n, m)]
          << " exact=" << exact;
      worst = std::max(worst, error);
    }
  }
  return worst;
}

TEST(ZernikeMoments, UniformDiskIsOrthogonalToAllButA00) {
  EXPECT_NEAR(AnnulusA(0, 0, 1), 1.0, 1e-15);
  for (int n = 2; n <= kZernikeOrder; n += 2) {
    EXPECT_NEAR(AnnulusA(n, 0, 1), 0.0, 1e-12) << n;  // orthogonality
  }
  const double at256 = CheckAnnulus(256, 0, 1);
  const double at512 = CheckAnnulus(512, 0, 1);
  EXPECT_LT(at512, at256) << "pixelisation error should shrink with W";
}

TEST(ZernikeMoments, AnnulusMatchesClosedForm) {
  for (int w : {256, 512}) {
    CheckAnnulus(w, 0.3, 0.8);
    CheckAnnulus(w, 0.5, 0.55);
  }
}

TEST(ZernikeMoments, SmallDiskMatchesClosedForm) {
  for (int w : {256, 512}) {
    CheckAnnulus(w, 0, 0.6);
    CheckAnnulus(w, 0, 0.25);
  }
}

// Grid symmetries: (r, c) of the result reads src(map(r, c)).
Image Transform(const Image& src, int w,
                const std::function<std::pair<int, int>(int, int)>& map) {
  Image dst(src.size());
  for (int r = 0; r < w; ++r) {
    for (int c = 0; c < w; ++c) {
      const auto [sr, sc] = map(r, c);
      dst[static_cast<size_t>(r) * w + c] =
          src[static_cast<size_t>(sr) * w + sc];
    }
  }
  return dst;
}

TEST(ZernikeMoments, InvariantUnderGridRotationsAndMirrors) {
  for (int w : {65, 256}) {
    const int e = w - 1;
    const std::vector<
        std::pair<std::string, std::function<std::pair<int, int>(int, int)>>>
        maps = {
            {"rot90", [e](int r, int c) { return std::pair(e - c, r); }},
            {"rot180", [e](int r, int c) { return std::pair(e - r, e - c); }},
            {"rot270", [e](int r, int c) { return std::pair(c, e - r); }},
            {"mirror-x", [e](int r, int c) { return std::pair(r, e - c); }},
            {"mirror-y", [e](int r, int c) { return std::pair(e - r, c); }},
            {"transpose", [](int r, int c) { return std::pair(c, r); }},
        };
    for (const Image& image : {Blobs(w, 5), Random(w, 6)}) {
      const std::vector<float> base = Fast(image, w);
      const float scale = *std::max_element(base.begin(), base.end());
      for (const auto& [name, map] : maps) {
        const std::vector<float> moved = Fast(Transform(image, w, map), w);
        for (int i = 0; i < kZernikeCount; ++i) {
          EXPECT_NEAR(moved[i], base[i], 1e-6 * base[i] + 1e-9 * scale)
              << name << " W=" << w << " moment " << i;
        }
      }
    }
  }
}

// One bright pixel: A_nm = (n+1)/pi * Delta * R_nm(rho) e^{-im theta}. Each
// (n, m) has a different R_nm(rho), so this also pins the output order.
TEST(ZernikeMoments, SinglePixelGivesRadialPolynomial) {
  struct Case {
    int w, r, c;
  };
  for (const Case& p :
       {Case{256, 10, 128}, Case{256, 128, 10}, Case{256, 200, 37},
        Case{256, 127, 127}, Case{256, 0, 128}, Case{256, 90, 200},
        Case{65, 32, 32}, Case{65, 32, 50}, Case{65, 3, 32}}) {
    Image image(static_cast<size_t>(p.w) * p.w, 0.0f);
    image[static_cast<size_t>(p.r) * p.w + p.c] = 1.0f;
    const std::vector<float> out = Fast(image, p.w);
    const double x = PixelX(p.c, p.w);
    const double y = PixelY(p.r, p.w);
    const double rho = std::hypot(x, y);
    const double area = 4.0 / (static_cast<double>(p.w) * p.w);
    for (int n = 0; n <= kZernikeOrder; ++n) {
      for (int m = n % 2; m <= n; m += 2) {
        const double unit = (n + 1) / std::numbers::pi * area;
        const double expected = unit * std::abs(Radial(n, m, rho));
        EXPECT_NEAR(out[ZernikeIndex(n, m)], expected,
                    1e-6 * expected + 1e-9 * unit)
            << "W=" << p.w << " pixel (" << p.r << ", " << p.c << ") n=" << n
            << " m=" << m;
      }
    }
  }
}

TEST(ZernikeMoments, OffDiskPixelGivesZeros) {
  Image image(256 * 256, 0.0f);
  image[0] = 1.0f;  // corner (0, 0)
  const std::vector<float> out = Fast(image, 256);
  for (int i = 0; i < kZernikeCount; ++i) EXPECT_EQ(out[i], 0.0f) << i;
}

TEST(ZernikeMoments, ScalesLinearlyWithIntensity) {
  const int w = 256;
  const Image image = Blobs(w, 7);
  const std::vector<float> base = Fast(image, w);
  const float scale = *std::max_element(base.begin(), base.end());
  for (float a : {4.0f, 0.37f}) {
    Image scaled = image;
    for (float& v : scaled) v *= a;
    const std::vector<float> out = Fast(scaled, w);
    for (int i = 0; i < kZernikeCount; ++i) {
      const double expected = static_cast<double>(a) * base[i];
      EXPECT_NEAR(out[i], expected, 1e-6 * expected + 1e-8 * a * scale)
          << "a=" << a << " moment " << i;
    }
  }
}

TEST(ZernikeMoments, InstanceIsReusable) {
  const int w = 128;
  const ZernikeMoments zernike(w);
  const Image a = Blobs(w, 8);
  const Image b = Sparse(w, 9);
  std::vector<float> first(kZernikeCount), again(kZernikeCount);
  zernike.Compute(a, first);
  zernike.Compute(b, again);
  zernike.Compute(a, again);
  EXPECT_EQ(first, again);
}

}  // namespace
}  // namespace radish
