// The one translation unit that compiles tinygltf's implementation; it comes
// first so that no other header includes tiny_gltf.h before it.
#define TINYGLTF_IMPLEMENTATION
#include "services/extractor/descriptor/mesh/gltf_reader.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "services/extractor/descriptor/mesh/gltf_draco.h"
#include "services/extractor/descriptor/mesh/gltf_scene.h"
#include "services/extractor/descriptor/mesh/text_scan.h"
#include "services/extractor/descriptor/mesh/tinygltf_config.h"
#include "spdlog/spdlog.h"

namespace radish {
namespace {

uint32_t Le32(std::string_view bytes, size_t offset) {
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data() + offset);
  return uint32_t{p[0]} | uint32_t{p[1]} << 8 | uint32_t{p[2]} << 16 |
         uint32_t{p[3]} << 24;
}

// The GLB container (glTF 2.0 §4.4): a 12-byte header ("glTF", version 2,
// total length), then chunks of (length, type, data); the first is JSON.
// Checked here so that a broken file gets a message saying what is wrong.
absl::Status CheckGlb(std::string_view bytes) {
  if (bytes.size() < 4 || bytes.substr(0, 4) != "glTF") {
    return absl::InvalidArgumentError(
        absl::StrCat("GLB does not start with the \"glTF\" magic (found \"",
                     absl::CHexEscape(AsAbsl(bytes.substr(0, 4))), "\")"));
  }
  if (bytes.size() < 20) {
    return absl::InvalidArgumentError(absl::StrCat(
        "GLB is ", bytes.size(),
        " bytes, shorter than its 12-byte header and a chunk header "
        "(truncated?)"));
  }
  if (const uint32_t version = Le32(bytes, 4); version != 2) {
    return absl::InvalidArgumentError(absl::StrCat(
        "GLB version is ", version, "; only glTF 2.0 is supported"));
  }
  const uint64_t length = Le32(bytes, 8);
  if (length > bytes.size()) {
    return absl::InvalidArgumentError(
        absl::StrCat("GLB header says ", length, " bytes, file has ",
                     bytes.size(), " (truncated?)"));
  }
  if (length < 20) {
    return absl::InvalidArgumentError(absl::StrCat(
        "GLB header says ", length, " bytes, less than its headers take"));
  }
  uint64_t pos = 12;
  for (int chunk = 0; pos < length; ++chunk) {
    if (length - pos < 8) {
      return absl::InvalidArgumentError(
          absl::StrCat("GLB chunk ", chunk, " at byte ", pos,
                       " has no room for its 8-byte header (truncated?)"));
    }
    const uint64_t chunk_length = Le32(bytes, pos);
    const uint32_t type = Le32(bytes, pos + 4);
    if (chunk == 0 && type != 0x4E4F534Au) {  // "JSON"
      return absl::InvalidArgumentError(
          "GLB's first chunk is not of type JSON");
    }
    if (chunk_length > length - pos - 8) {
      return absl::InvalidArgumentError(absl::StrCat(
          "GLB chunk ", chunk, " says ", chunk_length, " bytes, only ",
          length - pos - 8, " follow (truncated?)"));
    }
    pos += 8 + chunk_length;
  }
  return absl::OkStatus();
}

void AppendLe32(std::string& out, uint64_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>(v >> (8 * i)));
}

// The input with its JSON as WithoutDracoIndexAccessors rewrites it (a GLB's
// JSON chunk replaced, the other chunks as they are), or nullopt for none.
std::optional<std::string> WithoutDracoIndices(std::string_view bytes,
                                               GltfContainer container) {
  if (container != GltfContainer::kBinary) {
    return WithoutDracoIndexAccessors(bytes);
  }
  const uint32_t json_length = Le32(bytes, 12);  // CheckGlb checked it
  std::optional<std::string> json =
      WithoutDracoIndexAccessors(bytes.substr(20, json_length));
  if (!json) return std::nullopt;
  while (json->size() % 4 != 0) json->push_back(' ');
  const std::string_view rest = bytes.substr(20 + json_length);
  std::string out = "glTF";
  AppendLe32(out, 2);
  AppendLe32(out, 20 + json->size() + rest.size());
  AppendLe32(out, json->size());
  out += "JSON";
  out += *json;
  out += rest;
  return out;
}

// What the file-system callbacks share during one load.
struct LoadContext {
  const ResourceResolver* resolve;
  uint64_t budget;  // bytes external resources may still take
  absl::Status error;
};

bool AnyFileExists(const std::string&, void*) { return true; }
std::string SamePath(const std::string& path, void*) { return path; }
bool RefuseWrite(std::string* err, const std::string&,
                 const std::vector<unsigned char>&, void*) {
  if (err) *err = "radish never writes files";
  return false;
}

