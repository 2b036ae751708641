// mesh_read_bench: time to read a folder of meshes as OFF or PLY (issue 22).
//
//   mesh_read_bench --meshes DIR [--format off|ply|ply_binary] [--repeat N]
//                   [--limit N] [--json]
//
// Every .obj in DIR is read once and written in memory in --format: OFF
// (testing::WriteOff, %.17g coordinates, as a converter would), PLY ASCII
// (WritePly, double, %.17g) or binary little-endian PLY (float32
// coordinates, uchar/int face lists). Then all of them are read N times with
// ReadMesh(format hint) and the best round is reported: total milliseconds,
// MB/s and triangles/s. Only the read is timed, not the conversion. For PLY,
// OpenMesh's reader (openmesh_reader.h, followed by ValidateMesh as ReadMesh
// does) is timed in the same rounds, alternating with radish's.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "services/extractor/descriptor/mesh/openmesh_reader.h"
#include "services/extractor/descriptor/mesh/reader.h"
#include "tests/testing/mesh_writers.h"

ABSL_FLAG(std::string, meshes, "", "folder of .obj meshes (required)");
ABSL_FLAG(int, repeat, 5, "rounds over all meshes; the best is reported");
ABSL_FLAG(int, limit, 0, "at most this many meshes (0: all)");
ABSL_FLAG(std::string, format, "off",
          "off | ply (ASCII, double) | ply_binary (little-endian, float)");
ABSL_FLAG(bool, json, false, "one JSON object instead of text");

namespace {

// The mesh in --format's layout.
std::string Written(const radish::Mesh& mesh, const std::string& format) {
  if (format == "ply")
    return radish::testing::WritePly(mesh, {"ascii", "double"});
  if (format == "ply_binary") return radish::testing::WritePly(mesh, {});
  return radish::testing::WriteOff(mesh);
}

// ReadMesh's work done with OpenMesh's PLY reader: the read, then the checks.
absl::StatusOr<radish::Mesh> ReadPlyWithOpenMesh(const std::string& bytes) {
  const radish::MeshLimits limits;
  absl::StatusOr<radish::Mesh> mesh =
      radish::ReadMeshWithOpenMesh(bytes, radish::MeshFormat::kPly, limits);
  if (!mesh.ok()) return mesh;
  if (absl::Status s = radish::ValidateMesh(*mesh, limits); !s.ok()) return s;
  return mesh;
}

}  // namespace

int main(int argc, char** argv) {
  absl::ParseCommandLine(argc, argv);
  const std::string dir = absl::GetFlag(FLAGS_meshes);
  if (dir.empty()) {
    std::fprintf(stderr, "--meshes is required\n");
    return 2;
  }
  std::vector<std::string> paths;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() == ".obj") paths.push_back(e.path().string());
  }
  std::sort(paths.begin(), paths.end());
  const int limit = absl::GetFlag(FLAGS_limit);
  if (limit > 0 && paths.size() > static_cast<size_t>(limit)) {
    paths.resize(limit);
  }
  const std::string format = absl::GetFlag(FLAGS_format);
  if (format != "off" && format != "ply" && format != "ply_binary") {
    std::fprintf(stderr, "--format is off, ply or ply_binary\n");
    return 2;
  }
  std::vector<std::string> files;
  size_t bytes = 0;
  for (const std::string& path : paths) {
    absl::StatusOr<radish::Mesh> mesh = radish::ReadMeshFile(path);
    if (!mesh.ok()) {
      std::fprintf(stderr, "%s: %s\n", path.c_str(),
                   std::string(mesh.status().message()).c_str());
      continue;
    }
    files.push_back(Written(*mesh, format));
    bytes += files.back().size();
  }
  radish::ReadOptions options;
  options.format_hint = format == "off" ? "off" : "ply";
  struct Reader {
    const char* name;
    std::function<absl::StatusOr<radish::Mesh>(const std::string&)> read;
    double best = 1e300;
    size_t triangles = 0;
  };
  std::vector<Reader> readers = {{"radish", [&](const std::string& b) {
                                    return radish::ReadMesh(b, options);
                                  }}};
  if (format != "off") readers.push_back({"OpenMesh", &ReadPlyWithOpenMesh});
  const int repeat = std::max(1, absl::GetFlag(FLAGS_repeat));
  for (int round = 0; round < repeat; ++round) {
    for (Reader& reader : readers) {
      reader.triangles = 0;
      const auto start = std::chrono::steady_clock::now();
      for (const std::string& file : files) {
        absl::StatusOr<radish::Mesh> mesh = reader.read(file);
        if (!mesh.ok()) {
          std::fprintf(stderr, "%s read by %s failed: %s\n", format.c_str(),
                       reader.name,
                       std::string(mesh.status().message()).c_str());
          return 1;
        }
        reader.triangles += mesh->triangles.size();
      }
      const std::chrono::duration<double> took =
          std::chrono::steady_clock::now() - start;
      reader.best = std::min(reader.best, took.count());
    }
  }
  if (absl::GetFlag(FLAGS_json)) {
    std::printf(
        "{\"format\": \"%s\", \"meshes\": %zu, \"bytes\": %zu, "
        "\"repeat\": %d, \"readers\": [",
        format.c_str(), files.size(), bytes, repeat);
    for (size_t i = 0; i < readers.size(); ++i) {
      std::printf(
          "%s{\"reader\": \"%s\", \"best_ms\": %.3f, "
          "\"triangles\": %zu}",
          i ? ", " : "", readers[i].name, readers[i].best * 1e3,
          readers[i].triangles);
    }
    std::printf("]}\n");
    return 0;
  }
  for (const Reader& r : readers) {
    std::printf(
        "%-8s meshes %zu  %s bytes %zu  triangles %zu  best of %d: %.1f ms  "
        "%.1f MB/s  %.2f Mtriangles/s\n",
        r.name, files.size(), format.c_str(), bytes, r.triangles, repeat,
        r.best * 1e3, bytes / r.best / 1e6, r.triangles / r.best / 1e6);
  }
  return 0;
}
