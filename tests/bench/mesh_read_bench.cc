// mesh_read_bench: read time per format and reader over a folder of meshes
// (issues 22 and 20).
//
//   mesh_read_bench --meshes DIR [--format off] [--reader radish]
//                   [--repeat N] [--limit N] [--json]
//
// Every .obj in DIR is read once (radish's OBJ reader) and written in memory
// in each format of --format (a comma list, or "all") by the writers the
// tests use (tests/testing/): OFF and OBJ at %.17g, PLY ASCII (double,
// %.17g) and binary little-endian PLY (float32, uchar/int face lists),
// binary STL (float32), ASCII STL, GLB and glTF (a data: URI), COLLADA, FBX
// ASCII, 3DS, DirectX .x, DXF and 3MF (deflated). Then, one format at a time,
// every mesh is read
// --repeat times by each reader of --reader (a comma list), the readers taking
// turns in each round so that a shared machine's load falls on them alike:
//   radish: ReadMesh with the format as hint, the reader radish's format
//           table picks (its own for OFF, OBJ, STL; tinygltf for glTF;
//           assimp for the rest), with its checks (ValidateMesh);
//   assimp: ReadWithAssimp with the format as hint, then ValidateMesh, so
//           both do the same checks (for the formats radish reads through
//           assimp the two are the same code);
//   openmesh: OpenMesh's PLY reader (openmesh_reader.h), then ValidateMesh;
//           PLY formats only (radish read PLY with it before its own).
// Per format and reader: each mesh's best round; the median and p90 of those
// over the meshes (ms), their total, MB/s and Mtriangles/s over the total;
// meshes that failed, and meshes whose triangle count or surface area
// (relative 1e-4: float32 formats round) differ from the source mesh, a
// reader that drops or adds faces. Only the reads are timed, not the writes.
// With --json the last line is one JSON object holding every run.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "services/extractor/descriptor/mesh/assimp_reader.h"
#include "services/extractor/descriptor/mesh/openmesh_reader.h"
#include "services/extractor/descriptor/mesh/reader.h"
#include "tests/bench/bench_util.h"
#include "tests/testing/assimp_format_writers.h"
#include "tests/testing/mesh_writers.h"

ABSL_FLAG(std::string, meshes, "", "folder of .obj meshes (required)");
ABSL_FLAG(std::string, format, "off",
          "formats to write and read, comma-separated, or \"all\"");
ABSL_FLAG(std::string, reader, "radish",
          "readers, comma-separated: radish (the format table's), assimp, "
          "openmesh (PLY only)");
ABSL_FLAG(int, repeat, 5, "rounds over all meshes; each mesh's best counts");
ABSL_FLAG(int, limit, 0, "at most this many meshes (0: all)");
ABSL_FLAG(bool, json, false, "print one JSON object as the last line");

