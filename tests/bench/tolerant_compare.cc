// tolerant_compare: pose-tolerant matching on the dev set (docs/retrieval.md).
//
//   tolerant_compare --dev ../shared/data/shapes-dev [--align none,cpca]
//       [--group 48] [--distance sqrt-l1] [--weight_local 0.7,0.8]
//       [--grid 2] [--offset 0.25] [--width 256] [--bin 30]
//       [--cache /tmp/radish-tolerant] [--pose_method permuted] [--json]
//
// Every mesh is normalised (minimum enclosing ball) and, for each alignment
// of --align, aligned and then described once per element R of the pose
// group, R applied after the alignment: the identity alone (1), the 24
// rotations of the cube (24), or those and their mirror images (48). Signed
// axis permutations are exactly the ambiguity PCA leaves (axis order and
// signs), and the dev set's unaligned models differ mostly by them (up axis,
// facing). The poses come from Describer::DescribePoses: `rendered` renders
// each one, `permuted` renders 26 views once and permutes them (poses.h).
//
// The distance of query q to target t is the minimum over the poses P of q
// (alignment a, group element R) of the fused distance to t's canonical
// record under the same alignment a:
//   d(q, t) = min_P (1-w) d_g(P q, t_a)/M_g,a + w d_l(P q, t_a)/M_l,a
// with d_g, d_l the mean L1 of spec §1.7 (`l1`), or the mean L1 of the
// entries' square roots (`sqrt-l1`, Hellinger-like: small entries, such as
// the high Zernike orders, count more), or the Canberra distance (spec §1.7's
// options), and M the global normalisers of
// the canonical set (the largest pair distance). Rows are printed for each
// alignment alone and, with two or more, for the minimum over all of them.
// Each row's metrics follow spec §4 (clients/radish/eval).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "clients/radish/eval/cla.h"
#include "clients/radish/eval/distance_matrix.h"
#include "clients/radish/eval/metrics.h"
#include "services/extractor/descriptor/describe.h"
#include "services/extractor/descriptor/geometry/pose_align.h"
#include "services/extractor/descriptor/mesh/reader.h"

ABSL_FLAG(std::string, dev, "../shared/data/shapes-dev", "the shapes-dev folder");
ABSL_FLAG(std::string, align, "none,cpca",
          "alignments whose poses are tried (none, pca, cpca; comma-separated)");
ABSL_FLAG(int, group, 48, "poses per alignment: 1, 24 (cube rotations) or 48 (with mirrors)");
ABSL_FLAG(std::string, distance, "sqrt-l1",
          "per-component distance: l1 (spec), sqrt-l1 (L1 of square roots) or canberra");
ABSL_FLAG(std::string, weight_local, "0.5,0.7,0.8", "local weights w");
ABSL_FLAG(int, width, radish::DescriptorParams{}.image_size, "image size W");
ABSL_FLAG(int, grid, radish::DescriptorParams{}.grid, "local grid N");
ABSL_FLAG(double, offset, radish::DescriptorParams{}.gray_offset, "gray offset o");
ABSL_FLAG(double, bin, radish::DescriptorParams{}.bin_degrees, "global bin size");
ABSL_FLAG(std::string, cache, "/tmp/radish-tolerant",
          "folder for the described poses (reused when the parameters match; empty: none)");
ABSL_FLAG(std::string, matrix, "",
          "write the matrix of the first weight, all alignments, every pose "
          "(spec §4 format, models in the class file's order)");
ABSL_FLAG(std::string, pose_method, "permuted",
          "rendered (every pose rendered) or permuted (26 views rendered once)");
ABSL_FLAG(bool, json, false, "print one JSON object as the last line");

