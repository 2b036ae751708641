// A triangle soup: the only mesh type the descriptor pipeline sees.
// Faces are kept exactly as the file lists them (polygons fan-triangulated); no
// half-edge structure, so non-manifold, duplicated and inconsistently oriented
// faces all survive. Vertices that no triangle references are kept in
// `vertices` but ignored by every computation (see ReferencedVertices()).
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_MESH_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_MESH_H_

#include <array>
#include <cstdint>
#include <vector>

#include "services/extractor/descriptor/record/vec3.h"

namespace radish {

using Triangle = std::array<uint32_t, 3>;

struct Mesh {
  std::vector<Vec3> vertices;
  std::vector<Triangle> triangles;
  // Faces of the file before triangulation (a k-gon counts once).
  uint64_t source_faces = 0;
};

// Indices of the vertices that at least one triangle references, ascending.
std::vector<uint32_t> ReferencedVertices(const Mesh& mesh);

// Applies p -> scale * (p - center) to every vertex.
void TranslateAndScale(const Vec3& center, double scale, Mesh& mesh);

// Applies p -> rotation * p to every vertex.
void Rotate(const Mat3& rotation, Mesh& mesh);

// Area of triangle t of the mesh.
double TriangleArea(const Mesh& mesh, const Triangle& t);

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_MESH_H_
