// extract_bench: per-stage and total time to describe a folder of meshes.
//
//   extract_bench --meshes DIR [--limit N] [--jobs J] [--renderer R] [--json]
//       [--poses 48 [--pose_method rendered|permuted]]
//
// Each job is a thread with its own Describer (as the service's workers are).
// With --poses N each mesh is described in the N poses of the cube group
// (Describer::DescribePoses), and the times are per mesh, all poses together.
// With --json the last line is one JSON object: meshes, failed, median_ms,
// p90_ms, meshes_per_s, stage_median_ms, stage_p90_ms, and the machine.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "services/extractor/descriptor/describe.h"
#include "services/extractor/descriptor/mesh/reader.h"
#include "tests/bench/bench_util.h"
#include "tests/bench/default_record.h"

ABSL_FLAG(std::string, meshes, "", "folder of mesh files (required)");
ABSL_FLAG(int, limit, 0, "describe at most this many meshes (0: all)");
ABSL_FLAG(int, jobs, 1, "meshes described in parallel, one thread each");
ABSL_FLAG(std::string, renderer, "auto", "auto, egl or cpu");
ABSL_FLAG(std::string, profile, "radish",
          "radish (the CLI's default record: cpca, cube-map G + harmonic "
          "shells, 26 views, sqrt, grid 2, offset 0.25) or paper (spec's)");
ABSL_FLAG(std::string, align, "",
          "none, pca or cpca (default: the profile's, cpca / none)");
ABSL_FLAG(int, width, 256, "rendered view width W");
ABSL_FLAG(int, poses, 0,
          "describe every mesh in this many poses: 1, 24 or 48 (0: Describe)");
ABSL_FLAG(std::string, pose_method, "permuted",
          "with --poses: rendered (every pose rendered) or permuted (26 views "
          "rendered once)");
ABSL_FLAG(bool, json, false, "print one JSON object as the last line");

namespace radish {
namespace {

using bench::CpuModel;
using bench::Percentile;

using Clock = std::chrono::steady_clock;

struct Sample {
  double read_ms = 0;
  StageTimes stages;
  double total_ms = 0;
  bool ok = false;
  std::string error;
};

int Run() {
  const std::string dir = absl::GetFlag(FLAGS_meshes);
  if (dir.empty() || !std::filesystem::is_directory(dir)) {
    std::fprintf(stderr,
                 "extract_bench: --meshes must name a folder (got '%s')\n",
                 dir.c_str());
    return 2;
  }
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.is_regular_file()) files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  const int limit = absl::GetFlag(FLAGS_limit);
  if (limit > 0 && static_cast<int>(files.size()) > limit) files.resize(limit);
  const int jobs = std::max(1, absl::GetFlag(FLAGS_jobs));

  RendererKind kind;
  if (!ParseRendererKind(absl::GetFlag(FLAGS_renderer), &kind)) {
    std::fprintf(stderr,
                 "extract_bench: --renderer must be auto, egl or cpu\n");
    return 2;
  }
  DescriptorParams params;
  const std::string profile = absl::GetFlag(FLAGS_profile);
  if (profile == "radish") {
    params = bench::DefaultRecordParams();
  } else if (profile != "paper") {
    std::fprintf(stderr, "extract_bench: --profile must be radish or paper\n");
    return 2;
  }
  params.image_size = absl::GetFlag(FLAGS_width);
  if (!absl::GetFlag(FLAGS_align).empty() &&
      !ParseAlignment(absl::GetFlag(FLAGS_align), &params.align)) {
    std::fprintf(stderr, "extract_bench: --align must be none, pca or cpca\n");
    return 2;
  }
  const int poses = absl::GetFlag(FLAGS_poses);
  const std::string pose_method_name = absl::GetFlag(FLAGS_pose_method);
  if ((poses != 0 && !IsValidPoseGroupSize(poses)) ||
      (pose_method_name != "rendered" && pose_method_name != "permuted")) {
    std::fprintf(stderr,
                 "extract_bench: --poses must be 0, 1, 24 or 48 and "
                 "--pose_method rendered or permuted\n");
    return 2;
  }
  const PoseMethod pose_method = pose_method_name == "rendered"
                                     ? PoseMethod::kRendered
                                     : PoseMethod::kPermutedViews;

