// The cube-map cells of G when DescriptorParams::cube_cells > 0
// (geometry/cube_radial_histogram.h fills them from a mesh).
//
// Layout: face f = 2 a + (s < 0) for the dominant axis a (x, y, z) and its
// sign s; inside a face, row i over the lower of the two other axes, column j
// over the higher, each floor((t + 1) / 2 * cells) of t = coordinate /
// |dominant coordinate| in [-1, 1] (t = 1 in the last cell). A centroid at the
// origin goes to cell 0; a direction on a face boundary (two equal largest
// |u_a|) goes to the lowest such axis, so exact permutation holds off those
// boundaries only.
//
// Thread-safe (pure functions).
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RECORD_CUBE_CELLS_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RECORD_CUBE_CELLS_H_

#include <vector>

#include "services/extractor/descriptor/record/vec3.h"

namespace radish {

inline constexpr int kMaxCubeCells = 16;

// The cell of direction u (any length > 0) in the layout above.
int CubeCellOf(const Vec3& u, int cells);

// For the pose R (a signed permutation matrix): out[c] = the cell of the
// canonical histogram that cell c of the histogram of R * mesh shows, i.e.
// G_posed[c] = G[out[c]]. Empty when R is not a signed permutation.
std::vector<int> CubeCellPermutation(const Mat3& pose, int cells);

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RECORD_CUBE_CELLS_H_
