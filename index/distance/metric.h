// SPEC §1.7 distances. d_g = mean over G's entries of |ΔG|, d_l = mean over
// L's entries of |ΔL|, hybrid d = d_g / M_g + d_l / M_l. The one place these
// formulas live; index, eval and tests share it.
//
// Kernels are plain loops over contiguous floats, compiled with -fopenmp-simd
// so the reductions vectorise; the component is a template parameter
// (ScoreRows<C>) so the inner loop never branches on it.
#ifndef RADISH_INDEX_DISTANCE_METRIC_H_
#define RADISH_INDEX_DISTANCE_METRIC_H_

#include <cstddef>
#include <optional>
#include <string>

#include "absl/strings/string_view.h"

namespace radish::index {

// Which distance ranks results (SPEC §1.7 "components").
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

// The pair of SPEC distances between two descriptors laid out as one row
// [G | L] of g_size + l_size floats.
struct ComponentDistances {
  double d_g = 0;
  double d_l = 0;
};

inline ComponentDistances RowDistances(const float* a, const float* b,
                                       size_t g_size, size_t l_size) {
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
// with RowDistances + Score. Only the parts the component needs are read.
template <Component C>
void ScoreRows(const float* q, const float* rows, size_t n_rows, size_t stride,
               size_t g_size, size_t l_size, const Normalisers& m,
               double* out) {
  for (size_t r = 0; r < n_rows; ++r) {
    const float* row = rows + r * stride;
    ComponentDistances d;
    if constexpr (C != Component::kLocal) {
      d.d_g = MeanL1(q, row, g_size);
    }
    if constexpr (C != Component::kGlobal) {
      d.d_l = MeanL1(q + g_size, row + g_size, l_size);
    }
    out[r] = Score(C, d, m);
  }
}

// Dispatches once on the component.
void ScoreRowsDispatch(Component c, const float* q, const float* rows,
                       size_t n_rows, size_t stride, size_t g_size,
                       size_t l_size, const Normalisers& m, double* out);

}  // namespace radish::index

#endif  // RADISH_INDEX_DISTANCE_METRIC_H_
