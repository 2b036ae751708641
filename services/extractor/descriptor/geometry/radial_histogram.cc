#include "services/extractor/descriptor/geometry/radial_histogram.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "services/extractor/descriptor/geometry/centroid_distances.h"

namespace radish {
namespace {

constexpr double kDegreesPerRadian = 180 / std::numbers::pi;

// The largest double below 45.
constexpr double kBelow45 = 45 - 0x1p-47;

// The largest double below 45 * (k + 1), the end of octant k.
double OctantLimit(int k) {
  static const std::array<double, 8> kLimits = [] {
    std::array<double, 8> limits;
    for (int i = 0; i < 8; ++i) limits[i] = std::nextafter(45.0 * (i + 1), 0.0);
    return limits;
  }();
  return kLimits[k];
}

// Degrees of the direction (u, w), counter-clockwise from +u towards +w, in
// [0, 360); (0, 0) gives 0. Quadrant, octant and "exactly on a diagonal" come
// from exact comparisons; atan2 only supplies the offset inside the octant,
// clamped so that rounding never carries it onto the next octant's start.
double DirectionDegrees(double u, double w) {
  u += 0.0;  // -0 -> +0: one convention for directions on the axes.
  w += 0.0;
  if (u == 0 && w == 0) return 0;
  // Rotate by a multiple of 90° onto (a, b) with a > 0, b >= 0.
  int quadrant = 0;
  double a = u, b = w;
  if (u <= 0 && w > 0) {
    quadrant = 1;
    a = w;
    b = -u;
  } else if (u < 0 && w <= 0) {
    quadrant = 2;
    a = -u;
    b = -w;
  } else if (u >= 0 && w < 0) {
    quadrant = 3;
    a = -w;
    b = u;
  }
  int octant = 2 * quadrant;
  double offset;
  if (b < a) {
    offset = std::min(kDegreesPerRadian * std::atan2(b, a), kBelow45);
  } else {
    ++octant;
    offset =
        b == a ? 0
               : std::min(45 - kDegreesPerRadian * std::atan2(a, b), kBelow45);
  }
  return std::min(45.0 * octant + offset, OctantLimit(octant));
}

// floor(degrees / bin) without the division's rounding, clamped to the grid.
int BinIndex(double degrees, double bin, int count) {
  int i = static_cast<int>(degrees / bin);
  if (i * bin > degrees) {
    --i;
  } else if ((i + 1) * bin <= degrees) {
    ++i;
  }
  return std::clamp(i, 0, count - 1);
}

}  // namespace

bool IsValidBinDegrees(double bin_degrees) {
  if (!(bin_degrees > 0 && bin_degrees <= 180)) return false;
  const double rows = std::round(180 / bin_degrees);
  return std::abs(rows * bin_degrees - 180) <= 1e-9;
}

std::vector<float> GlobalRadialHistogram(const Mesh& mesh, double bin_degrees) {
  if (!IsValidBinDegrees(bin_degrees)) return {};
  const int rows = static_cast<int>(std::round(180 / bin_degrees));
  const int cols = 2 * rows;
  return MeanCentroidDistances(mesh, rows * cols, [&](const Vec3& c) {
    const double phi = DirectionDegrees(c.y, std::sqrt(c.x * c.x + c.z * c.z));
    const double theta = DirectionDegrees(c.x, c.z);
    return BinIndex(phi, bin_degrees, rows) * cols +
           BinIndex(theta, bin_degrees, cols);
  });
}

}  // namespace radish
