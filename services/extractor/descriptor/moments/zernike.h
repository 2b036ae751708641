// Zernike moment magnitudes |A_nm| of a square image on its inscribed unit
// disk (SPEC §1.6), n = 0..10, m = 0..n, n - m even: 36 values ordered by n,
// then m.
//
// Pixel centres map to [-1, 1]^2; pixels with rho > 1 are ignored;
// A_nm = (n+1)/pi * sum f(x,y) conj(V_nm(rho, theta)) * (2/W)^2.
// ZernikeMoments precomputes its tables for one width once; Compute() is const
// and thread-safe.
#ifndef RADISH_DESCRIPTOR_MOMENTS_ZERNIKE_H_
#define RADISH_DESCRIPTOR_MOMENTS_ZERNIKE_H_

#include <span>
#include <vector>

namespace radish {

inline constexpr int kZernikeOrder = 10;
inline constexpr int kZernikeCount = 36;

class ZernikeMoments {
 public:
  explicit ZernikeMoments(int width);

  int width() const { return width_; }

  // image: width*width floats, row-major. out: kZernikeCount magnitudes.
  void Compute(std::span<const float> image, std::span<float> out) const;

 private:
  int width_;
  // Implementation tables (precomputed in the constructor).
  std::vector<double> tables_;
};

// Straightforward per-pixel evaluation of the definition, in double. Slow;
// the reference the fast path is tested against.
std::vector<double> ZernikeMagnitudesReference(std::span<const float> image,
                                               int width);

}  // namespace radish

#endif  // RADISH_DESCRIPTOR_MOMENTS_ZERNIKE_H_
