// Uniform random points on a mesh's surface, for the baseline descriptors
// (D2 and the shape histograms): a triangle is picked with probability
// proportional to its area (binary search in a cumulative area table), then a
// point uniform in it, p = (1 - √r1) a + √r1 (1 - r2) b + √r1 r2 c (Osada et
// al., "Shape distributions", §4.1). Zero-area triangles are never picked.
//
// Deterministic on every host: the caller's std::mt19937_64 (a sequence the
// C++ standard fixes) drives it, and its 64-bit outputs become doubles in
// [0, 1) by taking the top 53 bits, not through std::uniform_real_distribution
// (whose algorithm each standard library chooses).
//
// A sampler keeps a pointer to the mesh, which must outlive it and not change.
// Sample() is const: threads may share a sampler, each with its own engine.
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_BASELINES_SURFACE_SAMPLER_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_BASELINES_SURFACE_SAMPLER_H_

#include <cstdint>
#include <random>
#include <vector>

#include "absl/status/statusor.h"
#include "services/extractor/descriptor/record/vec3.h"
#include "services/extractor/descriptor/mesh/mesh.h"

namespace radish {

// The fixed seed of every baseline descriptor: the same mesh always gives the
// same samples, whatever was described before it.
inline constexpr uint64_t kBaselineSeed = 0x5eed0fba5e11e5ull;

// A double in [0, 1) from the top 53 bits of one engine output.
inline double UnitUniform(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

class SurfaceSampler {
 public:
  // InvalidArgumentError when the mesh has no triangle or its total area is
  // zero (or not finite). Indices must be in range (ValidateMesh).
  static absl::StatusOr<SurfaceSampler> Create(const Mesh& mesh);

  // One point uniform on the surface; consumes three engine outputs.
  Vec3 Sample(std::mt19937_64& rng) const;

  double total_area() const { return cumulative_.back(); }

 private:
  SurfaceSampler(const Mesh* mesh, std::vector<double> cumulative,
                 size_t last_positive);

  const Mesh* mesh_;
  std::vector<double> cumulative_;  // cumulative_[t] = area of triangles 0..t
  size_t last_positive_;            // the last triangle with positive area
};

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_BASELINES_SURFACE_SAMPLER_H_