namespace radish {
namespace {

// One model's records under every pose, each [G | L].
using Poses = std::vector<std::vector<float>>;

// Describes every model under every group element after `align`, or reads
// them from the cache.
absl::StatusOr<std::vector<Poses>> DescribeAllPoses(const std::vector<std::string>& models,
                                                    const std::string& dev, Alignment align,
                                                    int group_size, PoseMethod method,
                                                    const DescriptorParams& params) {
  const std::string cache_dir = absl::GetFlag(FLAGS_cache);
  const std::string cache_file =
      cache_dir.empty()
          ? ""
          : absl::StrCat(cache_dir, "/", std::string(AlignmentName(align)), "-g", group_size, "-",
                         method == PoseMethod::kRendered ? "rendered" : "permuted", "-",
                         ParamsKey(params), "-n", models.size(), ".f32");
  const size_t n = models.size(), ng = group_size;
  const size_t dim = static_cast<size_t>(180 / params.bin_degrees) *
                         static_cast<size_t>(360 / params.bin_degrees) +
                     static_cast<size_t>(kViewCount) * kZernikeCount;
  std::vector<Poses> out(n, Poses(ng, std::vector<float>(dim)));
  if (!cache_file.empty()) {
    std::ifstream in(cache_file, std::ios::binary);
    if (in && std::filesystem::file_size(cache_file) == n * ng * dim * 4) {
      for (Poses& poses : out)
        for (std::vector<float>& r : poses) in.read(reinterpret_cast<char*>(r.data()), dim * 4);
      if (in) return out;
    }
  }
  auto describer = Describer::Create(RendererKind::kCpu);
  if (!describer.ok()) return describer.status();
  DescriptorParams aligned = params;
  aligned.align = align;
  for (size_t i = 0; i < n; ++i) {
    auto mesh = ReadMeshFile(dev + "/meshes/" + models[i] + ".obj");
    if (!mesh.ok()) return mesh.status();
    auto poses = (*describer)->DescribePoses(*std::move(mesh), aligned, group_size, method);
    if (!poses.ok()) return poses.status();
    for (size_t r = 0; r < ng; ++r) {
      const Descriptor& d = (*poses)[r];
      std::copy(d.global.begin(), d.global.end(), out[i][r].begin());
      std::copy(d.local.begin(), d.local.end(), out[i][r].begin() + d.global.size());
    }
  }
  if (!cache_file.empty()) {
    std::filesystem::create_directories(cache_dir);
    std::ofstream f(cache_file, std::ios::binary);
    for (const Poses& poses : out)
      for (const std::vector<float>& r : poses)
        f.write(reinterpret_cast<const char*>(r.data()), dim * 4);
  }
  return out;
}

int Run() {
  const std::string dev = absl::GetFlag(FLAGS_dev);
  auto cla = eval::ReadClaFile(dev + "/shapes-dev.cla");
  if (!cla.ok()) {
    std::fprintf(stderr, "tolerant_compare: %s\n", cla.status().ToString().c_str());
    return 2;
  }
  const std::vector<std::string> models = cla->ModelsInOrder();
  std::vector<Alignment> aligns;
  for (absl::string_view a : absl::StrSplit(absl::GetFlag(FLAGS_align), ',')) {
    Alignment al;
    if (!ParseAlignment(std::string_view(a.data(), a.size()), &al)) {
      std::fprintf(stderr, "tolerant_compare: unknown alignment '%s'\n", std::string(a).c_str());
      return 2;
    }
    aligns.push_back(al);
  }
  const int group_size = absl::GetFlag(FLAGS_group);
  const std::string distance = absl::GetFlag(FLAGS_distance);
  const std::string pose_method = absl::GetFlag(FLAGS_pose_method);
  if (!IsValidPoseGroupSize(group_size) ||
      (distance != "l1" && distance != "sqrt-l1" && distance != "canberra") ||
      (pose_method != "rendered" && pose_method != "permuted")) {
    std::fprintf(stderr,
                 "tolerant_compare: --group is 1, 24 or 48; --distance l1, sqrt-l1 or canberra; "
                 "--pose_method rendered or permuted\n");
    return 2;
  }
  const PoseMethod method =
      pose_method == "rendered" ? PoseMethod::kRendered : PoseMethod::kPermutedViews;
  DescriptorParams params;
  params.image_size = absl::GetFlag(FLAGS_width);
  params.grid = absl::GetFlag(FLAGS_grid);
  params.gray_offset = absl::GetFlag(FLAGS_offset);
  params.bin_degrees = absl::GetFlag(FLAGS_bin);
  if (absl::Status s = ValidateParams(params); !s.ok()) {
    std::fprintf(stderr, "tolerant_compare: %s\n", s.ToString().c_str());
    return 2;
  }
  std::vector<double> weights;
  for (absl::string_view w : absl::StrSplit(absl::GetFlag(FLAGS_weight_local), ',')) {
    double v;
    if (!absl::SimpleAtod(w, &v) || v < 0 || v > 1) {
      std::fprintf(stderr, "tolerant_compare: --weight_local wants numbers in [0, 1]\n");
      return 2;
    }
    weights.push_back(v);
  }
  const size_t n = models.size(), ng = group_size;
  const size_t gs = static_cast<size_t>(180 / params.bin_degrees) *
                    static_cast<size_t>(360 / params.bin_degrees);

  // dg[a][(i * n + j) * ng + r]: d_g of model i under pose r of alignment a
  // to model j's canonical record under a; likewise dl.
  std::vector<std::vector<double>> dg(aligns.size()), dl(aligns.size());
  std::vector<double> mg(aligns.size()), ml(aligns.size());
  for (size_t a = 0; a < aligns.size(); ++a) {
    auto poses = DescribeAllPoses(models, dev, aligns[a], group_size, method, params);
    if (!poses.ok()) {
      std::fprintf(stderr, "tolerant_compare: %s\n", poses.status().ToString().c_str());
      return 1;
    }
    if (distance == "sqrt-l1") {
      for (Poses& p : *poses)
        for (std::vector<float>& r : p)
          for (float& x : r) x = std::sqrt(std::max(x, 0.f));
    }
    dg[a].resize(n * n * ng);
    dl[a].resize(n * n * ng);
    for (size_t i = 0; i < n; ++i)
      for (size_t j = 0; j < n; ++j) {
        const std::vector<float>& t = (*poses)[j][0];
        for (size_t r = 0; r < ng; ++r) {
          const std::vector<float>& q = (*poses)[i][r];
          double sg = 0, sl = 0;
          for (size_t k = 0; k < q.size(); ++k) {
            double term = std::fabs(double(q[k]) - t[k]);
            if (distance == "canberra") {
              const double sum = std::fabs(double(q[k])) + std::fabs(double(t[k]));
              term = sum > 0 ? term / sum : 0;
            }
            (k < gs ? sg : sl) += term;
          }
          const size_t at = (i * n + j) * ng + r;
          dg[a][at] = sg / gs;
          dl[a][at] = sl / (q.size() - gs);
          if (r == 0) {
            mg[a] = std::max(mg[a], dg[a][at]);
            ml[a] = std::max(ml[a], dl[a][at]);
          }
        }
      }
  }

  std::printf("%s, poses %zu per alignment (%s), distance %s\n", ParamsKey(params).c_str(), ng,
              pose_method.c_str(), distance.c_str());
  std::printf("%-28s %6s %6s %6s %6s %6s %6s\n", "configuration", "NN", "FT", "ST", "E", "DCG",
              "AP");
  // Subsets of alignments: each alone, then all of them together.
  std::vector<std::vector<size_t>> subsets;
  for (size_t a = 0; a < aligns.size(); ++a) subsets.push_back({a});
  if (aligns.size() > 1) {
    subsets.emplace_back();
    for (size_t a = 0; a < aligns.size(); ++a) subsets.back().push_back(a);
  }
  std::vector<std::string> json_rows;
  for (double w : weights) {
    for (const std::vector<size_t>& subset : subsets) {
      const std::vector<size_t> pose_counts =
          ng == 1 ? std::vector<size_t>{1} : std::vector<size_t>{1, ng};
      for (size_t used : pose_counts) {
        // The identity alone is shown per alignment; together, only all poses.
        if (used == 1 && ng > 1 && subset.size() > 1) continue;
        eval::DistanceMatrix matrix(n);
        for (size_t i = 0; i < n; ++i)
          for (size_t j = 0; j < n; ++j) {
            double best = 1e300;
            for (size_t a : subset)
              for (size_t r = 0; r < used; ++r) {
                const size_t at = (i * n + j) * ng + r;
                best = std::min(best, (1 - w) * dg[a][at] / mg[a] + w * dl[a][at] / ml[a]);
              }
            matrix.at(i, j) = i == j ? 0.f : static_cast<float>(best);
          }
        auto e = eval::Evaluate(matrix, *cla, models);
        if (!e.ok()) return 1;
        const std::string matrix_out = absl::GetFlag(FLAGS_matrix);
        if (!matrix_out.empty() && w == weights.front() && subset.size() == subsets.back().size() &&
            used == ng) {
          if (absl::Status s = eval::WriteDistanceMatrixFile(matrix, matrix_out); !s.ok()) {
            std::fprintf(stderr, "tolerant_compare: %s\n", s.ToString().c_str());
            return 1;
          }
        }
        std::vector<std::string> names;
        for (size_t a : subset) names.emplace_back(AlignmentName(aligns[a]));
        const std::string name =
            absl::StrFormat("w=%.2f %s poses=%zu", w, absl::StrJoin(names, "+"), used);
        const eval::Scores& m = e->mean;
        std::printf("%-28s %6.3f %6.3f %6.3f %6.3f %6.3f %6.3f\n", name.c_str(), m.nn, m.ft,
                    m.st, m.e, m.dcg, m.ap);
        json_rows.push_back(absl::StrFormat(
            "\"%s\": {\"NN\": %.4f, \"FT\": %.4f, \"ST\": %.4f, \"E\": %.4f, \"DCG\": %.4f, "
            "\"AP\": %.4f}",
            name, m.nn, m.ft, m.st, m.e, m.dcg, m.ap));
      }
    }
  }
  if (absl::GetFlag(FLAGS_json)) {
    std::printf("{\"params\": \"%s\", \"poses\": %zu, \"distance\": \"%s\", %s}\n",
                ParamsKey(params).c_str(), ng, distance.c_str(),
                absl::StrJoin(json_rows, ", ").c_str());
  }
  return 0;
}

}  // namespace
}  // namespace radish

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage(
      "Pose-tolerant matching on the dev set: the minimum over cube rotations\n"
      "(and mirrors) after each alignment.\n"
      "Example: tolerant_compare --align none,cpca --group 48 --distance sqrt-l1 "
      "--grid 2 --offset 0.25");
  absl::ParseCommandLine(argc, argv);
  return radish::Run();
}
