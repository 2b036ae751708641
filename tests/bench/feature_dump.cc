// feature_dump: every model's descriptor blocks as float32 matrices, for
// fusion experiments outside C++ (docs/retrieval.md, issue 17's research).
//
//   feature_dump --meshes DIR --models models.txt --out PREFIX [--poses 48]
//
// Writes PREFIX.<block>.f32 (models x dim, row-major, models.txt order):
// g_none, l_none, g_cpca, l_cpca (N=2, o=0.25, raw values), l_cpca_g1,
// l_cpca_g3 (grids 1 and 3), sh (harmonic shell energies, 16 shells x 16
// bands), and with --poses P: cpca_poses (models x P x 540, the cube-group
// poses after cpca). With --record, only the default record (rec, models x
// 1246) and its 48 pose permutations (PREFIX.perm.i32, 48 x 1246 int32),
// the input of tests/bench/loso_defaults.py.
#include <cstdio>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/strings/str_cat.h"
#include "services/extractor/descriptor/describe.h"
#include "services/extractor/descriptor/geometry/harmonic_shells.h"
#include "services/extractor/descriptor/geometry/min_enclosing_ball.h"
#include "services/extractor/descriptor/mesh/reader.h"
#include "services/extractor/descriptor/record/poses.h"
#include "tests/bench/default_record.h"

ABSL_FLAG(std::string, meshes, "", "folder of <id>.obj");
ABSL_FLAG(std::string, models, "", "one id a line");
ABSL_FLAG(std::string, out, "/tmp/feat", "output prefix");
ABSL_FLAG(int, poses, 0, "cube-group poses after cpca (0: none)");
ABSL_FLAG(int, shells, 16, "harmonic shells");
ABSL_FLAG(int, bands, 16, "harmonic bands");
ABSL_FLAG(int, samples, 4096, "harmonic samples");
ABSL_FLAG(bool, record, false,
          "only the pose-group record (rec) and its permutations");
ABSL_FLAG(int, cube, 3, "cube-map cells");
ABSL_FLAG(bool, only_sh, false, "only the harmonic block");

namespace radish {
namespace {

int Run() {
  std::ifstream list(absl::GetFlag(FLAGS_models));
  std::vector<std::string> models;
  for (std::string line; std::getline(list, line);)
    if (!line.empty()) models.push_back(line);
  auto describer = Describer::Create(RendererKind::kCpu);
  if (!describer.ok()) return 1;
  DescriptorParams params;
  params.grid = 2;
  params.gray_offset = 0.25;
  params.frames = {Alignment::kNone, Alignment::kCpca};
  DescriptorParams cpca = params;
  cpca.frames = {};
  cpca.align = Alignment::kCpca;
  HarmonicShellParams hp{absl::GetFlag(FLAGS_shells),
                         absl::GetFlag(FLAGS_bands),
                         absl::GetFlag(FLAGS_samples)};
  std::map<std::string, std::vector<float>> blocks;
  DescriptorParams rec = bench::DefaultRecordParams();
  rec.cube_cells = absl::GetFlag(FLAGS_cube);
  rec.harmonic_shells = absl::GetFlag(FLAGS_shells);
  rec.harmonic_bands = absl::GetFlag(FLAGS_bands);
  if (absl::GetFlag(FLAGS_record)) {
    const std::vector<RecordPermutation> perms = RecordPosePermutations(rec);
    std::ofstream f(absl::GetFlag(FLAGS_out) + ".perm.i32", std::ios::binary);
    for (const RecordPermutation& p : perms) {
      f.write(reinterpret_cast<const char*>(p.data()), p.size() * 4);
    }
    std::printf("record %s: %zu poses of %d values\n", ParamsKey(rec).c_str(),
                perms.size(), rec.global_size() + rec.local_size());
  }
  const int poses = absl::GetFlag(FLAGS_poses);
  for (const std::string& id : models) {
    auto mesh = ReadMeshFile(absl::GetFlag(FLAGS_meshes) + "/" + id + ".obj");
    if (!mesh.ok()) {
      std::fprintf(stderr, "%s: %s\n", id.c_str(),
                   mesh.status().ToString().c_str());
      return 1;
    }
    if (absl::GetFlag(FLAGS_record)) {
      auto r = (*describer)->Describe(*mesh, rec);
      if (!r.ok()) {
        std::fprintf(stderr, "%s\n", r.status().ToString().c_str());
        return 1;
      }
      std::vector<float>& b = blocks["rec"];
      b.insert(b.end(), r->global.begin(), r->global.end());
      b.insert(b.end(), r->local.begin(), r->local.end());
      continue;
    }
    auto d = (*describer)->Describe(*mesh, params);
    if (!d.ok()) return 1;
    auto put = [&](const std::string& name, auto begin, auto end) {
      std::vector<float>& b = blocks[name];
      b.insert(b.end(), begin, end);
    };
    put("g_none", d->global.begin(), d->global.begin() + 72);
    put("g_cpca", d->global.begin() + 72, d->global.end());
    put("l_none", d->local.begin(), d->local.begin() + 468);
    put("l_cpca", d->local.begin() + 468, d->local.end());
    Mesh normalised = *mesh;
    std::vector<Vec3> pts;
    for (uint32_t i : ReferencedVertices(normalised))
      pts.push_back(normalised.vertices[i]);
    const Ball ball = MinEnclosingBall(pts);
    TranslateAndScale(ball.center, 1.0 / ball.radius, normalised);
    std::vector<float> sh = HarmonicShellEnergies(normalised, hp);
    put("sh", sh.begin(), sh.end());
    if (absl::GetFlag(FLAGS_only_sh)) continue;
    for (int grid : {1, 3}) {
      DescriptorParams g = cpca;
      g.grid = grid;
      auto dg = (*describer)->Describe(*mesh, g);
      if (!dg.ok()) return 1;
      put(absl::StrCat("l_cpca_g", grid), dg->local.begin(), dg->local.end());
    }
    if (poses > 0) {
      auto p = (*describer)->DescribePoses(*mesh, cpca, poses);
      if (!p.ok()) return 1;
      for (const Descriptor& x : *p) {
        put("cpca_poses", x.global.begin(), x.global.end());
        put("cpca_poses", x.local.begin(), x.local.end());
      }
    }
  }
  for (const auto& [name, b] : blocks) {
    std::ofstream f(absl::StrCat(absl::GetFlag(FLAGS_out), ".", name, ".f32"),
                    std::ios::binary);
    f.write(reinterpret_cast<const char*>(b.data()), b.size() * 4);
  }
  std::printf("%zu models\n", models.size());
  return 0;
}

}  // namespace
}  // namespace radish

int main(int argc, char** argv) {
  absl::ParseCommandLine(argc, argv);
  return radish::Run();
}
