// Meshes made in memory for tests: analytic shapes whose descriptors are known.
#ifndef RADISH_TESTS_TESTING_MESH_FACTORY_H_
#define RADISH_TESTS_TESTING_MESH_FACTORY_H_

#include <cstdint>

#include "services/extractor/descriptor/mesh/mesh.h"

namespace radish::testing {

// Icosphere of radius `radius` at `center`: 20 * 4^subdivisions triangles,
// every vertex exactly on the sphere.
Mesh Icosphere(int subdivisions, double radius = 1.0, Vec3 center = {});

// Axis-aligned box with the given half extents, 12 triangles.
Mesh Box(Vec3 half_extents, Vec3 center = {});

// Torus around +z, `major` x `minor` segments.
Mesh Torus(double major_radius, double minor_radius, int major_segments,
           int minor_segments);

// A deterministic asymmetric shape (a lumpy sphere with an arm) for
// invariance tests: no symmetry, distinct principal axes.
Mesh AsymmetricBlob(int subdivisions = 3);

// Random rotation, uniform on SO(3), from a seed.
Mat3 RandomRotation(uint64_t seed);

}  // namespace radish::testing

#endif  // RADISH_TESTS_TESTING_MESH_FACTORY_H_