namespace radish::bench {
namespace {

// A format the benchmark writes: its name (--format), the hint both readers
// get, and the writer. A new format is one more row.
struct BenchFormat {
  const char* name;
  const char* hint;
  std::string (*write)(const Mesh&);
};

constexpr BenchFormat kFormats[] = {
    {"off", "off", [](const Mesh& m) { return testing::WriteOff(m); }},
    {"obj", "obj", [](const Mesh& m) { return testing::WriteObj(m); }},
    {"ply", "ply",
     [](const Mesh& m) {
       return testing::WritePly(m, {"ascii", "double"});
     }},
    {"ply_binary", "ply",
     [](const Mesh& m) { return testing::WritePly(m, {}); }},
    {"stl", "stl", [](const Mesh& m) { return testing::WriteStlBinary(m); }},
    {"stl-ascii", "stl",
     [](const Mesh& m) { return testing::WriteStlAscii(m); }},
    {"glb", "glb",
     [](const Mesh& m) { return testing::WriteGlb(testing::OneMeshScene(m)); }},
    {"gltf", "gltf",
     [](const Mesh& m) {
       return testing::WriteGltfDataUri(testing::OneMeshScene(m));
     }},
    {"dae", "dae", [](const Mesh& m) { return testing::WriteDae(m); }},
    {"fbx", "fbx",
     [](const Mesh& m) {
       return testing::WriteFbxAscii(testing::PolygonsOf(m));
     }},
    {"3ds", "3ds",
     [](const Mesh& m) { return testing::Write3ds(testing::PolygonsOf(m)); }},
    {"x", "x",
     [](const Mesh& m) {
       return testing::WriteDirectX(testing::PolygonsOf(m));
     }},
    {"dxf", "dxf",
     [](const Mesh& m) { return testing::WriteDxf(testing::PolygonsOf(m)); }},
    {"3mf", "3mf",
     [](const Mesh& m) {
       return testing::Write3mf(testing::PolygonsOf(m), {}, /*deflate=*/true);
     }},
};

// A reader the benchmark times: bytes and hint in, the checked mesh out;
// `only_hint`, when set, the one format hint it reads (others are skipped).
struct BenchReader {
  const char* name;
  absl::StatusOr<Mesh> (*read)(const std::string& bytes, const char* hint);
  const char* only_hint = nullptr;
};

constexpr BenchReader kReaders[] = {
    {"radish",
     [](const std::string& bytes, const char* hint) {
       ReadOptions options;
       options.format_hint = hint;
       return ReadMesh(bytes, options);
     }},
    {"assimp",
     [](const std::string& bytes, const char* hint) -> absl::StatusOr<Mesh> {
       const MeshLimits limits;
       absl::StatusOr<Mesh> mesh = ReadWithAssimp(bytes, hint, limits, "mesh");
       if (!mesh.ok()) return mesh;
       if (absl::Status s = ValidateMesh(*mesh, limits); !s.ok()) return s;
       return mesh;
     }},
    {"openmesh",
     [](const std::string& bytes, const char*) -> absl::StatusOr<Mesh> {
       const MeshLimits limits;
       absl::StatusOr<Mesh> mesh =
           ReadMeshWithOpenMesh(bytes, MeshFormat::kPly, limits);
       if (!mesh.ok()) return mesh;
       if (absl::Status s = ValidateMesh(*mesh, limits); !s.ok()) return s;
       return mesh;
     },
     "ply"},
};

double Area(const Mesh& m) {
  double area = 0;
  for (const Triangle& t : m.triangles) area += TriangleArea(m, t);
  return area;
}

// One format read by one reader.
struct Run {
  std::string format, reader;
  size_t meshes = 0, failed = 0, mismatched = 0, bytes = 0, triangles = 0;
  double max_area_difference = 0;  // relative
  std::vector<double> best_s;      // per mesh read, its best round
  std::string first_error;
};

// The rows of `table` named in the comma list `names` ("all": every row);
// an empty result and *unknown set for a name no row has.
template <typename T, size_t N>
std::vector<const T*> Pick(const T (&table)[N], const std::string& names,
                           std::string* unknown) {
  std::vector<const T*> out;
  for (absl::string_view name : absl::StrSplit(names, ',')) {
    bool found = false;
    for (const T& row : table) {
      if (name == "all" || name == row.name) {
        out.push_back(&row);
        found = true;
      }
    }
    if (!found) {
      *unknown = std::string(name);
      return {};
    }
  }
  return out;
}

std::vector<Run> Measure(const std::vector<Mesh>& sources,
                         const BenchFormat& format,
                         const std::vector<const BenchReader*>& all_readers,
                         int repeat) {
  std::vector<const BenchReader*> readers;
  for (const BenchReader* r : all_readers) {
    if (r->only_hint == nullptr || std::string(r->only_hint) == format.hint)
      readers.push_back(r);
  }
  std::vector<std::string> files;
  for (const Mesh& m : sources) files.push_back(format.write(m));
  std::vector<Run> runs(readers.size());
  std::vector<std::vector<double>> best(
      readers.size(), std::vector<double>(files.size(), 1e300));
  std::vector<std::vector<bool>> ok(readers.size(),
                                    std::vector<bool>(files.size(), true));
  for (int round = 0; round < repeat; ++round) {
    for (size_t r = 0; r < readers.size(); ++r) {
      for (size_t i = 0; i < files.size(); ++i) {
        if (!ok[r][i]) continue;
        const auto start = std::chrono::steady_clock::now();
        absl::StatusOr<Mesh> mesh = readers[r]->read(files[i], format.hint);
        const std::chrono::duration<double> took =
            std::chrono::steady_clock::now() - start;
        Run& run = runs[r];
        if (!mesh.ok()) {
          ok[r][i] = false;
          ++run.failed;
          if (run.first_error.empty()) {
            run.first_error = std::string(mesh.status().message());
          }
          continue;
        }
        best[r][i] = std::min(best[r][i], took.count());
        if (round > 0) continue;
        const double want = Area(sources[i]);
        const double difference =
            std::abs(Area(*mesh) - want) / std::max(want, 1e-300);
        run.max_area_difference = std::max(run.max_area_difference, difference);
        if (mesh->triangles.size() != sources[i].triangles.size() ||
            difference > 1e-4) {
          ++run.mismatched;
        }
      }
    }
  }
  for (size_t r = 0; r < readers.size(); ++r) {
    Run& run = runs[r];
    run.format = format.name;
    run.reader = readers[r]->name;
    for (size_t i = 0; i < files.size(); ++i) {
      if (!ok[r][i]) continue;
      ++run.meshes;
      run.bytes += files[i].size();
      run.triangles += sources[i].triangles.size();
      run.best_s.push_back(best[r][i]);
    }
  }
  return runs;
}

int Main() {
  const std::string dir = absl::GetFlag(FLAGS_meshes);
  if (dir.empty()) {
    std::fprintf(stderr, "--meshes is required\n");
    return 2;
  }
  std::string unknown;
  const std::vector<const BenchFormat*> formats =
      Pick(kFormats, absl::GetFlag(FLAGS_format), &unknown);
  const std::vector<const BenchReader*> readers =
      Pick(kReaders, absl::GetFlag(FLAGS_reader), &unknown);
  if (formats.empty() || readers.empty()) {
    std::fprintf(stderr, "unknown --format or --reader \"%s\"\n",
                 unknown.c_str());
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
  std::vector<Mesh> sources;
  for (const std::string& path : paths) {
    absl::StatusOr<Mesh> mesh = ReadMeshFile(path);
    if (!mesh.ok()) {
      std::fprintf(stderr, "%s: %s\n", path.c_str(),
                   std::string(mesh.status().message()).c_str());
      continue;
    }
    sources.push_back(*std::move(mesh));
  }
  const int repeat = std::max(1, absl::GetFlag(FLAGS_repeat));
  std::printf("%zu meshes, best of %d rounds each\n", sources.size(), repeat);
  std::printf("%-10s %-8s %6s %6s %6s %10s %9s %9s %9s %8s %8s %9s\n", "format",
              "reader", "meshes", "failed", "differ", "MB", "median_ms",
              "p90_ms", "total_ms", "MB/s", "Mtri/s", "max_darea");
  std::vector<std::string> json;
  for (const BenchFormat* format : formats) {
    for (const Run& run : Measure(sources, *format, readers, repeat)) {
      double total = 0;
      for (double s : run.best_s) total += s;
      const double median_ms = Percentile(run.best_s, 0.5) * 1e3;
      const double p90_ms = Percentile(run.best_s, 0.9) * 1e3;
      const double mb_s = total > 0 ? run.bytes / total / 1e6 : 0;
      const double mtri_s = total > 0 ? run.triangles / total / 1e6 : 0;
      std::printf(
          "%-10s %-8s %6zu %6zu %6zu %10.1f %9.3f %9.3f %9.1f %8.1f %8.2f "
          "%9.1e\n",
          run.format.c_str(), run.reader.c_str(), run.meshes, run.failed,
          run.mismatched, run.bytes / 1e6, median_ms, p90_ms, total * 1e3, mb_s,
          mtri_s, run.max_area_difference);
      if (!run.first_error.empty()) {
        std::printf("  first failure: %s\n", run.first_error.c_str());
      }
      json.push_back(absl::StrFormat(
          "{\"format\": \"%s\", \"reader\": \"%s\", \"meshes\": %d, "
          "\"failed\": %d, \"mismatched\": %d, \"bytes\": %d, "
          "\"triangles\": %d, \"median_ms\": %.4f, \"p90_ms\": %.4f, "
          "\"total_ms\": %.2f, \"mb_per_s\": %.2f, "
          "\"mtriangles_per_s\": %.3f, \"max_area_difference\": %.3g}",
          run.format, run.reader, run.meshes, run.failed, run.mismatched,
          run.bytes, run.triangles, median_ms, p90_ms, total * 1e3, mb_s,
          mtri_s, run.max_area_difference));
    }
  }
  if (absl::GetFlag(FLAGS_json)) {
    std::printf(
        "{\"bench\": \"mesh_read\", \"meshes_dir\": \"%s\", \"repeat\": %d, "
        "\"cpu\": \"%s\", \"runs\": [%s]}\n",
        dir.c_str(), repeat, CpuModel().c_str(),
        absl::StrJoin(json, ", ").c_str());
  }
  return 0;
}

}  // namespace
}  // namespace radish::bench

int main(int argc, char** argv) {
  absl::ParseCommandLine(argc, argv);
  return radish::bench::Main();
}
