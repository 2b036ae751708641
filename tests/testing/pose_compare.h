// Comparisons the pose tests share: matrices of the cube group found by
// exact equality, and records compared by their relative L1 difference.
#ifndef RADISH_TESTS_TESTING_POSE_COMPARE_H_
#define RADISH_TESTS_TESTING_POSE_COMPARE_H_

#include <cmath>
#include <cstddef>
#include <vector>

#include "services/extractor/descriptor/record/vec3.h"

namespace radish::testing {

inline bool Equal(const Mat3& a, const Mat3& b) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      if (a.m[r][c] != b.m[r][c]) return false;
  return true;
}

// Index of m in group, or -1.
inline int Find(const std::vector<Mat3>& group, const Mat3& m) {
  for (size_t i = 0; i < group.size(); ++i)
    if (Equal(group[i], m)) return static_cast<int>(i);
  return -1;
}

// sum |a - b| / sum |b| (the plain sum when b is all zero).
inline double RelativeL1(const std::vector<float>& a,
                         const std::vector<float>& b) {
  double diff = 0, norm = 0;
  for (size_t k = 0; k < a.size(); ++k) {
    diff += std::fabs(double(a[k]) - b[k]);
    norm += std::fabs(double(b[k]));
  }
  return norm > 0 ? diff / norm : diff;
}

}  // namespace radish::testing

#endif  // RADISH_TESTS_TESTING_POSE_COMPARE_H_
