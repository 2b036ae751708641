// mesh_read_bench: time to read a folder of meshes as OFF (issue 22).
//
//   mesh_read_bench --meshes DIR [--repeat N] [--limit N]
//
// Every .obj in DIR is read once and written as OFF in memory
// (testing::WriteOff, %.17g coordinates, as a converter would); then all of
// them are read N times with ReadMesh(format "off") and the best round is
// reported: total milliseconds, MB/s and triangles/s. Only the read is
// timed, not the conversion.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "services/extractor/descriptor/mesh/reader.h"
#include "tests/testing/mesh_writers.h"

ABSL_FLAG(std::string, meshes, "", "folder of .obj meshes (required)");
ABSL_FLAG(int, repeat, 5, "rounds over all meshes; the best is reported");
ABSL_FLAG(int, limit, 0, "at most this many meshes (0: all)");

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
  std::vector<std::string> offs;
  size_t bytes = 0;
  for (const std::string& path : paths) {
    absl::StatusOr<radish::Mesh> mesh = radish::ReadMeshFile(path);
    if (!mesh.ok()) {
      std::fprintf(stderr, "%s: %s\n", path.c_str(),
                   std::string(mesh.status().message()).c_str());
      continue;
    }
    offs.push_back(radish::testing::WriteOff(*mesh));
    bytes += offs.back().size();
  }
  radish::ReadOptions options;
  options.format_hint = "off";
  double best = 1e300;
  size_t triangles = 0;
  for (int round = 0; round < std::max(1, absl::GetFlag(FLAGS_repeat));
       ++round) {
    triangles = 0;
    const auto start = std::chrono::steady_clock::now();
    for (const std::string& off : offs) {
      absl::StatusOr<radish::Mesh> mesh = radish::ReadMesh(off, options);
      if (!mesh.ok()) {
        std::fprintf(stderr, "OFF read failed: %s\n",
                     std::string(mesh.status().message()).c_str());
        return 1;
      }
      triangles += mesh->triangles.size();
    }
    const std::chrono::duration<double> took =
        std::chrono::steady_clock::now() - start;
    best = std::min(best, took.count());
  }
  std::printf(
      "meshes %zu  OFF bytes %zu  triangles %zu  best of %d: %.1f ms  "
      "%.1f MB/s  %.2f Mtriangles/s\n",
      offs.size(), bytes, triangles, absl::GetFlag(FLAGS_repeat), best * 1e3,
      bytes / best / 1e6, triangles / best / 1e6);
  return 0;
}
