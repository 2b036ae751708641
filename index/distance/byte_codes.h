// ByteCodes: vectors stored as one byte a coordinate (a scalar quantizer,
// FAISS's SQ8), and the L1 distance from a float query to such a code.
//
// Why. The pre-filter's walk compares the query with every pivot of each
// node it passes; at 1M most of a search was waiting for those scattered
// rows (docs/performance.md, "Pivots in bytes"). A node's pivots kept
// together as bytes are a quarter of the bytes, read in one stream. The
// walk only chooses where to go by these distances; the points it proposes
// are still compared exactly.
//
// Coordinate d of x is coded c = round((x_d - lo_d) / step_d), clamped to
// 0..255, with lo_d and step_d fitted to the vectors coded (their range),
// so a coded vector is within step_d / 2 of x in every coordinate. A query
// is prepared once (Prepare) into its offsets a_d = w_d (q_d - lo_d); the
// weighted L1 sum_d w_d |q_d - lo_d - step_d c_d| is then
// sum_d |a_d - s_d c_d| with s_d = w_d step_d (Distance).
#ifndef RADISH_INDEX_DISTANCE_BYTE_CODES_H_
#define RADISH_INDEX_DISTANCE_BYTE_CODES_H_

#include <cstddef>
#include <cstdint>
#include <vector>

#include "absl/types/span.h"

namespace radish::index {

// sum_i |a_i - s_i * c_i| over n coordinates (float lanes, float result).
float ByteCodeL1(const float* a, const float* s, const uint8_t* c, size_t n);

class ByteCodes {
 public:
  // A codebook for vectors of `dim` coordinates, fitted to the range of
  // `vectors` (each dim floats), under per-coordinate weights `weights`
  // (dim of them, > 0): the distance is sum_d w_d |q_d - x_d|.
  static ByteCodes Fit(absl::Span<const float* const> vectors, size_t dim,
                       absl::Span<const float> weights);

  size_t dim() const { return lo_.size(); }
  // The largest error of a decoded coordinate d (half a step).
  float max_error(size_t d) const { return step_[d] / 2; }
  // Writes x's code (dim bytes) to `code`.
  void Encode(const float* x, uint8_t* code) const;
  // The query's offsets (dim floats) into `a`.
  void Prepare(const float* query, float* a) const;
  // The weighted L1 distance between a prepared query and a code.
  float Distance(const float* a, const uint8_t* code) const {
    return ByteCodeL1(a, scaled_step_.data(), code, dim());
  }

 private:
  std::vector<float> lo_, step_, weight_, scaled_step_;
};

}  // namespace radish::index

#endif  // RADISH_INDEX_DISTANCE_BYTE_CODES_H_
