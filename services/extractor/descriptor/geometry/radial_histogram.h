// Global radial distance G (SPEC §1.4): per (phi, theta) bin, the
// area-weighted mean distance of triangle centroids from the origin.
#ifndef RADISH_DESCRIPTOR_GEOMETRY_RADIAL_HISTOGRAM_H_
#define RADISH_DESCRIPTOR_GEOMETRY_RADIAL_HISTOGRAM_H_

#include <vector>

#include "services/extractor/descriptor/mesh/mesh.h"

namespace radish {

// Row-major (phi outer, theta inner): (180/bin) * (360/bin) values.
// bin_degrees must divide 180.
std::vector<float> GlobalRadialHistogram(const Mesh& mesh, double bin_degrees);

}  // namespace radish

#endif  // RADISH_DESCRIPTOR_GEOMETRY_RADIAL_HISTOGRAM_H_
