// The range of every value of a hybrid record, from the computation that
// makes it, so that a store can refuse records no extractor produces (one
// stored value of 3e38 would otherwise set M_g and flatten every global
// distance). Every value is >= 0; the largest one of each entry is:
//   G (spec's bins or the cube map): a mean distance of triangle centroids
//     from the centre of the unit enclosing ball: 1;
//   harmonic energy of band l (geometry/harmonic_shells.h): the samples'
//     weights add up to the area the energies are divided by, and
//     sqrt(sum_m |Y_lm|^2) = sqrt((2l + 1) / (4 pi)), times harmonic_scale;
//   L, Zernike |A_nm| (moments/zernike.h) of gray values in [0, 1]:
//     (n + 1) / pi times the disc's area pi, since |V_nm| <= 1: n + 1;
// sqrt_values takes the square root of G's and L's (not of the harmonic
// energies, appended after it). Each bound is loosened by kValueBoundSlack
// for rounding and the pixels' approximation of the disc.
//
// Thread-safe (pure functions).
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RECORD_VALUE_BOUNDS_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RECORD_VALUE_BOUNDS_H_

#include <vector>

#include "absl/status/statusor.h"
#include "services/extractor/descriptor/record/descriptor.h"

namespace radish {

// Relative: a bound b is applied as b * (1 + kValueBoundSlack).
inline constexpr double kValueBoundSlack = 0.05;

// The largest value of each entry of G and of L (already loosened).
struct RecordValueBounds {
  std::vector<float> global_max;  // params.global_size() values
  std::vector<float> local_max;   // params.local_size() values
};

// InvalidArgumentError for params ValidateParams refuses.
absl::StatusOr<RecordValueBounds> HybridValueBounds(
    const DescriptorParams& params);

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RECORD_VALUE_BOUNDS_H_
