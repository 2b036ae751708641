// Zernike moment magnitudes |A_nm| of a square image on its inscribed unit
// disk (spec §1.6), n = 0..10, m = 0..n, n - m even: 36 values ordered by n,
// then m (ZernikeIndex()).
//
// Pixel (r, c) of a W x W row-major image (row 0 at the top) has its centre at
// x = -1 + (2c+1)/W, y = 1 - (2r+1)/W; pixels with x^2 + y^2 > 1 are ignored;
//   A_nm = (n+1)/pi * sum f(x,y) conj(V_nm(rho, theta)) * (2/W)^2,
//   V_nm = R_nm(rho) e^{i m theta}.
//
// ZernikeMoments precomputes its tables for one width once (cheap: O(W)
// memory); Compute() is const and thread-safe, so one instance may be shared.
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MOMENTS_ZERNIKE_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MOMENTS_ZERNIKE_H_

#include <cstdint>
#include <span>
#include <vector>

#include "services/extractor/descriptor/record/zernike_layout.h"

namespace radish {

class ZernikeMoments {
 public:
  // width >= 1 (the spec uses 256; odd widths are supported too).
  explicit ZernikeMoments(int width);

  int width() const { return width_; }

  // image: width*width floats, row-major. out: kZernikeCount magnitudes.
  // Exact algebra (geometric moments in double, then a fixed integer map to
  // the Zernike moments), so it matches ZernikeMagnitudesReference to float
  // rounding. Cost is proportional to the nonzero span of each row.
  void Compute(std::span<const float> image, std::span<float> out) const;

 private:
  // One term of the map from geometric moments M_pq to the Zernike sums.
  struct Term {
    int16_t moment;  // output index, ZernikeIndex(n, m)
    int16_t pq;      // p * (kZernikeOrder + 1) + q
    bool imaginary;  // contributes to the imaginary part
    double weight;   // integer coefficient, exact in double
  };

  // Sums S_p = sum_x f(x) x^p over one row, using the left/right mirror
  // symmetry of x. Returns false (s untouched) if the in-disk part is zero.
  bool RowSums(const float* row, int half_count, double* s) const;

  int width_;
  int half_;  // columns strictly right (or left) of the centre
  bool odd_;  // width is odd: a centre column and row with x or y = 0
  // x_[k], x_sq_[k]: x and x^2 of the k-th column right of the centre.
  std::vector<double> x_;
  std::vector<double> x_sq_;
  // y_pow_[r * (kZernikeOrder + 1) + q] = y_r^q for top row r < half_.
  std::vector<double> y_pow_;
  // in_disk_[r]: columns on each side of the centre inside the disk, for top
  // row r (and its mirror W-1-r); in_disk_[half_] is the centre row if odd.
  std::vector<int> in_disk_;
  std::vector<Term> terms_;
  double scale_[kZernikeCount];  // (n+1)/pi * (2/W)^2
};

// Straightforward per-pixel evaluation of the definition in polar form, in
// double (std::atan2, std::cos/sin, explicit R_nm). Slow; the reference the
// fast path is tested against.
std::vector<double> ZernikeMagnitudesReference(std::span<const float> image,
                                               int width);

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MOMENTS_ZERNIKE_H_
