// Writers for every input format, for tests that generate their own files.
// Vertex coordinates are written with full precision (%.17g; binary formats
// store float32, so tests compare at float precision).
#ifndef RADISH_TESTS_TESTING_MESH_WRITERS_H_
#define RADISH_TESTS_TESTING_MESH_WRITERS_H_

#include <string>

#include "services/extractor/descriptor/mesh/mesh.h"

namespace radish::testing {

std::string WriteObj(const Mesh& mesh);
std::string WriteOff(const Mesh& mesh);
std::string WritePlyAscii(const Mesh& mesh);
std::string WritePlyBinary(const Mesh& mesh);  // little-endian, float32 coords
std::string WriteStlAscii(const Mesh& mesh);
std::string WriteStlBinary(const Mesh& mesh);  // float32 coords

// Rounds every coordinate to float32 (what the binary formats can carry).
Mesh RoundToFloat(Mesh mesh);

}  // namespace radish::testing

#endif  // RADISH_TESTS_TESTING_MESH_WRITERS_H_
