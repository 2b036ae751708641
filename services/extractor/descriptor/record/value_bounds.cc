#include "services/extractor/descriptor/record/value_bounds.h"

#include <cmath>
#include <numbers>

#include "services/extractor/descriptor/record/zernike_layout.h"

namespace radish {

absl::StatusOr<RecordValueBounds> HybridValueBounds(
    const DescriptorParams& params) {
  if (absl::Status s = ValidateParams(params); !s.ok()) return s;
  const double loosen = 1 + kValueBoundSlack;
  auto finish = [&](double bound, bool root) {
    return static_cast<float>((root ? std::sqrt(bound) : bound) * loosen);
  };
  RecordValueBounds out;
  const int frames = params.frame_count();
  out.global_max.assign(
      static_cast<size_t>(frames) * params.frame_global_size(),
      finish(1.0, params.sqrt_values));
  for (int s = 0; s < params.harmonic_shells; ++s) {
    for (int l = 0; l < params.harmonic_bands; ++l) {
      out.global_max.push_back(
          finish(std::sqrt((2 * l + 1) / (4 * std::numbers::pi)) *
                     params.harmonic_scale,
                 false));
    }
  }
  // One view's 36 moments, ordered by n then m (ZernikeIndex).
  std::vector<float> view(kZernikeCount);
  for (int n = 0; n <= kZernikeOrder; ++n) {
    for (int m = n % 2; m <= n; m += 2) {
      view[ZernikeIndex(n, m)] = finish(n + 1, params.sqrt_values);
    }
  }
  const int views = frames * params.views;
  out.local_max.reserve(static_cast<size_t>(views) * kZernikeCount);
  for (int v = 0; v < views; ++v) {
    out.local_max.insert(out.local_max.end(), view.begin(), view.end());
  }
  return out;
}

}  // namespace radish
