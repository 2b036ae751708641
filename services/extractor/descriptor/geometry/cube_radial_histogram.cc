#include "services/extractor/descriptor/geometry/cube_radial_histogram.h"

#include <algorithm>
#include <cmath>

#include "services/extractor/descriptor/geometry/centroid_distances.h"

namespace radish {

std::vector<float> CubeRadialHistogram(const Mesh& mesh, int cells) {
  if (cells < 1 || cells > kMaxCubeCells) return {};
  return MeanCentroidDistances(
      mesh, 6 * static_cast<size_t>(cells) * cells,
      [cells](const Vec3& c) { return CubeCellOf(c, cells); });
}

}  // namespace radish
