// Local centres and per-vertex gray values (spec §1.5).
//
// The grid N must be >= 1; for N < 1 there is no centre: LocalCentres and
// VertexGray return empty vectors and DistanceToNearestCentre returns
// infinity. Thread-safe (pure functions).
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_GEOMETRY_LOCAL_CENTRES_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_GEOMETRY_LOCAL_CENTRES_H_

#include <vector>

#include "services/extractor/descriptor/mesh/mesh.h"
#include "services/extractor/descriptor/record/vec3.h"

namespace radish {

// Centres of the N x N x N grid of cubes over [-1, 1]^3: (2i - N - 1)/N,
// i = 1..N, on each axis. Ordered x outer, then y, then z inner: centre
// (i, j, k) (0-based) is element (i * N + j) * N + k.
std::vector<Vec3> LocalCentres(int grid);

// Distance from p to the nearest local centre of the grid (O(1): per-axis
// rounding, since the centres form a regular grid; points outside [-1, 1]^3
// use the nearest centre all the same).
double DistanceToNearestCentre(const Vec3& p, int grid);

// Largest DistanceToNearestCentre inside [-1, 1]^3: sqrt(3)/N.
double MaxDistanceToNearestCentre(int grid);

// g(v) = o + (1 - o) * d(v) / d_max with d_max = sqrt(3)/N, for every vertex
// of the mesh (unreferenced ones too; they are never drawn). Vertices in
// [-1, 1]^3 get values in [o, 1].
std::vector<float> VertexGray(const Mesh& mesh, int grid, double gray_offset);

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_GEOMETRY_LOCAL_CENTRES_H_
