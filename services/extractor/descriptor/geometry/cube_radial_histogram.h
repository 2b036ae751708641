// The global radial distance G over a cube map instead of SPEC's
// (phi, theta) bins: the direction sphere is split into the 6 faces of the
// cube [-1, 1]^3, each into cells x cells squares of its face plane, and a
// cell holds the area-weighted mean distance of the triangle centroids seen
// through it (SPEC §1.4's value, zero-area triangles weighing nothing, an
// empty cell 0).
//
// Why: a signed permutation of the axes (the cube group that PCA leaves
// ambiguous, poses.h) maps cube-map cells onto cube-map cells, so the G of a
// posed mesh is a permutation of the canonical G (CubeCellPermutation), and
// the index can try every pose of a stored record without the mesh.
//
// Layout: face f = 2 a + (s < 0) for the dominant axis a (x, y, z) and its
// sign s; inside a face, row i over the lower of the two other axes, column j
// over the higher, each floor((t + 1) / 2 * cells) of t = coordinate /
// |dominant coordinate| in [-1, 1] (t = 1 in the last cell). A centroid at the
// origin goes to cell 0; a direction on a face boundary (two equal largest
// |u_a|) goes to the lowest such axis, so exact permutation holds off those
// boundaries only.
//
// Thread-safe (pure functions). O(triangles).
#ifndef RADISH_DESCRIPTOR_GEOMETRY_CUBE_RADIAL_HISTOGRAM_H_
#define RADISH_DESCRIPTOR_GEOMETRY_CUBE_RADIAL_HISTOGRAM_H_

#include <vector>

#include "services/extractor/descriptor/geometry/vec3.h"
#include "services/extractor/descriptor/mesh/mesh.h"

namespace radish {

inline constexpr int kMaxCubeCells = 16;

// 6 * cells * cells values; empty unless 1 <= cells <= kMaxCubeCells.
std::vector<float> CubeRadialHistogram(const Mesh& mesh, int cells);

// The cell of direction u (any length > 0) in the layout above.
int CubeCellOf(const Vec3& u, int cells);

// For the pose R (a signed permutation matrix): out[c] = the cell of the
// canonical histogram that cell c of the histogram of R * mesh shows, i.e.
// G_posed[c] = G[out[c]]. Empty when R is not a signed permutation.
std::vector<int> CubeCellPermutation(const Mat3& pose, int cells);

}  // namespace radish

#endif  // RADISH_DESCRIPTOR_GEOMETRY_CUBE_RADIAL_HISTOGRAM_H_