  std::vector<Sample> samples(files.size());
  std::atomic<size_t> next{0};
  std::string renderer_name;
  std::mutex mu;
  auto worker = [&] {
    auto describer = Describer::Create(kind);
    if (!describer.ok()) {
      std::fprintf(stderr, "extract_bench: %s\n",
                   describer.status().ToString().c_str());
      std::exit(1);
    }
    {
      std::lock_guard<std::mutex> lock(mu);
      renderer_name = (*describer)->renderer_name();
    }
    for (size_t i; (i = next.fetch_add(1)) < files.size();) {
      Sample& s = samples[i];
      const auto start = Clock::now();
      absl::StatusOr<Mesh> mesh = ReadMeshFile(files[i]);
      s.read_ms =
          std::chrono::duration<double, std::milli>(Clock::now() - start)
              .count();
      if (!mesh.ok()) {
        s.error = mesh.status().ToString();
        continue;
      }
      absl::Status status;
      if (poses > 0) {
        status = (*describer)
                     ->DescribePoses(*std::move(mesh), params, poses,
                                     pose_method, &s.stages)
                     .status();
      } else {
        status = (*describer)
                     ->Describe(*std::move(mesh), params, &s.stages)
                     .status();
      }
      s.total_ms =
          std::chrono::duration<double, std::milli>(Clock::now() - start)
              .count();
      s.ok = status.ok();
      if (!status.ok()) s.error = status.ToString();
    }
  };
  // Create the describers before timing: start-up is paid once per worker.
  const auto wall_start = Clock::now();
  std::vector<std::thread> threads;
  for (int j = 0; j < jobs; ++j) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  const double wall_s =
      std::chrono::duration<double>(Clock::now() - wall_start).count();

  std::map<std::string, std::vector<double>> stage;
  std::vector<double> total;
  int failed = 0;
  for (size_t i = 0; i < samples.size(); ++i) {
    const Sample& s = samples[i];
    if (!s.ok) {
      ++failed;
      std::fprintf(stderr, "failed: %s: %s\n", files[i].c_str(),
                   s.error.c_str());
      continue;
    }
    stage["read"].push_back(s.read_ms);
    stage["normalise"].push_back(s.stages.normalise_ms);
    stage["align"].push_back(s.stages.align_ms);
    stage["global"].push_back(s.stages.global_ms);
    stage["render"].push_back(s.stages.render_ms);
    stage["zernike"].push_back(s.stages.zernike_ms);
    total.push_back(s.total_ms);
  }
  const int ok = static_cast<int>(total.size());
  std::printf("renderer: %s, jobs %d, width %d, align %s, poses %d%s\n",
              renderer_name.c_str(), jobs, params.image_size,
              std::string(AlignmentName(params.align)).c_str(), poses,
              poses > 0 ? (" " + pose_method_name).c_str() : "");
  std::printf("%-10s %10s %10s\n", "stage", "median_ms", "p90_ms");
  const char* order[] = {"read",   "normalise", "align",
                         "global", "render",    "zernike"};
  std::vector<std::string> med_json, p90_json;
  for (const char* name : order) {
    const double med = Percentile(stage[name], 0.5),
                 p90 = Percentile(stage[name], 0.9);
    std::printf("%-10s %10.3f %10.3f\n", name, med, p90);
    med_json.push_back(absl::StrFormat("\"%s\": %.4f", name, med));
    p90_json.push_back(absl::StrFormat("\"%s\": %.4f", name, p90));
  }
  const double median = Percentile(total, 0.5), p90 = Percentile(total, 0.9);
  std::printf("%-10s %10.3f %10.3f\n", "total", median, p90);
  std::printf("%d meshes (%d failed) in %.2f s: %.1f meshes/s\n",
              static_cast<int>(files.size()), failed, wall_s, ok / wall_s);
  if (absl::GetFlag(FLAGS_json)) {
    std::printf(
        "{\"meshes\": %d, \"failed\": %d, \"median_ms\": %.4f, \"p90_ms\": "
        "%.4f, "
        "\"meshes_per_s\": %.3f, \"jobs\": %d, \"width\": %d, \"align\": "
        "\"%s\", \"poses\": %d, \"pose_method\": \"%s\", "
        "\"renderer\": \"%s\", \"stage_median_ms\": {%s}, \"stage_p90_ms\": "
        "{%s}, "
        "\"machine\": {\"cpu\": \"%s\", \"cores\": %u}}\n",
        static_cast<int>(files.size()), failed, median, p90, ok / wall_s, jobs,
        params.image_size, std::string(AlignmentName(params.align)).c_str(),
        poses, poses > 0 ? pose_method_name.c_str() : "none",
        renderer_name.c_str(), absl::StrJoin(med_json, ", ").c_str(),
        absl::StrJoin(p90_json, ", ").c_str(), CpuModel().c_str(),
        std::thread::hardware_concurrency());
  }
  return failed > 0 ? 1 : 0;
}

}  // namespace
}  // namespace radish

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage(
      "Times the descriptor pipeline stage by stage.\n"
      "Example: extract_bench --meshes ../shared/data/shapes-dev/meshes --jobs "
      "2 --json");
  absl::ParseCommandLine(argc, argv);
  return radish::Run();
}
