// Writers for the formats radish reads through assimp (assimp_reader.h) and
// that mesh_writers.h does not cover: FBX 7.4 ASCII, 3DS (binary chunks),
// DirectX .x text, DXF ASCII and 3MF, for tests and benchmarks that generate
// their own files. Each writes polygons as given (no triangulation) and, where
// the format has one, a node transform, so tests can check what assimp applies.
// Coordinates are written with %.9g (float32 exactly, what assimp keeps);
// 3DS stores float32.
#ifndef RADISH_TESTS_TESTING_ASSIMP_FORMAT_WRITERS_H_
#define RADISH_TESTS_TESTING_ASSIMP_FORMAT_WRITERS_H_

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "services/extractor/descriptor/mesh/mesh.h"

namespace radish::testing {

// Faces of three or more corners, as a file lists them.
struct PolygonMesh {
  std::vector<Vec3> vertices;
  std::vector<std::vector<uint32_t>> faces;
};
PolygonMesh PolygonsOf(const Mesh& mesh);

// p -> scale * p + translation, per axis.
struct ScaleTranslate {
  Vec3 scale{1, 1, 1};
  Vec3 translation{0, 0, 0};
};

// An FBX Model's transform: Lcl Translation, Lcl Rotation (degrees about x,
// then y, then z: FBX's default order) and Lcl Scaling.
struct FbxModel {
  ScaleTranslate transform;
  Vec3 rotation_degrees{0, 0, 0};
};

// A chain of Models, each the child of the one before (the first under the
// scene's root), the last holding one Mesh Geometry: Vertices and
// PolygonVertexIndex, a polygon's last index written as -(i + 1).
std::string WriteFbxAscii(const PolygonMesh& mesh,
                          const std::vector<FbxModel>& chain);
// One Model with `node` as its translation and scaling.
std::string WriteFbxAscii(const PolygonMesh& mesh,
                          const ScaleTranslate& node = {});

// MAIN3DS > EDIT3DS > EDIT_OBJECT > OBJ_TRIMESH > vertices, faces. 3DS
// counts in uint16 and has only triangles: polygons are fan-triangulated and
// a mesh over 65535 vertices or faces is split into several objects. With
// `mesh_matrix`, each trimesh also has a MESH_MATRIX chunk (0x4160, the
// object's local frame; its vertices stay in world coordinates, as 3DS has).
std::string Write3ds(const PolygonMesh& mesh,
                     const ScaleTranslate* mesh_matrix = nullptr);

// `xof 0303txt 0032`: one Frame whose FrameTransformMatrix is the transform
// (Direct3D's row-vector layout, translation in the last row) holding one
// Mesh of the vertices and faces.
std::string WriteDirectX(const PolygonMesh& mesh,
                         const ScaleTranslate& frame = {});

// ENTITIES of one 3DFACE per face (a triangle repeats its third corner;
// faces over 4 corners are fan-triangulated) and one LINE per entry of
// `lines`.
std::string WriteDxf(const PolygonMesh& mesh,
                     const std::vector<std::array<Vec3, 2>>& lines = {});

// A zip of `files` (name, bytes), stored without compression or deflated
// (zlib), as 3MF packages are.
std::string StoredZip(
    const std::vector<std::pair<std::string, std::string>>& files);
std::string DeflatedZip(
    const std::vector<std::pair<std::string, std::string>>& files);

// A 3MF package (content types, relationships, 3D/3dmodel.model) of one
// object, its polygons fan-triangulated, placed by one build item whose
// transform is `item`; a DeflatedZip when `deflate`, else a StoredZip.
std::string Write3mf(const PolygonMesh& mesh, const ScaleTranslate& item = {},
                     bool deflate = false);

}  // namespace radish::testing

#endif  // RADISH_TESTS_TESTING_ASSIMP_FORMAT_WRITERS_H_
