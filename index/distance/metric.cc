#include "index/distance/metric.h"

#include <cmath>
#include <cstdint>
#include <cstring>

#include "absl/strings/string_view.h"

namespace radish::index {

absl::string_view DistanceMetricName(DistanceMetric m) {
  return m == DistanceMetric::kL2 ? "l2" : "mean-l1";
}

absl::string_view ComponentName(Component c) {
  switch (c) {
    case Component::kHybrid:
      return "hybrid";
    case Component::kGlobal:
      return "global";
    case Component::kLocal:
      return "local";
  }
  return "hybrid";
}

std::optional<Component> ParseComponent(absl::string_view s) {
  if (s == "hybrid") return Component::kHybrid;
  if (s == "global") return Component::kGlobal;
  if (s == "local") return Component::kLocal;
  return std::nullopt;
}

namespace {

// Eight float lanes as GCC's vector extension: each clone below lowers it to
// what its instruction set has (one AVX register, or two SSE2 ones).
using Floats8 = float __attribute__((vector_size(32)));
using Ints8 = int32_t __attribute__((vector_size(32)));

// *sum += |a - b| over eight floats (pointer arguments: a vector passed by
// value would take the ABI of the clone's instruction set).
inline void AddAbsDiff8(const float* a, const float* b, Floats8* sum) {
  Floats8 x, y;
  std::memcpy(&x, a, sizeof x);  // unaligned loads
  std::memcpy(&y, b, sizeof y);
  *sum +=
      reinterpret_cast<Floats8>(reinterpret_cast<Ints8>(x - y) & 0x7fffffff);
}

}  // namespace

// Cloned per instruction set and chosen when the program loads (GCC's
// target_clones): the hot loop of every pose score and of the pre-filter.
// Four independent sums: with one, each step waits for the previous add
// (4 cycles), a quarter of the rate the loads allow. The order of the sum is
// fixed by the code, not by the clone, so every CPU gives the same bits.
__attribute__((target_clones("avx2", "default"))) float L1Sum(const float* a,
                                                              const float* b,
                                                              size_t n) {
  Floats8 s0 = {}, s1 = {}, s2 = {}, s3 = {};
  size_t i = 0;
  for (; i + 32 <= n; i += 32) {
    AddAbsDiff8(a + i, b + i, &s0);
    AddAbsDiff8(a + i + 8, b + i + 8, &s1);
    AddAbsDiff8(a + i + 16, b + i + 16, &s2);
    AddAbsDiff8(a + i + 24, b + i + 24, &s3);
  }
  for (; i + 8 <= n; i += 8) AddAbsDiff8(a + i, b + i, &s0);
  const Floats8 s = (s0 + s1) + (s2 + s3);
  float total =
      ((s[0] + s[4]) + (s[1] + s[5])) + ((s[2] + s[6]) + (s[3] + s[7]));
  for (; i < n; ++i) total += std::fabs(a[i] - b[i]);
  return total;
}

double L2Norm(const float* a, const float* b, size_t n) {
  double s = 0;
#pragma omp simd reduction(+ : s)
  for (size_t i = 0; i < n; ++i) {
    const double d = static_cast<double>(a[i]) - static_cast<double>(b[i]);
    s += d * d;
  }
  return std::sqrt(s);
}

namespace {

template <DistanceMetric M>
void ScoreRowsFor(Component c, const float* q, const float* rows, size_t n_rows,
                  size_t stride, size_t g_size, size_t l_size,
                  const Normalisers& m, double* out) {
  switch (c) {
    case Component::kHybrid:
      return ScoreRows<Component::kHybrid, M>(q, rows, n_rows, stride, g_size,
                                              l_size, m, out);
    case Component::kGlobal:
      return ScoreRows<Component::kGlobal, M>(q, rows, n_rows, stride, g_size,
                                              l_size, m, out);
    case Component::kLocal:
      return ScoreRows<Component::kLocal, M>(q, rows, n_rows, stride, g_size,
                                             l_size, m, out);
  }
}

}  // namespace

void ScoreRowsDispatch(Component c, const float* q, const float* rows,
                       size_t n_rows, size_t stride, size_t g_size,
                       size_t l_size, const Normalisers& m, double* out,
                       DistanceMetric metric) {
  if (metric == DistanceMetric::kL2) {
    return ScoreRowsFor<DistanceMetric::kL2>(c, q, rows, n_rows, stride, g_size,
                                             l_size, m, out);
  }
  return ScoreRowsFor<DistanceMetric::kMeanL1>(c, q, rows, n_rows, stride,
                                               g_size, l_size, m, out);
}

}  // namespace radish::index
