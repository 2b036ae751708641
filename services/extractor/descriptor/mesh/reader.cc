#include "services/extractor/descriptor/mesh/reader.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "services/extractor/descriptor/mesh/assimp_reader.h"
#include "services/extractor/descriptor/mesh/gltf_reader.h"
#include "services/extractor/descriptor/mesh/obj_reader.h"
#include "services/extractor/descriptor/mesh/off_reader.h"
#include "services/extractor/descriptor/mesh/ply_reader.h"
#include "services/extractor/descriptor/mesh/sniff.h"
#include "services/extractor/descriptor/mesh/stl_reader.h"
#include "services/extractor/descriptor/mesh/text_scan.h"

namespace radish {
namespace {

// bytes, the options (limits, the resource resolver), and how warnings name
// the input.
using ReaderFn = absl::StatusOr<Mesh> (*)(std::string_view, const ReadOptions&,
                                          std::string_view);

// The one format table: names, extensions and readers. Hint and extension
// are looked up here; content goes through SniffMeshFormat.
struct FormatEntry {
  MeshFormat format;
  std::string_view name;  // hint and extension, lower case
  const char* label;      // for messages
  const char* reader;     // who parses it, for messages
  ReaderFn read;
};

// A format read through assimp, its name the hint assimp takes.
template <MeshFormat kFormat>
absl::StatusOr<Mesh> ReadAssimpFormat(std::string_view b, const ReadOptions& o,
                                      std::string_view subject) {
  return ReadWithAssimp(b, MeshFormatName(kFormat), o.limits, subject);
}

constexpr FormatEntry kFormats[] = {
    {MeshFormat::kOff, "off", "OFF", "radish",
     [](std::string_view b, const ReadOptions& o, std::string_view subject) {
       return ReadOff(b, o.limits, subject);
     }},
    {MeshFormat::kObj, "obj", "OBJ", "radish",
     [](std::string_view b, const ReadOptions& o, std::string_view) {
       return ReadObj(b, o.limits);
     }},
    {MeshFormat::kPly, "ply", "PLY", "radish",
     [](std::string_view b, const ReadOptions& o, std::string_view subject) {
       return ReadPly(b, o.limits, subject);
     }},
    {MeshFormat::kStl, "stl", "STL", "radish",
     [](std::string_view b, const ReadOptions& o, std::string_view) {
       return ReadStl(b, o.limits);
     }},
    {MeshFormat::kGltf, "gltf", "glTF", "tinygltf",
     [](std::string_view b, const ReadOptions& o, std::string_view subject) {
       return ReadGltf(b, GltfContainer::kJson, o.limits, o.resolve_resource,
                       subject);
     }},
    {MeshFormat::kGlb, "glb", "GLB", "tinygltf",
     [](std::string_view b, const ReadOptions& o, std::string_view subject) {
       return ReadGltf(b, GltfContainer::kBinary, o.limits, o.resolve_resource,
                       subject);
     }},
    {MeshFormat::kDae, "dae", "COLLADA", "assimp",
     &ReadAssimpFormat<MeshFormat::kDae>},
    {MeshFormat::k3mf, "3mf", "3MF", "assimp",
     &ReadAssimpFormat<MeshFormat::k3mf>},
    {MeshFormat::kFbx, "fbx", "FBX", "assimp",
     &ReadAssimpFormat<MeshFormat::kFbx>},
    {MeshFormat::k3ds, "3ds", "3DS", "assimp",
     &ReadAssimpFormat<MeshFormat::k3ds>},
    {MeshFormat::kX, "x", "DirectX", "assimp",
     &ReadAssimpFormat<MeshFormat::kX>},
    {MeshFormat::kDxf, "dxf", "DXF", "assimp",
     &ReadAssimpFormat<MeshFormat::kDxf>},
};

const FormatEntry* Find(MeshFormat format) {
  for (const FormatEntry& e : kFormats) {
    if (e.format == format) return &e;
  }
  return nullptr;
}

std::string KnownNames(std::string_view prefix) {
  std::vector<std::string> names;
  for (const FormatEntry& e : kFormats)
    names.push_back(absl::StrCat(AsAbsl(prefix), AsAbsl(e.name)));
  return absl::StrJoin(names, ", ");
}

// "a/b.OFF" -> ".OFF"; "" when the base name has no dot.
std::string_view Extension(std::string_view filename) {
  const size_t slash = filename.find_last_of('/');
  const std::string_view base =
      slash == std::string_view::npos ? filename : filename.substr(slash + 1);
  const size_t dot = base.find_last_of('.');
  if (dot == std::string_view::npos || dot == 0) return {};
  return base.substr(dot);
}

// The coordinate range the pipeline can normalise: the minimum enclosing ball
// squares coordinate differences in double, which overflow beyond ~1e154 and
// underflow to a zero radius below ~1e-154 (NaN descriptors, found by
// fuzzing). The margins cover the ball's tolerances; no real model is near.
constexpr double kMaxCoordinate = 1e100;
constexpr double kMinSpan = 1e-100;

// How messages name the input.
std::string Subject(const ReadOptions& options) {
  return options.filename.empty() ? std::string("mesh")
                                  : absl::StrCat("\"", options.filename, "\"");
}

absl::Status Prefixed(const absl::Status& s, absl::string_view prefix) {
  return absl::Status(s.code(), absl::StrCat(prefix, ": ", s.message()));
}

absl::Status OverByteLimit(uint64_t size, const ReadOptions& options) {
  return absl::InvalidArgumentError(
      absl::StrCat(Subject(options), ": mesh is ", size, " bytes, over the ",
                   options.limits.max_bytes, "-byte limit"));
}

// Closes a file descriptor when it goes out of scope.
class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() {
    if (fd_ >= 0) close(fd_);
  }
  int get() const { return fd_; }

