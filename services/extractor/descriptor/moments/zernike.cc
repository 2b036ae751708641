#include "services/extractor/descriptor/moments/zernike.h"

#include <algorithm>
#include <bit>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <span>
#include <vector>

// Route: per row, S_p = sum_x f x^p (p = 0..10) in double; geometric moments
// M_pq = sum_y y^q S_p(y); then each A_nm is a fixed integer combination of
// the M_pq (R_nm(rho) e^{-im theta} expanded in x and y). All of it is exact
// algebra; the only rounding is double accumulation, and the cancellation at
// order 10 (integer weights up to 3780) costs about 4 digits of 16, so the
// float output matches the polar-form reference to its own rounding.
//
// Both mirror symmetries of the pixel grid halve the work: the columns c and
// W-1-c have opposite x, so even powers see f(c) + f(W-1-c) and odd powers
// f(c) - f(W-1-c); rows r and W-1-r likewise for y, but that is per row only.

namespace radish {
namespace {

constexpr int kPowers = kZernikeOrder + 1;  // p, q = 0..10
// Independent partial sums per power: GCC does not reorder a floating-point
// reduction on its own, but it vectorises independent lanes. Two doubles fill
// an SSE2 register and keep all 11 accumulators in registers; 4 lanes spill
// and measured 2x slower.
constexpr int kLanes = 2;

double Factorial(int n) {
  double f = 1;
  for (int i = 2; i <= n; ++i) f *= i;
  return f;
}

double Binomial(int n, int k) {
  return Factorial(n) / (Factorial(k) * Factorial(n - k));
}

// Coefficient of rho^(n-2s) in R_nm(rho); an integer.
double RadialCoefficient(int n, int m, int s) {
  const double c =
      Factorial(n - s) /
      (Factorial(s) * Factorial((n + m) / 2 - s) * Factorial((n - m) / 2 - s));
  return s % 2 == 0 ? c : -c;
}

// Any of row[i], row[i+1], ..., row[i+kBlock-1] nonzero (-0 counts as zero).
// Integer bits, so the fixed-length loop becomes a few vector ORs.
constexpr int kBlock = 8;
bool AnyNonzero(const float* p) {
  uint32_t bits = 0;
  for (int i = 0; i < kBlock; ++i) bits |= std::bit_cast<uint32_t>(p[i]) << 1;
  return bits != 0;
}

// First i in [lo, hi] with row[i] != 0, or hi + 1.
int FirstNonzero(const float* row, int lo, int hi) {
  while (lo + kBlock - 1 <= hi && !AnyNonzero(row + lo)) lo += kBlock;
  while (lo <= hi && row[lo] == 0) ++lo;
  return lo;
}

// Last i in [lo, hi] with row[i] != 0; requires one.
int LastNonzero(const float* row, int lo, int hi) {
  while (hi - kBlock + 1 >= lo && !AnyNonzero(row + hi - kBlock + 1)) {
    hi -= kBlock;
  }
  while (row[hi] == 0) --hi;
  return hi;
}

}  // namespace

ZernikeMoments::ZernikeMoments(int width)
    : width_(width), half_(width / 2), odd_(width % 2 == 1) {
  assert(width >= 1);
  const int64_t w = width;
  // Column k right of the centre is at x = dx_k / W; row r at y = dy_r / W.
  auto dx = [&](int k) -> int64_t { return 2 * k + (odd_ ? 2 : 1); };
  auto dy = [&](int r) -> int64_t { return w - 2 * r - 1; };

  x_.resize(half_);
  x_sq_.resize(half_);
  for (int k = 0; k < half_; ++k) {
    x_[k] = static_cast<double>(dx(k)) / width;
    x_sq_[k] = x_[k] * x_[k];
  }
  y_pow_.assign(static_cast<size_t>(kPowers) * half_, 0.0);
  for (int r = 0; r < half_; ++r) {
    const double y = static_cast<double>(dy(r)) / width;
    double v = 1;
    for (int q = 0; q < kPowers; ++q, v *= y) y_pow_[r * kPowers + q] = v;
  }
  // Disk membership in integers: (2c+1-W)^2 + (2r+1-W)^2 <= W^2. The sum of
  // two odd squares is never W^2, so no pixel sits on the circle and the
  // double test of the definition agrees with this one.
  in_disk_.assign(half_ + 1, 0);
  for (int r = 0; r <= half_; ++r) {
    const int64_t y = r < half_ ? dy(r) : 0;  // r == half_: centre row (odd W)
    int k = 0;
    while (k < half_ && dx(k) * dx(k) + y * y <= w * w) ++k;
    in_disk_[r] = k;
  }

  // conj(V_nm) = sum_s c_s rho^(n-2s-m) (rho e^{-i theta})^m
  //            = sum_s c_s (x^2 + y^2)^j (x - iy)^m,  j = (n-2s-m)/2,
  // expanded binomially into x^p y^q with integer (real or imaginary) weights.
  std::vector<double> dense(2 * kZernikeCount * kPowers * kPowers, 0.0);
  for (int n = 0; n <= kZernikeOrder; ++n) {
    for (int m = n % 2; m <= n; m += 2) {
      const int index = ZernikeIndex(n, m);
      scale_[index] = (n + 1) / std::numbers::pi * 4.0 / (w * w);
      for (int s = 0; s <= (n - m) / 2; ++s) {
        const double c = RadialCoefficient(n, m, s);
        const int j = (n - 2 * s - m) / 2;
        for (int a = 0; a <= j; ++a) {
          for (int b = 0; b <= m; ++b) {
            const int p = 2 * a + m - b;
            const int q = 2 * (j - a) + b;
            const double weight = c * Binomial(j, a) * Binomial(m, b);
            // (-i)^b: 1, -i, -1, i.
            const bool imaginary = b % 2 == 1;
            const double sign = (b % 4 == 0 || b % 4 == 3) ? 1.0 : -1.0;
            dense[((index * 2 + imaginary) * kPowers + p) * kPowers + q] +=
                sign * weight;
          }
        }
      }
    }
  }
  for (int index = 0; index < kZernikeCount; ++index) {
    for (int part = 0; part < 2; ++part) {
      for (int pq = 0; pq < kPowers * kPowers; ++pq) {
        const double weight =
            dense[(index * 2 + part) * kPowers * kPowers + pq];
        if (weight != 0) {
          terms_.push_back({static_cast<int16_t>(index),
                            static_cast<int16_t>(pq), part == 1, weight});
        }
      }
    }
  }
}

bool ZernikeMoments::RowSums(const float* row, int half_count,
                             double* s) const {
  // In-disk columns are [half_ - half_count, half_ + half_count - 1 + odd_];
  // trim zeros from both ends first, as the background usually is.
  int lo = half_ - half_count;
  int hi = half_ + half_count - 1 + (odd_ ? 1 : 0);
  lo = FirstNonzero(row, lo, hi);
  if (lo > hi) return false;
  hi = LastNonzero(row, lo, hi);

  // Fold column c onto k = distance from the centre (-1: the centre column).
  const int right = half_ + (odd_ ? 1 : 0);  // k = 0 on the right
  const int left = half_ - 1;                // k = 0 on the left
  auto fold = [&](int c) {
    return c >= right ? c - right : (c <= left ? left - c : -1);
  };
  const int k_lo = fold(lo);
  const int k_hi = fold(hi);
  const int k_max = std::max(k_lo, k_hi);
  const int k_min = lo >= right ? k_lo : (hi <= left ? k_hi : 0);
  const double centre = (odd_ && lo <= half_ && hi >= half_) ? row[half_] : 0.0;

  double acc[kPowers][kLanes] = {};
  if (k_max >= 0) {
    const int count = k_max - k_min + 1;
    const float* r = row + right + k_min;
    const float* l = row + left - k_min;
    const double* xs = x_.data() + k_min;
    const double* x2s = x_sq_.data() + k_min;
    // Powers by repeated multiplication (a few ulp) instead of a table: three
    // loads per column pair instead of thirteen.
    auto add = [&](int j, int lane) {
      const double a = r[j];
      const double b = l[-j];
      const double x2 = x2s[j];
      double e = a + b;
      double o = (a - b) * xs[j];
      for (int p = 0; p < kPowers; p += 2) {
        acc[p][lane] += e;
        e *= x2;
        if (p + 1 < kPowers) {
          acc[p + 1][lane] += o;
          o *= x2;
        }
      }
    };
    int j = 0;
    for (; j + kLanes <= count; j += kLanes) {
      for (int lane = 0; lane < kLanes; ++lane) add(j + lane, lane);
    }
    for (; j < count; ++j) add(j, 0);
  }
  for (int p = 0; p < kPowers; ++p) {
    double sum = 0;
    for (int lane = 0; lane < kLanes; ++lane) sum += acc[p][lane];
    s[p] = sum;
  }
  s[0] += centre;  // x = 0: only x^0 sees the centre column
  return true;
}

void ZernikeMoments::Compute(std::span<const float> image,
                             std::span<float> out) const {
  assert(image.size() == static_cast<size_t>(width_) * width_);
  assert(out.size() == static_cast<size_t>(kZernikeCount));
  const float* pixels = image.data();
  double m[kPowers * kPowers] = {};  // M_pq at p * kPowers + q
  double top[kPowers];
  double bottom[kPowers];
  for (int r = 0; r < half_; ++r) {
    const bool has_top =
        RowSums(pixels + static_cast<size_t>(r) * width_, in_disk_[r], top);
    const bool has_bottom =
        RowSums(pixels + static_cast<size_t>(width_ - 1 - r) * width_,
                in_disk_[r], bottom);
    if (!has_top && !has_bottom) continue;
    if (!has_top) std::fill(top, top + kPowers, 0.0);
    if (!has_bottom) std::fill(bottom, bottom + kPowers, 0.0);
    // Row W-1-r is at -y: even powers of y see the sum, odd the difference.
    const double* y_pow = y_pow_.data() + r * kPowers;
    for (int p = 0; p < kPowers; ++p) {
      const double even = top[p] + bottom[p];
      const double odd = top[p] - bottom[p];
      for (int q = 0; p + q < kPowers; ++q) {
        m[p * kPowers + q] += y_pow[q] * (q % 2 == 0 ? even : odd);
      }
    }
  }
  if (odd_ && RowSums(pixels + static_cast<size_t>(half_) * width_,
                      in_disk_[half_], top)) {
    for (int p = 0; p < kPowers; ++p) m[p * kPowers] += top[p];  // y = 0
  }

  double re[kZernikeCount] = {};
  double im[kZernikeCount] = {};
  for (const Term& t : terms_) {
    (t.imaginary ? im : re)[t.moment] += t.weight * m[t.pq];
  }
  for (int i = 0; i < kZernikeCount; ++i) {
    out[i] = static_cast<float>(scale_[i] * std::hypot(re[i], im[i]));
  }
}

std::vector<double> ZernikeMagnitudesReference(std::span<const float> image,
                                               int width) {
  assert(image.size() == static_cast<size_t>(width) * width);
  // radial[i][s]: coefficient of rho^(n-2s) in R_nm for moment i.
  double radial_coef[kZernikeCount][kPowers / 2 + 1] = {};
  for (int n = 0; n <= kZernikeOrder; ++n) {
    for (int m = n % 2; m <= n; m += 2) {
      for (int s = 0; s <= (n - m) / 2; ++s) {
        radial_coef[ZernikeIndex(n, m)][s] = RadialCoefficient(n, m, s);
      }
    }
  }
  std::vector<double> re(kZernikeCount, 0.0);
  std::vector<double> im(kZernikeCount, 0.0);
  double rho_pow[kPowers];
  double cos_m[kPowers];
  double sin_m[kPowers];
  for (int r = 0; r < width; ++r) {
    for (int c = 0; c < width; ++c) {
      const double x = -1.0 + (2.0 * c + 1.0) / width;
      const double y = 1.0 - (2.0 * r + 1.0) / width;
      if (x * x + y * y > 1.0) continue;
      const double f = image[static_cast<size_t>(r) * width + c];
      if (f == 0) continue;
      const double rho = std::sqrt(x * x + y * y);
      const double theta = std::atan2(y, x);
      for (int k = 0; k < kPowers; ++k) {
        rho_pow[k] = k == 0 ? 1.0 : rho_pow[k - 1] * rho;
        cos_m[k] = std::cos(k * theta);
        sin_m[k] = std::sin(k * theta);
      }
      for (int n = 0; n <= kZernikeOrder; ++n) {
        for (int m = n % 2; m <= n; m += 2) {
          const int i = ZernikeIndex(n, m);
          double radial = 0;
          for (int s = 0; s <= (n - m) / 2; ++s) {
            radial += radial_coef[i][s] * rho_pow[n - 2 * s];
          }
          re[i] += f * radial * cos_m[m];
          im[i] -= f * radial * sin_m[m];
        }
      }
    }
  }
  std::vector<double> out(kZernikeCount);
  const double area = 4.0 / (static_cast<double>(width) * width);
  for (int n = 0; n <= kZernikeOrder; ++n) {
    for (int m = n % 2; m <= n; m += 2) {
      const int i = ZernikeIndex(n, m);
      out[i] = (n + 1) / std::numbers::pi * area * std::hypot(re[i], im[i]);
    }
  }
  return out;
}

}  // namespace radish
