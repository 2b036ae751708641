// Writers for every input format, for tests that generate their own files.
// Vertex coordinates are written with full precision (%.17g; binary formats
// store float32, so tests compare at float precision).
#ifndef RADISH_TESTS_TESTING_MESH_WRITERS_H_
#define RADISH_TESTS_TESTING_MESH_WRITERS_H_

#include <array>
#include <string>
#include <vector>

#include "services/extractor/descriptor/mesh/mesh.h"

namespace radish::testing {

std::string WriteObj(const Mesh& mesh);
std::string WriteOff(const Mesh& mesh);
std::string WritePlyAscii(const Mesh& mesh);
std::string WritePlyBinary(const Mesh& mesh);  // little-endian, float32 coords
// PLY of a chosen layout: the format ("ascii", "binary_little_endian",
// "binary_big_endian") and the type names of the coordinates, the face
// list's count and its indices (any of the PLY names: "float", "int32", ...).
// Values are converted to those types (coordinates of an integer type are
// rounded); ASCII floating-point values are written with full precision.
struct PlyLayout {
  std::string format = "binary_little_endian";
  std::string coordinate_type = "float";
  std::string count_type = "uchar";
  std::string index_type = "int";
};
std::string WritePly(const Mesh& mesh, const PlyLayout& layout);
std::string WriteStlAscii(const Mesh& mesh);
std::string WriteStlBinary(const Mesh& mesh);  // float32 coords
// COLLADA 1.4.1: one geometry of triangles in one node (read through assimp).
std::string WriteDae(const Mesh& mesh);

// glTF 2.0 (mesh_writers.cc): a scene of meshes and nodes, written with
// one buffer of float32 positions and uint32 indices.
struct GltfMesh {
  Mesh mesh;
  int mode = 4;         // TRIANGLES; 0 POINTS, 1 LINES, 5 strip, 6 fan
  bool indexed = true;  // false: no indices accessor (positions in order)
};
struct GltfNode {
  int mesh = -1;
  std::vector<int> children;
  std::vector<double> translation;  // 3 or none
  std::vector<double> rotation;     // quaternion x, y, z, w, or none
  std::vector<double> scale;        // 3 or none
  std::vector<double> matrix;       // 16, column-major, or none
};
struct GltfScene {
  std::vector<GltfMesh> meshes;
  std::vector<GltfNode> nodes;
  std::vector<int> roots;  // scene 0's nodes
};
// The buffer's bytes (positions of every mesh, then indices), and the JSON
// with the buffer as `uri` ("" for a GLB's BIN chunk; WriteGltfDataUri
// passes a data: URI).
std::string GltfBufferOf(const GltfScene& scene);
std::string GltfJson(const GltfScene& scene, const std::string& uri);
// A .glb: header, JSON chunk, BIN chunk.
std::string WriteGlb(const GltfScene& scene);
// The GLB container of `json` and `bin` (each padded to 4 bytes).
std::string GlbOf(std::string json, std::string bin);
// A .gltf whose buffer is a base64 data: URI.
std::string WriteGltfDataUri(const GltfScene& scene);
// A .gltf naming `bin_uri`; the bytes that file must hold go to *bin.
std::string WriteGltfExternal(const GltfScene& scene,
                              const std::string& bin_uri, std::string* bin);
// One mesh under one node with no transform.
GltfScene OneMeshScene(const Mesh& mesh);

// Rounds every coordinate to float32 (what the binary formats can carry).
Mesh RoundToFloat(Mesh mesh);

}  // namespace radish::testing

#endif  // RADISH_TESTS_TESTING_MESH_WRITERS_H_
