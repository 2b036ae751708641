// spec §1.4's bin value, shared by the (phi, theta) histogram
// (radial_histogram.h) and the cube map (cube_radial_histogram.h): per bin,
// the area-weighted mean distance of triangle centroids from the origin.
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_GEOMETRY_CENTROID_DISTANCES_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_GEOMETRY_CENTROID_DISTANCES_H_

#include <cstddef>
#include <vector>

#include "services/extractor/descriptor/mesh/mesh.h"
#include "services/extractor/descriptor/record/vec3.h"

namespace radish {

// A centroid nearer the origin than this has no direction (spec §1.4): bin 0.
inline constexpr double kOriginRadius = 1e-12;

// Σ ‖c‖ a / Σ a over the triangles of area a > 0 whose centroid c falls into
// each of `bins` bins, 0 for a bin with no area. bin_of(c) gives the bin of a
// centroid at least kOriginRadius from the origin (in [0, bins)).
template <typename BinOf>
std::vector<float> MeanCentroidDistances(const Mesh& mesh, size_t bins,
                                         BinOf bin_of) {
  std::vector<double> weighted(bins, 0.0), area(bins, 0.0);
  for (const Triangle& t : mesh.triangles) {
    const Vec3& p = mesh.vertices[t[0]];
    const Vec3& q = mesh.vertices[t[1]];
    const Vec3& r = mesh.vertices[t[2]];
    // Same expression as TriangleArea(), inlined: this loop is the hot path.
    const double a = 0.5 * Norm(Cross(q - p, r - p));
    if (!(a > 0)) continue;
    const Vec3 c = {(p.x + q.x + r.x) / 3, (p.y + q.y + r.y) / 3,
                    (p.z + q.z + r.z) / 3};
    const double distance = Norm(c);
    const size_t bin = distance < kOriginRadius ? 0 : bin_of(c);
    weighted[bin] += distance * a;
    area[bin] += a;
  }
  std::vector<float> g(bins, 0.0f);
  for (size_t i = 0; i < bins; ++i) {
    if (area[i] > 0) g[i] = static_cast<float>(weighted[i] / area[i]);
  }
  return g;
}

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_GEOMETRY_CENTROID_DISTANCES_H_
