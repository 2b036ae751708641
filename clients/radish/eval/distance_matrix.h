// An N × N matrix of distances and its file format (spec §4): N·N float32,
// little-endian, row-major; row i holds the distances from model i (the query)
// to every model, in the order of the models list. No header: the size comes
// from the models list, and reading checks that the file holds exactly N·N·4
// bytes. The values are taken as they are (+inf marks a model that failed);
// Evaluate() rejects NaN.
//
// A plain value type; reading and writing are byte-exact on any host.
#ifndef RADISH_CLIENTS_RADISH_EVAL_DISTANCE_MATRIX_H_
#define RADISH_CLIENTS_RADISH_EVAL_DISTANCE_MATRIX_H_

#include <cstddef>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace radish::eval {

class DistanceMatrix {
 public:
  DistanceMatrix() = default;
  // An n × n matrix of zeros.
  explicit DistanceMatrix(size_t n) : n_(n), values_(n * n, 0.0f) {}
  // Takes n·n row-major values; fails when the count is not n·n.
  static absl::StatusOr<DistanceMatrix> FromValues(size_t n,
                                                   std::vector<float> values);

  size_t size() const { return n_; }
  float at(size_t row, size_t col) const { return values_[row * n_ + col]; }
  float& at(size_t row, size_t col) { return values_[row * n_ + col]; }
  const float* row(size_t r) const { return values_.data() + r * n_; }
  const std::vector<float>& values() const { return values_; }

 private:
  size_t n_ = 0;
  std::vector<float> values_;
};

// Decodes the file format; `source` names the data in error messages.
absl::StatusOr<DistanceMatrix> DecodeDistanceMatrix(
    absl::string_view bytes, size_t n, absl::string_view source = "matrix");
std::string EncodeDistanceMatrix(const DistanceMatrix& m);

// Reads a matrix for `n` models; the error for a wrong size gives both sizes
// (and the N a square file would have), e.g. "m.f32 is 359996 bytes; 300
// models need 300 × 300 × 4 = 360000".
absl::StatusOr<DistanceMatrix> ReadDistanceMatrixFile(const std::string& path,
                                                      size_t n);
absl::Status WriteDistanceMatrixFile(const DistanceMatrix& m,
                                     const std::string& path);

}  // namespace radish::eval

#endif  // RADISH_CLIENTS_RADISH_EVAL_DISTANCE_MATRIX_H_
