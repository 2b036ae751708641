#include "index/distance/metric.h"

#include <cmath>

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

// Cloned per instruction set and chosen when the program loads (GCC's
// target_clones): the hot loop of every pose score, 8 or 16 floats a step
// where the CPU has them instead of SSE2's 4.
__attribute__((target_clones("avx512f", "avx2", "default"))) float L1Sum(
    const float* a, const float* b, size_t n) {
  float s = 0;
  // Reassociating the sum is what lets it vectorise; results differ from a
  // sequential sum only in the last bits (and between instruction sets).
#pragma omp simd reduction(+ : s)
  for (size_t i = 0; i < n; ++i) s += std::fabs(a[i] - b[i]);
  return s;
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