 private:
  int fd_;
};

// The whole file at `path`, refused by size before a byte is read and again
// if it grows past `limit` meanwhile. `what` names it in messages ("mesh"),
// `subject` in the over-limit one.
absl::StatusOr<std::string> ReadBoundedFile(const std::string& path,
                                            uint64_t limit,
                                            absl::string_view what,
                                            absl::string_view subject) {
  const auto over = [&](uint64_t size) {
    return absl::InvalidArgumentError(absl::StrCat(subject, ": ", what, " is ",
                                                   size, " bytes, over the ",
                                                   limit, "-byte limit"));
  };
  const Fd fd(open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK));
  if (fd.get() < 0) {
    const int error = errno;
    const std::string message = absl::StrCat(
        "cannot open ", what, " file \"", path, "\": ", std::strerror(error));
    if (error == ENOENT || error == ENOTDIR) {
      return absl::NotFoundError(message);
    }
    if (error == EACCES || error == EPERM) {
      return absl::PermissionDeniedError(message);
    }
    return absl::Status(absl::ErrnoToStatusCode(error), message);
  }
  struct stat st;
  if (fstat(fd.get(), &st) != 0) {
    return absl::Status(
        absl::ErrnoToStatusCode(errno),
        absl::StrCat("cannot stat ", what, " file \"", path, "\""));
  }
  // O_NONBLOCK above keeps a FIFO from blocking the open; it is refused here.
  if (!S_ISREG(st.st_mode)) {
    return absl::InvalidArgumentError(
        absl::StrCat("\"", path, "\" is not a regular file"));
  }
  const uint64_t size = static_cast<uint64_t>(st.st_size);
  if (size > limit) return over(size);
  // One byte more than fstat said tells whether the file grew meanwhile; it
  // may grow to the limit, and one byte past it is refused.
  std::string bytes(size + 1, '\0');
  size_t done = 0;
  while (true) {
    if (done == bytes.size()) {
      if (done > limit) return over(done);
      bytes.resize(std::min<uint64_t>(limit + 1, 2 * bytes.size()));
    }
    const ssize_t n = read(fd.get(), bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      const int error = errno;
      if (error == EINTR) continue;
      return absl::Status(absl::ErrnoToStatusCode(error),
                          absl::StrCat("cannot read ", what, " file \"", path,
                                       "\": ", std::strerror(error)));
    }
    if (n == 0) break;
    done += static_cast<size_t>(n);
  }
  bytes.resize(done);
  return bytes;
}

}  // namespace

