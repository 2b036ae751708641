#include "services/extractor/descriptor/mesh/mesh.h"

namespace radish {

std::vector<uint32_t> ReferencedVertices(const Mesh& mesh) {
  std::vector<bool> used(mesh.vertices.size(), false);
  for (const Triangle& t : mesh.triangles)
    for (uint32_t v : t) used[v] = true;
  std::vector<uint32_t> out;
  for (uint32_t i = 0; i < used.size(); ++i)
    if (used[i]) out.push_back(i);
  return out;
}

void TranslateAndScale(const Vec3& center, double scale, Mesh& mesh) {
  for (Vec3& p : mesh.vertices) p = scale * (p - center);
}

void Rotate(const Mat3& rotation, Mesh& mesh) {
  for (Vec3& p : mesh.vertices) p = rotation * p;
}

double TriangleArea(const Mesh& mesh, const Triangle& t) {
  const Vec3& a = mesh.vertices[t[0]];
  return 0.5 * Norm(Cross(mesh.vertices[t[1]] - a, mesh.vertices[t[2]] - a));
}

}  // namespace radish
