// Global radial distance G (spec §1.4): per (phi, theta) bin, the
// area-weighted mean distance of triangle centroids from the origin.
//
// For triangle k with centroid c and area a: phi = angle between c and +y in
// [0, 180], theta = atan2(c.z, c.x) taken into [0, 360), bin (floor(phi/Δ),
// floor(theta/Δ)), phi = 180 in the last row, and a centroid with
// ‖c‖ < 1e-12 in bin (0, 0). G(i, j) = Σ ‖c‖ a / Σ a over the bin, 0 for a bin
// with no area (zero-area triangles weigh nothing).
//
// Bin edges: a direction whose angle is exactly a multiple of 45° (on an axis
// or a diagonal, the only edges a double direction can hit exactly) lands in
// the bin that starts there, and one short of an edge stays below it: the
// 45° sector is decided by exact comparisons and atan2 only gives the offset
// within it (so "just below 360" is the last column, not column 0). A centroid
// on the y axis has theta = 0. phi = 45° and 135° compare the rounded
// ‖(c.x, c.z)‖ with |c.y|, so they are exact where that norm is.
//
// Thread-safe (pure functions). O(triangles), two atan2 per triangle.
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_GEOMETRY_RADIAL_HISTOGRAM_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_GEOMETRY_RADIAL_HISTOGRAM_H_

#include <vector>

#include "services/extractor/descriptor/mesh/mesh.h"

namespace radish {

// True when bin_degrees is positive and divides 180 (15, 30, 45, ...).
bool IsValidBinDegrees(double bin_degrees);

// Row-major (phi outer, theta inner): (180/bin) * (360/bin) values.
// bin_degrees must divide 180; otherwise the result is empty.
std::vector<float> GlobalRadialHistogram(const Mesh& mesh, double bin_degrees);

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_GEOMETRY_RADIAL_HISTOGRAM_H_