std::string_view MeshFormatName(MeshFormat format) {
  const FormatEntry* e = Find(format);
  return e ? e->name : std::string_view();
}

MeshFormat MeshFormatFromName(std::string_view name) {
  if (!name.empty() && name[0] == '.') name.remove_prefix(1);
  const std::string lower = absl::AsciiStrToLower(AsAbsl(name));
  for (const FormatEntry& e : kFormats) {
    if (e.name == lower) return e.format;
  }
  return MeshFormat::kUnknown;
}

absl::StatusOr<FormatDecision> DecideMeshFormat(std::string_view bytes,
                                                const ReadOptions& options) {
  if (!options.format_hint.empty()) {
    const MeshFormat f = MeshFormatFromName(options.format_hint);
    if (f == MeshFormat::kUnknown) {
      return absl::InvalidArgumentError(absl::StrCat(
          Subject(options), ": unknown format hint \"", options.format_hint,
          "\" (expected one of ", KnownNames(""), ")"));
    }
    return FormatDecision{f, "format hint"};
  }
  const std::string_view extension = Extension(options.filename);
  if (const MeshFormat f = MeshFormatFromName(extension);
      f != MeshFormat::kUnknown) {
    return FormatDecision{f, absl::StrCat("extension of ", Subject(options))};
  }
  if (const SniffResult sniffed = SniffMeshFormat(bytes);
      sniffed.format != MeshFormat::kUnknown) {
    return FormatDecision{sniffed.format,
                          absl::StrCat("content: ", AsAbsl(sniffed.evidence))};
  }
  const std::string why_not_name =
      options.filename.empty() ? std::string("no file name")
      : extension.empty()      ? std::string("the file name has no extension")
                               : absl::StrCat("extension \"", AsAbsl(extension),
                                              "\" is not one of ", KnownNames("."));
  return absl::InvalidArgumentError(absl::StrCat(
      "cannot tell the format of ", Subject(options), ": no format hint, ",
      why_not_name,
      ", and the content is none of OFF, OBJ, PLY, STL, glTF, GLB"));
}

absl::StatusOr<Mesh> ReadMesh(std::string_view bytes,
                              const ReadOptions& options) {
  if (bytes.size() > options.limits.max_bytes) {
    return OverByteLimit(bytes.size(), options);
  }
  if (bytes.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat(Subject(options), ": mesh is empty (0 bytes)"));
  }
  absl::StatusOr<FormatDecision> decision = DecideMeshFormat(bytes, options);
  if (!decision.ok()) return decision.status();
  const FormatEntry& entry = *Find(decision->format);
  const std::string prefix =
      absl::StrCat(Subject(options), " read as ", entry.label, " by ",
                   entry.reader, " (", decision->rule, ")");
  absl::StatusOr<Mesh> mesh = entry.read(bytes, options, Subject(options));
  if (!mesh.ok()) return Prefixed(mesh.status(), prefix);
  if (absl::Status s = ValidateMesh(*mesh, options.limits); !s.ok()) {
    return Prefixed(s, prefix);
  }
  return mesh;
}

ResourceResolver ResolveInFolder(std::string folder, uint64_t max_bytes) {
  return [folder = std::move(folder),
          max_bytes](std::string_view uri) -> absl::StatusOr<std::string> {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path base = fs::weakly_canonical(
        fs::absolute(folder.empty() ? fs::path(".") : fs::path(folder)), ec);
    const fs::path target =
        fs::weakly_canonical(base / fs::path(std::string(uri)), ec);
    const std::string base_text = base.string();
    const std::string target_text = target.string();
    if (ec || target_text.size() <= base_text.size() ||
        target_text.compare(0, base_text.size(), base_text) != 0 ||
        (base_text.back() != '/' && target_text[base_text.size()] != '/')) {
      return absl::PermissionDeniedError(
          absl::StrCat("\"", AsAbsl(uri), "\" resolves to \"", target_text,
                       "\", outside the folder \"", base_text, "\""));
    }
    return ReadBoundedFile(target_text, max_bytes, "resource",
                           absl::StrCat("\"", target_text, "\""));
  };
}

