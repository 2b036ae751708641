#include "index/distance/byte_codes.h"

#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace radish::index {

// Two versions, chosen when the program loads (GCC's function
// multiversioning): GCC's vector extension widens bytes one lane at a time,
// so the AVX2 one is written with intrinsics. Both keep four sums of eight
// lanes, added in the same order, so every CPU gives the same bits.
namespace {

// |a - s * c| over eight coordinates.
__attribute__((target("avx2"))) inline __m256 AbsDiff8(const float* a,
                                                       const float* s,
                                                       const uint8_t* c) {
  const __m128i bytes = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(c));
  const __m256 code = _mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(bytes));
  const __m256 d = _mm256_sub_ps(_mm256_loadu_ps(a),
                                 _mm256_mul_ps(_mm256_loadu_ps(s), code));
  return _mm256_and_ps(d, _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff)));
}

}  // namespace

__attribute__((target("avx2"))) float ByteCodeL1(const float* a, const float* s,
                                                 const uint8_t* c, size_t n) {
  __m256 s0 = _mm256_setzero_ps(), s1 = s0, s2 = s0, s3 = s0;
  size_t i = 0;
  for (; i + 32 <= n; i += 32) {
    s0 = _mm256_add_ps(s0, AbsDiff8(a + i, s + i, c + i));
    s1 = _mm256_add_ps(s1, AbsDiff8(a + i + 8, s + i + 8, c + i + 8));
    s2 = _mm256_add_ps(s2, AbsDiff8(a + i + 16, s + i + 16, c + i + 16));
    s3 = _mm256_add_ps(s3, AbsDiff8(a + i + 24, s + i + 24, c + i + 24));
  }
  for (; i + 8 <= n; i += 8)
    s0 = _mm256_add_ps(s0, AbsDiff8(a + i, s + i, c + i));
  alignas(32) float t[8];
  _mm256_store_ps(t,
                  _mm256_add_ps(_mm256_add_ps(s0, s1), _mm256_add_ps(s2, s3)));
  float total =
      ((t[0] + t[4]) + (t[1] + t[5])) + ((t[2] + t[6]) + (t[3] + t[7]));
  for (; i < n; ++i) total += std::fabs(a[i] - s[i] * static_cast<float>(c[i]));
  return total;
}

__attribute__((target("default"))) float ByteCodeL1(const float* a,
                                                    const float* s,
                                                    const uint8_t* c,
                                                    size_t n) {
  float sum[4][8] = {};
  auto add8 = [&](size_t i, int k) {
    for (int l = 0; l < 8; ++l) {
      sum[k][l] +=
          std::fabs(a[i + l] - s[i + l] * static_cast<float>(c[i + l]));
    }
  };
  size_t i = 0;
  for (; i + 32 <= n; i += 32) {
    for (int k = 0; k < 4; ++k) add8(i + 8 * k, k);
  }
  for (; i + 8 <= n; i += 8) add8(i, 0);
  float lane[8];
  for (int l = 0; l < 8; ++l) {
    lane[l] = (sum[0][l] + sum[1][l]) + (sum[2][l] + sum[3][l]);
  }
  float total = ((lane[0] + lane[4]) + (lane[1] + lane[5])) +
                ((lane[2] + lane[6]) + (lane[3] + lane[7]));
  for (; i < n; ++i) total += std::fabs(a[i] - s[i] * static_cast<float>(c[i]));
  return total;
}

ByteCodes ByteCodes::Fit(absl::Span<const float* const> vectors, size_t dim,
                         absl::Span<const float> weights) {
  ByteCodes codes;
  codes.lo_.assign(dim, 0);
  codes.step_.assign(dim, 0);
  codes.weight_.assign(weights.begin(), weights.end());
  codes.weight_.resize(dim, 1);
  codes.scaled_step_.assign(dim, 0);
  for (size_t d = 0; d < dim; ++d) {
    float lo = std::numeric_limits<float>::infinity();
    float hi = -lo;
    for (const float* v : vectors) {
      lo = std::min(lo, v[d]);
      hi = std::max(hi, v[d]);
    }
    if (vectors.empty()) lo = hi = 0;
    codes.lo_[d] = lo;
    // A constant coordinate codes as 0 with step 0: decoded exactly.
    codes.step_[d] = (hi - lo) / 255;
    codes.scaled_step_[d] = codes.weight_[d] * codes.step_[d];
  }
  return codes;
}

void ByteCodes::Encode(const float* x, uint8_t* code) const {
  for (size_t d = 0; d < dim(); ++d) {
    const float q = step_[d] > 0 ? (x[d] - lo_[d]) / step_[d] : 0;
    code[d] = static_cast<uint8_t>(std::clamp(std::lround(q), 0L, 255L));
  }
}

void ByteCodes::Prepare(const float* query, float* a) const {
  for (size_t d = 0; d < dim(); ++d) a[d] = weight_[d] * (query[d] - lo_[d]);
}

}  // namespace radish::index
