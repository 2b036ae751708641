// spec §1.7 distances. d_g = mean over G's entries of |ΔG|, d_l = mean over
// L's entries of |ΔL|, hybrid d = d_g / M_g + d_l / M_l. The one place these
// formulas live; index, eval and tests share it.
//
// A record may instead carry the metric L2 (docs/baselines.md): d_c is then
// the Euclidean norm ‖Δ‖₂ of the component's difference (not a mean), which
// is how the shape histograms' quadratic form is compared after its Cholesky
// factor. The metric belongs to the index's identity, so one index never
// mixes the two.
//
// Kernels are plain loops over contiguous floats, compiled with -fopenmp-simd
// so the reductions vectorise; the component and the metric are template
// parameters (ScoreRows<C, M>) so the inner loop never branches on them.
#ifndef RADISH_INDEX_DISTANCE_METRIC_H_
#define RADISH_INDEX_DISTANCE_METRIC_H_

#include <cstddef>
#include <optional>
#include <string>

#include "absl/strings/string_view.h"

namespace radish::index {

// How a component's two vectors compare. kMeanL1 is spec's (and the default
// of every function taking a metric); kL2 is ‖a − b‖₂.
enum class DistanceMetric { kMeanL1, kL2 };
// "mean-l1", "l2".
absl::string_view DistanceMetricName(DistanceMetric m);

// Which distance ranks results (spec §1.7 "components").
enum class Component { kHybrid, kGlobal, kLocal };
absl::string_view ComponentName(Component c);
std::optional<Component> ParseComponent(absl::string_view s);

// Sum of |a_i - b_i| over n floats (float lanes, float result).
float L1Sum(const float* a, const float* b, size_t n);

// Mean |a_i - b_i| over n floats; 0 for n = 0, so a one-component record
// (L empty, e.g. a baseline descriptor) has d_l = 0 and its hybrid distance
// is d_g / M_g alone.
inline double MeanL1(const float* a, const float* b, size_t n) {
  return n == 0 ? 0.0 : L1Sum(a, b, n) / static_cast<double>(n);
}

// ‖a − b‖₂ over n floats, the squares summed in double (a float sum would
// lose the 1e-6 agreement with the quadratic form it stands for); 0 for
// n = 0.
double L2Norm(const float* a, const float* b, size_t n);

// One component's distance under metric M, chosen at compile time.
template <DistanceMetric M>
inline double ComponentDistance(const float* a, const float* b, size_t n) {
  if constexpr (M == DistanceMetric::kL2) {
    return L2Norm(a, b, n);
  } else {
    return MeanL1(a, b, n);
  }
}

// The pair of spec distances between two descriptors laid out as one row
// [G | L] of g_size + l_size floats.
struct ComponentDistances {
  double d_g = 0;
  double d_l = 0;
};

inline ComponentDistances RowDistances(
    const float* a, const float* b, size_t g_size, size_t l_size,
    DistanceMetric metric = DistanceMetric::kMeanL1) {
  if (metric == DistanceMetric::kL2) {
    return {L2Norm(a, b, g_size), L2Norm(a + g_size, b + g_size, l_size)};
  }
  return {MeanL1(a, b, g_size), MeanL1(a + g_size, b + g_size, l_size)};
}

// The normalisers M_g, M_l. A zero normaliser (all stored G identical) makes
// that component contribute nothing instead of dividing by zero.
struct Normalisers {
  double m_g = 1;
  double m_l = 1;
};

inline double InverseOrZero(double m) { return m > 0 ? 1.0 / m : 0.0; }

// The value that ranks under component `c`.
inline double Score(Component c, const ComponentDistances& d,
                    const Normalisers& m) {
  switch (c) {
    case Component::kGlobal:
      return d.d_g;
    case Component::kLocal:
      return d.d_l;
    case Component::kHybrid:
      break;
  }
  return d.d_g * InverseOrZero(m.m_g) + d.d_l * InverseOrZero(m.m_l);
}

// Scores `n_rows` rows (row r at rows + r * stride, layout [G | L]) against
// query q, writing out[r] = Score(C, ...), bit-identical to scoring each row
// with RowDistances(..., M) + Score. Only the parts the component needs are
// read.
template <Component C, DistanceMetric M = DistanceMetric::kMeanL1>
void ScoreRows(const float* q, const float* rows, size_t n_rows, size_t stride,
               size_t g_size, size_t l_size, const Normalisers& m,
               double* out) {
  for (size_t r = 0; r < n_rows; ++r) {
    const float* row = rows + r * stride;
    ComponentDistances d;
    if constexpr (C != Component::kLocal) {
      d.d_g = ComponentDistance<M>(q, row, g_size);
    }
    if constexpr (C != Component::kGlobal) {
      d.d_l = ComponentDistance<M>(q + g_size, row + g_size, l_size);
    }
    out[r] = Score(C, d, m);
  }
}

// Dispatches once on the component and the metric.
void ScoreRowsDispatch(Component c, const float* q, const float* rows,
                       size_t n_rows, size_t stride, size_t g_size,
                       size_t l_size, const Normalisers& m, double* out,
                       DistanceMetric metric = DistanceMetric::kMeanL1);

}  // namespace radish::index

#endif  // RADISH_INDEX_DISTANCE_METRIC_H_