absl::StatusOr<Mesh> ReadMeshFile(const std::string& path,
                                  ReadOptions options) {
  if (options.filename.empty()) options.filename = path;
  if (!options.resolve_resource) {
    const size_t slash = path.find_last_of('/');
    options.resolve_resource =
        ResolveInFolder(slash == std::string::npos ? std::string(".")
                                                   : path.substr(0, slash + 1),
                        options.limits.max_bytes);
  }
  absl::StatusOr<std::string> bytes =
      ReadBoundedFile(path, options.limits.max_bytes, "mesh", Subject(options));
  if (!bytes.ok()) return bytes.status();
  return ReadMesh(*bytes, options);
}

absl::Status ValidateMesh(const Mesh& mesh, const MeshLimits& limits) {
  if (mesh.triangles.empty()) {
    return absl::InvalidArgumentError("mesh has no faces");
  }
  if (mesh.triangles.size() > limits.max_faces) {
    return absl::InvalidArgumentError(
        absl::StrCat(mesh.triangles.size(), " triangles, over the limit of ",
                     limits.max_faces));
  }
  const size_t n = mesh.vertices.size();
  std::vector<bool> used(n, false);
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (const uint32_t v : mesh.triangles[t]) {
      if (v >= n) {
        return absl::InvalidArgumentError(
            absl::StrCat("triangle ", t, " refers to vertex ", v, " of ", n));
      }
      used[v] = true;
    }
  }
  size_t referenced = 0;
  const Vec3* first = nullptr;
  bool all_equal = true;
  double low[3] = {kMaxCoordinate, kMaxCoordinate, kMaxCoordinate};
  double high[3] = {-kMaxCoordinate, -kMaxCoordinate, -kMaxCoordinate};
  for (size_t v = 0; v < n; ++v) {
    if (!used[v]) continue;
    const Vec3& p = mesh.vertices[v];
    for (int i = 0; i < 3; ++i) {
      if (std::isnan(p[i])) {
        return absl::InvalidArgumentError(
            absl::StrCat("vertex ", v, " has a NaN coordinate"));
      }
      if (std::isinf(p[i])) {
        return absl::InvalidArgumentError(
            absl::StrCat("vertex ", v, " has an infinite coordinate"));
      }
      if (std::abs(p[i]) > kMaxCoordinate) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "vertex %d has coordinate %g, beyond the +-%g radish can "
            "normalise",
            v, p[i], kMaxCoordinate));
      }
      low[i] = std::min(low[i], p[i]);
      high[i] = std::max(high[i], p[i]);
    }
    ++referenced;
    if (first == nullptr) {
      first = &p;
    } else if (!(p == *first)) {
      all_equal = false;
    }
  }
  if (all_equal) {
    return absl::InvalidArgumentError(absl::StrCat(
        "all ", referenced, " referenced vertices are equal (zero radius)"));
  }
  const double span =
      std::max({high[0] - low[0], high[1] - low[1], high[2] - low[2]});
  if (span < kMinSpan) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "the referenced vertices span only %g, under the %g radish can "
        "normalise",
        span, kMinSpan));
  }
  // Zero-area triangles weigh nothing (spec §1.1); with no other there is no
  // surface, and the descriptor would be all zeros.
  bool any_area = false;
  for (const auto& t : mesh.triangles) {
    const Vec3 &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]],
               &c = mesh.vertices[t[2]];
    const Vec3 n = Cross(b - a, c - a);
    if (n[0] != 0 || n[1] != 0 || n[2] != 0) {
      any_area = true;
      break;
    }
  }
  if (!any_area) {
    return absl::InvalidArgumentError(absl::StrCat(
        "all ", mesh.triangles.size(),
        " triangles have zero area (their corners are collinear): there is "
        "no surface to describe"));
  }
  return absl::OkStatus();
}

}  // namespace radish
