// Reads a mesh from bytes or a file into radish's triangle soup.
//
// One format table (reader.cc) picks the reader: ReadOptions::format_hint,
// else the file name's extension, else the content (sniff.h); DecideMeshFormat
// says which rule chose, and every error message names format and rule.
// OBJ, OFF, PLY and STL have readers of radish's own (obj_reader.h,
// off_reader.h, ply_reader.h, stl_reader.h) because OpenMesh's drop faces,
// misread or refuse what users write, and are slower; they keep every face
// of the file (no half-edge mesh); text coordinates are read as double.
// glTF 2.0 (.gltf, .glb) is read with tinygltf (gltf_reader.h): the scene is
// flattened, every node's transform applied. A .gltf may name external
// buffers; they are read through ReadOptions::resolve_resource, which
// ReadMeshFile sets to the file's folder (ResolveInFolder).
// COLLADA (.dae), 3MF, FBX, 3DS, DirectX .x and DXF go through assimp
// (assimp_reader.h), flattened the same way; they are chosen by hint or
// extension only.
// spec §1.1's checks (ValidateMesh) run right after the read. Every failure
// caused by the data is InvalidArgumentError with a reason a person can act
// on, prefixed with the file name (or "mesh"), the format and the rule.
// Thread-safe: nothing is shared. Readers may log a warning (spdlog) for data
// they ignore.
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_READER_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_READER_H_

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"
#include "services/extractor/descriptor/mesh/mesh.h"

namespace radish {

enum class MeshFormat {
  kUnknown,
  kOff,
  kObj,
  kPly,
  kStl,
  kGltf,
  kGlb,
  // Through assimp (assimp_reader.h).
  kDae,
  k3mf,
  kFbx,
  k3ds,
  kX,
  kDxf,
};

// "off", "obj", "ply", "stl", "gltf", "glb", "dae", "3mf", "fbx", "3ds",
// "x", "dxf"; "" for kUnknown.
std::string_view MeshFormatName(MeshFormat format);
// Parses "off", ".OFF", "obj", ... (case-insensitive); kUnknown otherwise.
MeshFormat MeshFormatFromName(std::string_view name);

struct MeshLimits {
  uint64_t max_bytes = 256ull << 20;  // spec §1.1: 256 MiB
  uint64_t max_faces = 5'000'000;     // spec §1.1, counted after triangulation
};

// Returns the bytes of a resource a mesh file names (a glTF buffer's URI).
// `uri` is percent-decoded and already checked to stay inside the mesh
// file's folder: relative, no ".." segment, no scheme, no NUL. NotFoundError
// and the like when it cannot be read; the reader reports it with the URI.
using ResourceResolver =
    std::function<absl::StatusOr<std::string>(std::string_view uri)>;

struct ReadOptions {
  std::string format_hint;  // a MeshFormatName or empty
  std::string filename;     // used for the extension when there is no hint
  MeshLimits limits;
  // External resources (glTF buffers that are neither in the GLB nor data:
  // URIs). Empty: such a file is refused with a message saying so.
  // ReadMeshFile sets ResolveInFolder(the file's folder) when empty.
  ResourceResolver resolve_resource;
};

// Reads `uri` from `folder`, refusing (PermissionDeniedError) a path whose
// canonical form leaves the folder (a symbolic link out of it) and
// (InvalidArgumentError) one over `max_bytes`.
ResourceResolver ResolveInFolder(std::string folder, uint64_t max_bytes);

// Which reader ReadMesh uses and the rule of the table that chose it.
struct FormatDecision {
  MeshFormat format = MeshFormat::kUnknown;
  std::string rule;  // "format hint", "extension of \"a.off\"", "content: ..."
};

// The format table's choice. InvalidArgumentError for a hint that names no
// format, and when neither extension nor content tells the format.
absl::StatusOr<FormatDecision> DecideMeshFormat(std::string_view bytes,
                                                const ReadOptions& options);

// Reads and validates. Errors: InvalidArgumentError for anything wrong with
// the data (unknown format, unparsable or truncated, wrong counts, no faces,
// index out of range, NaN/Inf coordinates, all referenced vertices equal,
// over a limit, empty input). The byte limit is checked first.
absl::StatusOr<Mesh> ReadMesh(std::string_view bytes,
                              const ReadOptions& options);

// Reads the file (refusing one over limits.max_bytes before loading it), then
// ReadMesh with options.filename set to `path` when it is empty and
// options.resolve_resource set to ResolveInFolder(path's folder) when empty.
// NotFoundError when the file does not exist, PermissionDeniedError when it
// cannot be opened for that reason, InvalidArgumentError for a path that is
// not a regular file and for everything ReadMesh refuses.
absl::StatusOr<Mesh> ReadMeshFile(const std::string& path,
                                  ReadOptions options = {});

// Runs spec §1.1's checks on an already built mesh (used by ReadMesh and by
// callers that build meshes in memory), in this order: at least one triangle,
// at most limits.max_faces triangles, every index in range, no NaN or Inf
// coordinate, none beyond +-1e100, not all the same point among the
// referenced vertices, and a span (largest extent along an axis) of at least
// 1e-100: outside that range the normalisation's squares overflow or vanish;
// and at least one triangle of non-zero area.
// Unreferenced vertices are ignored, NaN ones included (spec: "ignored
// everywhere"). limits.max_bytes plays no part. Messages count triangles and
// vertices from 0: "triangle 812 refers to vertex 9001 of 640".
absl::Status ValidateMesh(const Mesh& mesh, const MeshLimits& limits);

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_READER_H_
