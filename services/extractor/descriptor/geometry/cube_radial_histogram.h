// The global radial distance G over a cube map instead of spec's
// (phi, theta) bins: the direction sphere is split into the 6 faces of the
// cube [-1, 1]^3, each into cells x cells squares of its face plane, and a
// cell holds the area-weighted mean distance of the triangle centroids seen
// through it (spec §1.4's value, zero-area triangles weighing nothing, an
// empty cell 0).
//
// Why: a signed permutation of the axes (the cube group that PCA leaves
// ambiguous, poses.h) maps cube-map cells onto cube-map cells, so the G of a
// posed mesh is a permutation of the canonical G (CubeCellPermutation), and
// the index can try every pose of a stored record without the mesh.
//
// The cells and their layout: record/cube_cells.h.
//
// Thread-safe (pure functions). O(triangles).
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_GEOMETRY_CUBE_RADIAL_HISTOGRAM_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_GEOMETRY_CUBE_RADIAL_HISTOGRAM_H_

#include <vector>

#include "services/extractor/descriptor/mesh/mesh.h"
#include "services/extractor/descriptor/record/cube_cells.h"

namespace radish {

// 6 * cells * cells values; empty unless 1 <= cells <= kMaxCubeCells.
std::vector<float> CubeRadialHistogram(const Mesh& mesh, int cells);

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_GEOMETRY_CUBE_RADIAL_HISTOGRAM_H_
