#include "services/extractor/descriptor/mesh/assimp_reader.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Importer.hpp>
#include <exception>
#include <limits>
#include <string>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "services/extractor/descriptor/mesh/assimp_collada_check.h"
#include "services/extractor/descriptor/mesh/assimp_zip_check.h"
#include "services/extractor/descriptor/mesh/text_scan.h"
#include "spdlog/spdlog.h"

namespace radish {
namespace {

// Walks the node tree, appending every mesh instance's triangles in world
// coordinates.
class SceneFlattener {
 public:
  SceneFlattener(const aiScene& scene, const MeshLimits& limits)
      : scene_(scene), limits_(limits) {}

  absl::Status Add(const aiNode& node, const aiMatrix4x4& parent, int depth) {
    // assimp refuses cycles; the bound keeps a hostile file from the stack.
    if (depth > 1000) {
      return absl::InvalidArgumentError("the node tree is over 1000 deep");
    }
    const aiMatrix4x4 world = parent * node.mTransformation;
    for (unsigned i = 0; i < node.mNumMeshes; ++i) {
      if (node.mMeshes[i] >= scene_.mNumMeshes) {
        return absl::InvalidArgumentError("a node refers to a missing mesh");
      }
      if (absl::Status s = AddMesh(*scene_.mMeshes[node.mMeshes[i]], world);
          !s.ok()) {
        return s;
      }
    }
    for (unsigned i = 0; i < node.mNumChildren; ++i) {
      if (absl::Status s = Add(*node.mChildren[i], world, depth + 1); !s.ok()) {
        return s;
      }
    }
    return absl::OkStatus();
  }

  Mesh& mesh() { return mesh_; }
  uint64_t ignored() const { return ignored_; }

 private:
  absl::Status AddMesh(const aiMesh& m, const aiMatrix4x4& world) {
    const size_t base = mesh_.vertices.size();
    if (base + m.mNumVertices > 3 * uint64_t{limits_.max_faces} + 3 ||
        base + m.mNumVertices > std::numeric_limits<uint32_t>::max()) {
      return absl::InvalidArgumentError(
          absl::StrCat("the scene has over ", base + m.mNumVertices - 1,
                       " vertices, more than 3 per triangle of the limit of ",
                       limits_.max_faces));
    }
    for (unsigned i = 0; i < m.mNumVertices; ++i) {
      const aiVector3D& v = m.mVertices[i];
      Vec3 q;
      for (unsigned r = 0; r < 3; ++r) {
        q[r] = double(world[r][0]) * v.x + double(world[r][1]) * v.y +
               double(world[r][2]) * v.z + double(world[r][3]);
      }
      mesh_.vertices.push_back(q);
    }
    for (unsigned f = 0; f < m.mNumFaces; ++f) {
      const aiFace& face = m.mFaces[f];
      if (face.mNumIndices != 3) {
        ++ignored_;  // points and lines (polygons are triangulated)
        continue;
      }
      for (unsigned c = 0; c < 3; ++c) {
        if (face.mIndices[c] >= m.mNumVertices) {
          return absl::InvalidArgumentError(
              absl::StrCat("a face refers to vertex ", face.mIndices[c], " of ",
                           m.mNumVertices));
        }
      }
      if (mesh_.triangles.size() + 1 > limits_.max_faces) {
        return absl::InvalidArgumentError(
            absl::StrCat("over ", limits_.max_faces, " triangles, the limit"));
      }
      mesh_.triangles.push_back(
          {static_cast<uint32_t>(base + face.mIndices[0]),
           static_cast<uint32_t>(base + face.mIndices[1]),
           static_cast<uint32_t>(base + face.mIndices[2])});
      ++mesh_.source_faces;
    }
    return absl::OkStatus();
  }

  const aiScene& scene_;
  const MeshLimits& limits_;
  Mesh mesh_;
  uint64_t ignored_ = 0;
};

// assimp's DXF reader stops at the end of the bytes wherever they end and
// keeps the faces read so far, so a cut file would read as fewer faces. An
// ASCII DXF ends with the group "0" / "EOF"; one without it is refused.
absl::Status CheckDxfEnd(absl::string_view bytes) {
  const auto last_line = [&bytes]() {
    const absl::string_view trimmed = absl::StripTrailingAsciiWhitespace(bytes);
    const size_t newline = trimmed.find_last_of('\n');
    const absl::string_view line = newline == absl::string_view::npos
                                       ? trimmed
                                       : trimmed.substr(newline + 1);
    bytes = trimmed.substr(0, trimmed.size() - line.size());
    return absl::StripAsciiWhitespace(line);
  };
  const absl::string_view eof = last_line();
  const absl::string_view code = last_line();
  if (eof != "EOF" || code != "0") {
    return absl::InvalidArgumentError(
        "the DXF does not end with its EOF group (\"0\" then \"EOF\"): the "
        "file is cut short");
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<Mesh> ReadWithAssimp(std::string_view bytes,
                                    std::string_view extension,
                                    const MeshLimits& limits,
                                    std::string_view subject) {
  if (absl::EqualsIgnoreCase(AsAbsl(extension), "dxf")) {
    if (absl::Status s = CheckDxfEnd(AsAbsl(bytes)); !s.ok()) return s;
  }
  if (absl::EqualsIgnoreCase(AsAbsl(extension), "dae")) {
    if (absl::Status s = CheckColladaArrays(bytes); !s.ok()) return s;
  }
  if (absl::EqualsIgnoreCase(AsAbsl(extension), "3mf")) {
    if (absl::Status s = CheckThreeMfPackage(bytes, limits.max_bytes);
        !s.ok()) {
      return s;
    }
  }
  Assimp::Importer importer;
  const std::string hint(extension);
  const aiScene* scene = nullptr;
  try {
    scene = importer.ReadFileFromMemory(bytes.data(), bytes.size(),
                                        aiProcess_Triangulate, hint.c_str());
  } catch (const std::exception& e) {
    // assimp catches its own; this is for what its post-processing lets by.
    return absl::InvalidArgumentError(
        absl::StrCat("assimp cannot read it: ", e.what()));
  }
  if (scene == nullptr || scene->mRootNode == nullptr) {
    return absl::InvalidArgumentError(
        absl::StrCat("assimp cannot read it: ", importer.GetErrorString()));
  }
  SceneFlattener flat(*scene, limits);
  if (absl::Status s = flat.Add(*scene->mRootNode, aiMatrix4x4(), 0); !s.ok()) {
    return s;
  }
  if (flat.ignored() > 0) {
    spdlog::warn("{}: {} point and line primitives ignored", subject,
                 flat.ignored());
  }
  if (flat.mesh().triangles.empty()) {
    return absl::InvalidArgumentError(
        "the scene has no triangles (only points, lines or empty meshes)");
  }
  return std::move(flat.mesh());
}

}  // namespace radish