// tinygltf asks for an external buffer by its decoded URI (the base folder
// given to it is empty, so the path is the URI itself).
bool ReadThroughResolver(std::vector<unsigned char>* out, std::string* err,
                         const std::string& uri, void* user_data) {
  auto* context = static_cast<LoadContext*>(user_data);
  const auto fail = [&](absl::Status s) {
    if (context->error.ok()) context->error = std::move(s);
    if (err) *err = std::string(context->error.message());
    return false;
  };
  if (absl::Status s = CheckRelativeUri(uri); !s.ok()) return fail(s);
  if (!*context->resolve) {
    return fail(absl::InvalidArgumentError(absl::StrCat(
        "buffer \"", uri,
        "\" is an external file, and there is no folder to read it from "
        "(send a .glb or a .gltf with data: URIs, or read the file by path)")));
  }
  absl::StatusOr<std::string> data = (*context->resolve)(uri);
  if (!data.ok()) {
    return fail(absl::InvalidArgumentError(absl::StrCat(
        "buffer \"", uri, "\" cannot be read: ", data.status().message())));
  }
  if (data->size() > context->budget) {
    return fail(absl::InvalidArgumentError(
        absl::StrCat("buffer \"", uri, "\" is ", data->size(),
                     " bytes, over what is left of the byte limit (",
                     context->budget, ")")));
  }
  context->budget -= data->size();
  out->assign(data->begin(), data->end());
  return true;
}

bool SkipImage(tinygltf::Image*, const int, std::string*, std::string*, int,
               int, const unsigned char*, int, void*) {
  return true;
}

std::string Trimmed(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) {
    text.pop_back();
  }
  return text;
}

}  // namespace

absl::Status CheckRelativeUri(std::string_view uri) {
  const auto refuse = [&](absl::string_view why) {
    return absl::InvalidArgumentError(
        absl::StrCat("buffer URI \"", absl::CHexEscape(AsAbsl(uri)), "\" ", why,
                     "; only paths inside the file's folder are read"));
  };
  if (uri.empty()) return refuse("is empty");
  if (uri.find('\0') != std::string_view::npos) return refuse("has a NUL byte");
  if (uri[0] == '/' || uri[0] == '\\') return refuse("is an absolute path");
  const size_t colon = uri.find(':');
  if (colon != std::string_view::npos &&
      uri.substr(0, colon).find_first_of("/\\") == std::string_view::npos) {
    return refuse("has a scheme or drive");
  }
  size_t begin = 0;
  while (begin <= uri.size()) {
    size_t end = uri.find_first_of("/\\", begin);
    if (end == std::string_view::npos) end = uri.size();
    if (uri.substr(begin, end - begin) == "..") {
      return refuse("leaves the file's folder (\"..\")");
    }
    begin = end + 1;
  }
  return absl::OkStatus();
}

absl::StatusOr<Mesh> ReadGltf(std::string_view bytes, GltfContainer container,
                              const MeshLimits& limits,
                              const ResourceResolver& resolve,
                              std::string_view subject) {
  if (container == GltfContainer::kBinary) {
    if (absl::Status s = CheckGlb(bytes); !s.ok()) return s;
  }
  const std::optional<std::string> without_draco_indices =
      WithoutDracoIndices(bytes, container);
  if (without_draco_indices) bytes = *without_draco_indices;
  if (bytes.size() > std::numeric_limits<unsigned int>::max()) {
    return absl::InvalidArgumentError("glTF input over 4 GiB");
  }
  LoadContext context{
      &resolve,
      limits.max_bytes - std::min<uint64_t>(limits.max_bytes, bytes.size()),
      absl::OkStatus()};
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&SkipImage, nullptr);
  loader.SetFsCallbacks({&AnyFileExists, &SamePath, &ReadThroughResolver,
                         &RefuseWrite, &context});
  tinygltf::Model model;
  std::string err, warn;
  const auto size = static_cast<unsigned int>(bytes.size());
  const bool ok =
      container == GltfContainer::kBinary
          ? loader.LoadBinaryFromMemory(
                &model, &err, &warn,
                reinterpret_cast<const unsigned char*>(bytes.data()), size, "")
          : loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(), size,
                                       "");
  if (!context.error.ok()) return context.error;
  if (!ok) {
    return absl::InvalidArgumentError(
        absl::StrCat("tinygltf cannot read the glTF: ",
                     err.empty() ? std::string("(no reason given)")
                                 : Trimmed(std::move(err))));
  }
  absl::StatusOr<FlatScene> flat = FlattenGltfScene(model, limits);
  if (!flat.ok()) return flat.status();
  if (flat->ignored_primitives > 0) {
    spdlog::warn(
        "{}: glTF: {} point and line primitive(s) ignored; only triangles "
        "are kept",
        std::string(subject), flat->ignored_primitives);
  }
  return std::move(flat->mesh);
}

}  // namespace radish
