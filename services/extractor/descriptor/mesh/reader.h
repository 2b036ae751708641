// Reads a mesh from bytes or a file into radish's triangle soup.
//
// The format comes from ReadOptions::format_hint, else the file name's
// extension, else the content (sniffing); FormatDecision says which rule chose.
// Parsing goes through OpenMesh's IO layer into an importer of radish's own, so
// every face of the file is kept (OpenMesh's half-edge mesh would drop
// "complex edge" faces). SPEC §1.1's checks run right after the read; every
// failure is InvalidArgumentError with a reason a person can act on.
// Thread-safe: no shared mutable state.
#ifndef RADISH_DESCRIPTOR_MESH_READER_H_
#define RADISH_DESCRIPTOR_MESH_READER_H_

#include <cstdint>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"
#include "services/extractor/descriptor/mesh/mesh.h"

namespace radish {

enum class MeshFormat { kUnknown, kOff, kObj, kPly, kStl };

// "off", "obj", "ply", "stl"; "" for kUnknown.
std::string_view MeshFormatName(MeshFormat format);
// Parses "off", ".OFF", "obj", ... (case-insensitive); kUnknown otherwise.
MeshFormat MeshFormatFromName(std::string_view name);

struct MeshLimits {
  uint64_t max_bytes = 256ull << 20;  // SPEC §1.1: 256 MiB
  uint64_t max_faces = 5'000'000;     // SPEC §1.1, counted after triangulation
};

struct ReadOptions {
  std::string format_hint;  // "off", "obj", "ply", "stl" or empty
  std::string filename;     // used for the extension when there is no hint
  MeshLimits limits;
};

// Reads and validates. Errors: InvalidArgumentError for anything wrong with
// the data (unknown format, unparsable or truncated, wrong counts, no faces,
// index out of range, NaN/Inf coordinates, all referenced vertices equal,
// over a limit).
absl::StatusOr<Mesh> ReadMesh(std::string_view bytes, const ReadOptions& options);

// Reads the file (refusing one over limits.max_bytes before loading it), then
// ReadMesh with options.filename set to `path` when it is empty.
// NotFoundError when the file does not exist.
absl::StatusOr<Mesh> ReadMeshFile(const std::string& path, ReadOptions options = {});

// Runs SPEC §1.1's checks on an already built mesh (used by ReadMesh and by
// callers that build meshes in memory).
absl::Status ValidateMesh(const Mesh& mesh, const MeshLimits& limits);

}  // namespace radish

#endif  // RADISH_DESCRIPTOR_MESH_READER_H_
