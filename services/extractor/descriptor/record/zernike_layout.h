// Where each Zernike moment of a view sits in L (spec §1.6): n = 0..10,
// m = 0..n with n - m even, ordered by n, then m. moments/zernike.h computes
// the values.
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RECORD_ZERNIKE_LAYOUT_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RECORD_ZERNIKE_LAYOUT_H_

namespace radish {

inline constexpr int kZernikeOrder = 10;
inline constexpr int kZernikeCount = 36;

// Position of (n, m) in the output: ordered by n, then m. Requires
// 0 <= m <= n <= kZernikeOrder and n - m even.
constexpr int ZernikeIndex(int n, int m) {
  int index = 0;
  for (int k = 0; k < n; ++k) index += k / 2 + 1;
  return index + m / 2;
}

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RECORD_ZERNIKE_LAYOUT_H_
