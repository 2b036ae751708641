// The whole stack end to end: radish-extractor and radish-index as real
// processes on free loopback ports with a temporary data directory, driven by
// the radish CLI over 40 meshes of the shared dev set (10 classes × 4).
//
// Every test is self-contained (CTest runs each in its own process): the
// suite's first user starts the services and ingests the 40 meshes.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "clients/radish/eval/cla.h"
#include "clients/radish/eval/results_json.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "services/extractor/descriptor/baselines/baseline.h"
#include "services/extractor/descriptor/mesh/reader.h"
#include "tests/testing/grpc_health.h"
#include "tests/testing/mesh_factory.h"
#include "tests/testing/mesh_writers.h"
#include "tests/testing/shared_data.h"
#include "tests/testing/subprocess.h"

namespace radish {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

constexpr int kClasses = 10;
constexpr int kPerClass = 4;
constexpr int kModels = kClasses * kPerClass;

// The value after "key": in a one-line JSON object (numbers and strings).
std::string Field(const std::string& line, const std::string& key) {
  const std::string needle = "\"" + key + "\": ";
  const size_t at = line.find(needle);
  if (at == std::string::npos) return "";
  size_t begin = at + needle.size();
  if (line[begin] == '"') {
    const size_t end = line.find('"', begin + 1);
    return line.substr(begin + 1, end - begin - 1);
  }
  const size_t end = line.find_first_of(",}", begin);
  return line.substr(begin, end - begin);
}
double Number(const std::string& line, const std::string& key) {
  const std::string v = Field(line, key);
  return v.empty() ? NAN : std::strtod(v.c_str(), nullptr);
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  for (absl::string_view l : absl::StrSplit(text, '\n', absl::SkipEmpty())) {
    out.emplace_back(l);
  }
  return out;
}

// The last line that starts with '{' and contains `key`.
std::string LastJsonWith(const std::string& text, const std::string& key) {
  std::string found;
  for (const std::string& l : Lines(text)) {
    if (!l.empty() && l[0] == '{' && l.find("\"" + key + "\"") != l.npos) {
      found = l;
    }
  }
  return found;
}

bool WaitServing(const std::string& addr) {
  auto channel = grpc::CreateChannel(addr, grpc::InsecureChannelCredentials());
  for (int i = 0; i < 150; ++i) {
    auto s = testing::HealthCheck(channel, std::chrono::milliseconds(200));
    if (s.ok() && *s == 1) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

class StackE2eTest : public ::testing::Test {
 protected:
  static void TearDownTestSuite() {
    for (testing::Subprocess* p : {extractor_, index_}) {
      if (p == nullptr) continue;
      p->Signal(SIGTERM);
      p->Wait(std::chrono::seconds(10));
      delete p;
    }
    extractor_ = index_ = nullptr;
    if (!root_.empty()) fs::remove_all(root_);
  }

  // Starts the services and ingests the 40 meshes, once per process.
  void SetUp() override {
    auto dir = testing::ShapesDevDir();
    if (!dir) return;  // each test skips through RADISH_REQUIRE_SHARED_DATA
    if (extractor_ != nullptr) return;
    root_ = ::testing::TempDir() + "/stack-e2e-" + std::to_string(getpid());
    fs::remove_all(root_);
    fs::create_directories(root_ + "/meshes");
    PickModels(*dir);

    extractor_addr_ =
        "127.0.0.1:" + std::to_string(testing::FreeLoopbackPort());
    index_addr_ = "127.0.0.1:" + std::to_string(testing::FreeLoopbackPort());
    extractor_ = new testing::Subprocess(
        {RADISH_EXTRACTOR_BIN, "--listen=" + extractor_addr_, "--workers=2",
         "--renderer=cpu"},
        root_ + "/extractor.log");
    index_ =
        new testing::Subprocess({RADISH_INDEX_BIN, "--listen=" + index_addr_,
                                 "--data=" + root_ + "/data"},
                                root_ + "/index.log");
    ASSERT_TRUE(WaitServing(extractor_addr_)) << "radish-extractor";
    ASSERT_TRUE(WaitServing(index_addr_)) << "radish-index";
    first_ingest_rc_ =
        Cli({"ingest", "--json", root_ + "/meshes"}, &first_ingest_out_);
  }

  // The first 4 models of each of the first 10 classes of shapes-dev.cla
  // whose meshes are there, copied into root_/meshes; writes root_/dev40.cla.
  static void PickModels(const std::string& dir) {
    absl::StatusOr<eval::Classification> cla =
        eval::ReadClaFile(dir + "/shapes-dev.cla");
    ASSERT_TRUE(cla.ok()) << cla.status();
    std::map<std::string, fs::path> mesh_of;
    for (const auto& e : fs::directory_iterator(dir + "/meshes")) {
      mesh_of[e.path().stem().string()] = e.path();
    }
    std::string text;
    int classes = 0;
    for (const eval::ModelClass& c : cla->classes()) {
      std::vector<std::string> ids;
      for (const std::string& m : c.models) {
        if (mesh_of.count(m) && ids.size() < kPerClass) ids.push_back(m);
      }
      if (ids.size() < kPerClass) continue;
      absl::StrAppend(&text, "\n", c.name, " 0 ", kPerClass, "\n");
      for (const std::string& id : ids) {
        absl::StrAppend(&text, id, "\n");
        fs::copy_file(mesh_of[id],
                      root_ + "/meshes/" + mesh_of[id].filename().string());
        models_.push_back(id);
      }
      if (++classes == kClasses) break;
    }
    ASSERT_EQ(classes, kClasses);
    std::ofstream(root_ + "/dev40.cla") << "PSB 1\n"
                                        << kClasses << " " << kModels << "\n"
                                        << text;
  }

  static int Cli(std::vector<std::string> args, std::string* out) {
    args.insert(args.begin(), {RADISH_CLI_BIN, "--extractor=" + extractor_addr_,
                               "--index=" + index_addr_, "--deadline_s=60"});
    return testing::RunCommand(args, out);
  }

  static int StoredCount() {
    std::string out;
    if (Cli({"stats", "--json"}, &out) != 0) return -1;
    return static_cast<int>(Number(LastJsonWith(out, "count"), "count"));
  }

  static inline testing::Subprocess* extractor_ = nullptr;
  static inline testing::Subprocess* index_ = nullptr;
  static inline std::string extractor_addr_, index_addr_, root_;
  static inline std::vector<std::string> models_;  // the 40, in .cla order
  static inline int first_ingest_rc_ = -1;
  static inline std::string first_ingest_out_;
};

TEST_F(StackE2eTest, IngestStoresEveryMeshThenARerunSkipsThemAll) {
  RADISH_REQUIRE_SHARED_DATA(dir);
  const std::string summary = LastJsonWith(first_ingest_out_, "ingested");
  EXPECT_EQ(first_ingest_rc_, 0) << first_ingest_out_;
  EXPECT_EQ(Number(summary, "ingested"), kModels) << summary;
  EXPECT_EQ(Number(summary, "skipped"), 0) << summary;
  EXPECT_EQ(Number(summary, "failed"), 0) << summary;
  EXPECT_EQ(StoredCount(), kModels);

  std::string out;
  EXPECT_EQ(Cli({"ingest", "--json", root_ + "/meshes"}, &out), 0) << out;
  const std::string again = LastJsonWith(out, "ingested");
  EXPECT_EQ(Number(again, "ingested"), 0) << again;
  EXPECT_EQ(Number(again, "skipped"), kModels) << again;
  EXPECT_EQ(Number(again, "failed"), 0) << again;

  // The text form says the same in words.
  EXPECT_EQ(Cli({"ingest", root_ + "/meshes"}, &out), 0) << out;
  EXPECT_THAT(out, HasSubstr("ingested 0, skipped 40"));
}

TEST_F(StackE2eTest, ABadFileIsReportedAndTheRestIsIngested) {
  RADISH_REQUIRE_SHARED_DATA(dir);
  const std::string mixed = root_ + "/mixed";
  fs::create_directories(mixed);
  std::ofstream(mixed + "/e2e_bad.off") << "OFF\n3 1 0\n0 0 0\n";
  std::ofstream(mixed + "/e2e_sphere.OBJ")
      << testing::WriteObj(testing::Icosphere(2));
  std::ofstream(mixed + "/e2e_box.stl", std::ios::binary)
      << testing::WriteStlBinary(testing::Box({1, 2, 3}));
  std::ofstream(mixed + "/notes.txt") << "not a mesh\n";
  std::string out;
  EXPECT_EQ(Cli({"ingest", "--json", mixed}, &out), 1) << out;
  const std::string summary = LastJsonWith(out, "ingested");
  EXPECT_EQ(Number(summary, "ingested"), 2) << summary;
  EXPECT_EQ(Number(summary, "failed"), 1) << summary;
  EXPECT_THAT(summary, HasSubstr("e2e_bad.off")) << summary;
  EXPECT_THAT(out, Not(HasSubstr("notes")));
  // The file left alone is counted by its extension.
  EXPECT_THAT(summary, HasSubstr("\"not_meshes\": {\".txt\": 1}")) << summary;
  EXPECT_EQ(StoredCount(), kModels + 2);
  EXPECT_EQ(Cli({"delete", "e2e_sphere", "e2e_box"}, &out), 0) << out;
  EXPECT_EQ(StoredCount(), kModels);
}

// ShapeNet's layout: every model is <synset>/<model>/models/model_normalized,
// so stems collide; relpath ids keep them apart, and the prefix goes first.
TEST_F(StackE2eTest, IdsFromRelativePathsKeepSameNamedFilesApart) {
  RADISH_REQUIRE_SHARED_DATA(dir);
  const std::string tree = root_ + "/shapenet";
  for (const char* model : {"02691156/a1/models", "02691156/b2/models"}) {
    fs::create_directories(tree + "/" + model);
  }
  std::ofstream(tree + "/02691156/a1/models/model_normalized.obj")
      << testing::WriteObj(testing::Icosphere(2));
  std::ofstream(tree + "/02691156/b2/models/model_normalized.obj")
      << testing::WriteObj(testing::Box({1, 2, 3}));
  std::ofstream(tree + "/02691156/b2/models/model_normalized.mtl") << "\n";
  std::ofstream(tree + "/README") << "x\n";
  std::string out;
  // By stem the two collide, and the second is named as a failure.
  EXPECT_EQ(Cli({"ingest", "--json", "--id_prefix", "stem/", tree}, &out), 1)
      << out;
  EXPECT_THAT(out, HasSubstr("model id 'stem/model_normalized' is also"));
  EXPECT_EQ(Cli({"delete", "stem/model_normalized"}, &out), 0) << out;

  EXPECT_EQ(Cli({"ingest", "--json", "--id_from", "relpath", "--id_prefix",
                 "sn/", tree},
                &out),
            0)
      << out;
  const std::string summary = LastJsonWith(out, "ingested");
  EXPECT_EQ(Number(summary, "ingested"), 2) << summary;
  EXPECT_THAT(summary, HasSubstr("\"not_meshes\": {\"\": 1, \".mtl\": 1}"))
      << summary;
  EXPECT_EQ(StoredCount(), kModels + 2);
  EXPECT_EQ(Cli({"delete", "sn/02691156/a1/models/model_normalized",
                 "sn/02691156/b2/models/model_normalized"},
                &out),
            0)
      << out;
  EXPECT_EQ(StoredCount(), kModels);
  // A rule that is neither is a usage error.
  EXPECT_EQ(Cli({"ingest", "--id_from", "path", tree}, &out), 2) << out;
  EXPECT_THAT(out, HasSubstr("--id_from must be stem or relpath"));
}

TEST_F(StackE2eTest, AQueryRanksItsOwnMeshFirstAtDistanceZero) {
  RADISH_REQUIRE_SHARED_DATA(dir);
  ASSERT_EQ(first_ingest_rc_, 0) << first_ingest_out_;
  const std::string self = models_[5];
  fs::path mesh;
  for (const auto& e : fs::directory_iterator(root_ + "/meshes")) {
    if (e.path().stem() == self) mesh = e.path();
  }
  for (const std::vector<std::string>& query :
       {std::vector<std::string>{"query", mesh.string(), "-k", "10", "--json"},
        std::vector<std::string>{"query", "--id", self, "-k", "10", "--json",
                                 "--exact"}}) {
    std::string out;
    ASSERT_EQ(Cli(query, &out), 0) << out;
    std::vector<std::string> results;
    for (const std::string& l : Lines(out)) {
      if (l.rfind("{\"rank\"", 0) == 0) results.push_back(l);
    }
    ASSERT_EQ(results.size(), 10u) << out;
    EXPECT_EQ(Field(results[0], "id"), self) << out;
    EXPECT_NEAR(Number(results[0], "distance"), 0, 1e-9) << out;
    EXPECT_NEAR(Number(results[0], "d_global"), 0, 1e-9) << out;
    EXPECT_NEAR(Number(results[0], "d_local"), 0, 1e-9) << out;
    for (size_t r = 0; r < results.size(); ++r) {
      EXPECT_EQ(Number(results[r], "rank"), r + 1) << results[r];
      if (r > 0) {
        EXPECT_GE(Number(results[r], "distance"),
                  Number(results[r - 1], "distance"))
            << out;
      }
    }
  }
  std::string table;
  ASSERT_EQ(Cli({"query", "--id", self, "-k", "3"}, &table), 0) << table;
  EXPECT_THAT(table, HasSubstr("d_global"));
  EXPECT_THAT(table, HasSubstr(self));
}

// A stored mesh queried by a copy under a cube rotation. The default profile
// describes in the cpca frame and the index compares over the 48 cube poses,
// so the copy comes first; --poses is not needed there and says so. Under
// --profile paper (its own index) the descriptor is not rotation invariant: the
// plain query does not see the copy at distance 0, and --poses 48 tries the
// inverse rotation among the rest and does.
TEST_F(StackE2eTest, RotatedCopiesUnderTheDefaultProfileAndWithPoses) {
  RADISH_REQUIRE_SHARED_DATA(dir);
  ASSERT_EQ(first_ingest_rc_, 0) << first_ingest_out_;
  const Mesh mesh = testing::AsymmetricBlob(3);
  const std::string stored = root_ + "/posed";
  fs::create_directories(stored);
  std::ofstream(stored + "/e2e_blob.obj") << testing::WriteObj(mesh);
  std::string out;
  ASSERT_EQ(Cli({"ingest", "--json", stored}, &out), 0) << out;

  // A quarter turn about z then about x: (x, y, z) -> (-y, -z, x).
  Mesh turned = mesh;
  for (Vec3& v : turned.vertices) v = {-v.y, -v.z, v.x};
  const std::string query = root_ + "/e2e_blob_turned.obj";
  std::ofstream(query) << testing::WriteObj(turned);

  // The result lines of a query.
  auto results = [](const std::string& text) {
    std::vector<std::string> r;
    for (const std::string& l : Lines(text)) {
      if (l.rfind("{\"rank\"", 0) == 0) r.push_back(l);
    }
    return r;
  };
  ASSERT_EQ(Cli({"query", query, "-k", "5", "--json"}, &out), 0) << out;
  std::vector<std::string> tolerant = results(out);
  ASSERT_EQ(tolerant.size(), 5u) << out;
  EXPECT_EQ(Field(tolerant[0], "id"), "e2e_blob") << out;
  EXPECT_EQ(Cli({"query", query, "--poses", "48"}, &out), 2) << out;
  EXPECT_THAT(out, HasSubstr("--profile paper"));
  ASSERT_EQ(Cli({"delete", "e2e_blob"}, &out), 0) << out;
  EXPECT_EQ(StoredCount(), kModels);

  // The paper profile, on an index of its own.
  const std::string paper_addr =
      "127.0.0.1:" + std::to_string(testing::FreeLoopbackPort());
  testing::Subprocess paper_index(
      {RADISH_INDEX_BIN, "--listen=" + paper_addr,
       "--data=" + root_ + "/paper-data", "--metrics_listen="},
      root_ + "/paper-index.log");
  ASSERT_TRUE(WaitServing(paper_addr)) << "radish-index (paper)";
  auto paper = [&](std::vector<std::string> args, std::string* text) {
    args.push_back("--index=" + paper_addr);  // the last one counts
    args.push_back("--profile=paper");
    return Cli(std::move(args), text);
  };
  ASSERT_EQ(paper({"ingest", "--json", root_ + "/meshes"}, &out), 0) << out;
  ASSERT_EQ(paper({"ingest", "--json", stored}, &out), 0) << out;
  // The index keeps its profile: a query with no flags uses it (and says
  // how it ranks); asking for another profile is refused, naming both.
  EXPECT_EQ(Cli({"query", query, "--index=" + paper_addr, "-k", "3"}, &out), 0)
      << out;
  EXPECT_THAT(out, HasSubstr("distance is spec's d"));
  EXPECT_EQ(
      Cli({"query", query, "--index=" + paper_addr, "--profile=radish"}, &out),
      1)
      << out;
  EXPECT_THAT(out, HasSubstr("the index's profile is paper"));
  EXPECT_THAT(out, HasSubstr("drop --profile"));
  ASSERT_EQ(paper({"query", query, "-k", "5", "--json"}, &out), 0) << out;
  std::vector<std::string> plain = results(out);
  ASSERT_EQ(plain.size(), 5u) << out;
  for (const std::string& r : plain) {
    if (Field(r, "id") == "e2e_blob") {
      EXPECT_GT(Number(r, "distance"), 0.1) << out;
    }
  }
  for (const char* w : {"0", "0.8"}) {
    ASSERT_EQ(paper({"query", query, "-k", "5", "--json", "--poses", "48",
                     "--weight_local", w},
                    &out),
              0)
        << out;
    std::vector<std::string> posed = results(out);
    ASSERT_EQ(posed.size(), 5u) << out;
    // ~0: the posed views are the stored ones up to pixel sampling
    // (describe.h), far below any other model's distance.
    EXPECT_EQ(Field(posed[0], "id"), "e2e_blob") << w << out;
    EXPECT_LT(Number(posed[0], "distance"), 1e-2) << w << out;
    EXPECT_LT(Number(posed[0], "distance"), 0.01 * Number(posed[1], "distance"))
        << w << out;
    EXPECT_NEAR(Number(posed[0], "d_global"), 0, 1e-9) << w << out;
  }
  paper_index.Signal(SIGTERM);
  paper_index.Wait(std::chrono::seconds(10));
}

// NN and FT (and ST) recomputed with plain loops from the written matrix.
// Real data, end to end: on the 40 dev meshes the default profile ranks
// better than the paper-exact configuration (DCG 0.725 against 0.672 and
// NN 0.775 against 0.650 when written; docs/retrieval.md has the full set).
TEST_F(StackE2eTest, TheDefaultProfileRanksBetterThanThePaperExactOne) {
  RADISH_REQUIRE_SHARED_DATA(dir);
  ASSERT_EQ(first_ingest_rc_, 0) << first_ingest_out_;
  auto metrics = [](const std::string& out) {
    const std::vector<std::string> lines = Lines(out);
    absl::StatusOr<std::vector<eval::Results>> parsed =
        lines.empty() ? absl::InvalidArgumentError("no output")
                      : eval::ParseResultsJson(lines.back());
    EXPECT_TRUE(parsed.ok() && parsed->size() == 1) << out;
    return parsed.ok() && !parsed->empty() ? (*parsed)[0].metrics
                                           : eval::Scores{};
  };
  std::string out;
  ASSERT_EQ(Cli({"eval", "--cla", root_ + "/dev40.cla", "--json"}, &out), 0)
      << out;
  const eval::Scores tuned = metrics(out);

  const std::string paper_addr =
      "127.0.0.1:" + std::to_string(testing::FreeLoopbackPort());
  testing::Subprocess paper_index(
      {RADISH_INDEX_BIN, "--listen=" + paper_addr,
       "--data=" + root_ + "/paper-eval-data", "--metrics_listen="},
      root_ + "/paper-eval-index.log");
  ASSERT_TRUE(WaitServing(paper_addr)) << "radish-index (paper)";
  ASSERT_EQ(Cli({"ingest", "--json", root_ + "/meshes", "--index=" + paper_addr,
                 "--profile=paper"},
                &out),
            0)
      << out;
  ASSERT_EQ(Cli({"eval", "--cla", root_ + "/dev40.cla", "--json",
                 "--index=" + paper_addr, "--profile=paper"},
                &out),
            0)
      << out;
  const eval::Scores paper = metrics(out);
  EXPECT_GT(tuned.dcg, paper.dcg + 0.02)
      << "default DCG " << tuned.dcg << ", paper " << paper.dcg;
  EXPECT_GE(tuned.nn, paper.nn);
  EXPECT_GT(tuned.ft, paper.ft);
  paper_index.Signal(SIGTERM);
  paper_index.Wait(std::chrono::seconds(10));
}

TEST_F(StackE2eTest, EvalMetricsMatchARecomputationFromTheMatrixFile) {
  RADISH_REQUIRE_SHARED_DATA(dir);
  ASSERT_EQ(first_ingest_rc_, 0) << first_ingest_out_;
  const std::string matrix_path = root_ + "/dev40.f32";
  std::string out;
  ASSERT_EQ(Cli({"eval", "--cla", root_ + "/dev40.cla", "--matrix", matrix_path,
                 "--json"},
                &out),
            0)
      << out;
  const std::vector<std::string> lines = Lines(out);
  ASSERT_FALSE(lines.empty());
  absl::StatusOr<std::vector<eval::Results>> parsed =
      eval::ParseResultsJson(lines.back());
  ASSERT_TRUE(parsed.ok()) << parsed.status() << "\n" << out;
  ASSERT_EQ(parsed->size(), 1u);
  const eval::Results& got = (*parsed)[0];
  EXPECT_EQ(got.queries, kModels);
  EXPECT_EQ(got.models, kModels);

  std::ifstream in(matrix_path, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
                          std::istreambuf_iterator<char>());
  ASSERT_EQ(bytes.size(), size_t{kModels} * kModels * 4);
  std::vector<float> d(kModels * kModels);
  std::memcpy(d.data(), bytes.data(), bytes.size());  // little-endian host
  auto at = [&](int i, int j) { return d[i * kModels + j]; };
  for (int i = 0; i < kModels; ++i) {
    EXPECT_EQ(at(i, i), 0.0f) << "row " << i;
    for (int j = 0; j < kModels; ++j) {
      EXPECT_TRUE(std::isfinite(at(i, j)));
      EXPECT_NEAR(at(i, j), at(j, i), 1e-6 * (1 + std::fabs(at(i, j))))
          << i << "," << j;
      if (i != j) {
        EXPECT_GT(at(i, j), 0.0f) << i << "," << j;
      }
    }
  }

  // Models are in class order: class of model i is i / kPerClass.
  double nn = 0, ft = 0, st = 0;
  for (int q = 0; q < kModels; ++q) {
    std::vector<int> others;
    for (int j = 0; j < kModels; ++j) {
      if (j != q) others.push_back(j);
    }
    std::stable_sort(others.begin(), others.end(),
                     [&](int a, int b) { return at(q, a) < at(q, b); });
    auto hit = [&](int j) { return j / kPerClass == q / kPerClass; };
    nn += hit(others[0]);
    int hits = 0;
    for (int r = 0; r < 2 * (kPerClass - 1); ++r) {
      hits += hit(others[r]);
      if (r == kPerClass - 2) ft += hits / double(kPerClass - 1);
    }
    st += hits / double(kPerClass - 1);
  }
  EXPECT_NEAR(got.metrics.nn, nn / kModels, 1e-9);
  EXPECT_NEAR(got.metrics.ft, ft / kModels, 1e-9);
  EXPECT_NEAR(got.metrics.st, st / kModels, 1e-9);
  // Shape retrieval beats chance (1/39 per slot) on real classes.
  EXPECT_GT(got.metrics.nn, 0.3);
}

// A baseline through the real binaries: the 40 meshes ingested with
// --descriptor d2 into an index of its own, evaluated with --descriptor d2.
// The matrix must be the in-process recomputation (DescribeBaseline on the
// same files, mean L1 over G divided by its largest pairwise value) and the
// metrics those of that matrix.
TEST_F(StackE2eTest,
       BaselineD2ThroughTheServicesMatchesAnInProcessRecomputation) {
  RADISH_REQUIRE_SHARED_DATA(dir);
  ASSERT_EQ(first_ingest_rc_, 0) << first_ingest_out_;
  const std::string d2_addr =
      "127.0.0.1:" + std::to_string(testing::FreeLoopbackPort());
  testing::Subprocess d2_index(
      {RADISH_INDEX_BIN, "--listen=" + d2_addr, "--data=" + root_ + "/d2-data",
       "--metrics_listen="},
      root_ + "/d2-index.log");
  ASSERT_TRUE(WaitServing(d2_addr)) << "radish-index (d2)";
  auto d2 = [&](std::vector<std::string> args, std::string* text) {
    args.push_back("--index=" + d2_addr);  // the last one counts
    return Cli(std::move(args), text);
  };
  std::string out;
  // The default profile's hybrid parameters do not apply to a baseline.
  ASSERT_EQ(
      d2({"ingest", "--json", "--descriptor", "d2", root_ + "/meshes"}, &out),
      0)
      << out;
  EXPECT_EQ(
      d2({"ingest", "--descriptor", "d2", "--grid", "2", root_ + "/meshes"},
         &out),
      2)
      << out;
  EXPECT_THAT(out, HasSubstr("takes only --align"));
  ASSERT_EQ(d2({"stats", "--json"}, &out), 0) << out;
  EXPECT_THAT(out, HasSubstr("radish-d2/1"));

  // Another descriptor on this index is refused, naming what it holds.
  for (const char* other : {"hybrid", "local", "shell"}) {
    EXPECT_EQ(d2({"eval", "--cla", root_ + "/dev40.cla", "--descriptor", other},
                 &out),
              1)
        << other << out;
    EXPECT_THAT(out, HasSubstr("radish-d2/1")) << other;
    EXPECT_THAT(out, HasSubstr("--descriptor d2")) << other;
  }
  EXPECT_EQ(d2({"query", "--id", models_[0], "--component", "local"}, &out), 1)
      << out;
  EXPECT_THAT(out, HasSubstr("no local component"));

  const std::string matrix_path = root_ + "/d2.f32";
  ASSERT_EQ(d2({"eval", "--cla", root_ + "/dev40.cla", "--descriptor", "d2",
                "--context_k", "0", "--matrix", matrix_path, "--json"},
               &out),
            0)
      << out;
  absl::StatusOr<std::vector<eval::Results>> parsed =
      eval::ParseResultsJson(Lines(out).back());
  ASSERT_TRUE(parsed.ok()) << parsed.status() << "\n" << out;
  const eval::Results& got = (*parsed)[0];
  EXPECT_EQ(got.label, "d2");
  EXPECT_EQ(got.queries, kModels);

  // The features in process, from the same files.
  std::map<std::string, fs::path> file_of;
  for (const auto& e : fs::directory_iterator(root_ + "/meshes")) {
    file_of[e.path().stem().string()] = e.path();
  }
  std::vector<std::vector<float>> features;
  for (const std::string& id : models_) {
    ReadOptions options;
    options.filename = file_of[id].filename().string();
    absl::StatusOr<Mesh> mesh =
        ReadMesh(testing::ReadFileOrDie(file_of[id].string()), options);
    ASSERT_TRUE(mesh.ok()) << id << ": " << mesh.status();
    absl::StatusOr<std::vector<float>> f = DescribeBaseline("d2", *mesh);
    ASSERT_TRUE(f.ok()) << id << ": " << f.status();
    features.push_back(*std::move(f));
  }
  auto mean_l1 = [&](int i, int j) {
    double s = 0;
    for (size_t v = 0; v < features[i].size(); ++v) {
      s += std::fabs(double{features[i][v]} - features[j][v]);
    }
    return s / features[i].size();
  };
  double m_g = 0;
  for (int i = 0; i < kModels; ++i) {
    for (int j = i + 1; j < kModels; ++j) m_g = std::max(m_g, mean_l1(i, j));
  }
  ASSERT_GT(m_g, 0);

  std::ifstream in(matrix_path, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
                          std::istreambuf_iterator<char>());
  ASSERT_EQ(bytes.size(), size_t{kModels} * kModels * 4);
  std::vector<float> d(kModels * kModels);
  std::memcpy(d.data(), bytes.data(), bytes.size());  // little-endian host
  std::vector<float> want(kModels * kModels);
  for (int i = 0; i < kModels; ++i) {
    for (int j = 0; j < kModels; ++j) {
      want[i * kModels + j] = static_cast<float>(mean_l1(i, j) / m_g);
      EXPECT_NEAR(d[i * kModels + j], want[i * kModels + j], 2e-5)
          << models_[i] << " " << models_[j];
    }
  }
  // d2's own distance integrates |ΔPDF| between the 64 vertices; the index's
  // mean L1 times range (4) is its trapezoid bound, exact where ΔPDF keeps
  // its sign, so the two agree closely and never cross.
  for (int i = 0; i < kModels; i += 7) {
    for (int j = i + 1; j < kModels; j += 5) {
      absl::StatusOr<double> own =
          BaselineDistance("d2", features[i], features[j]);
      ASSERT_TRUE(own.ok());
      EXPECT_LE(*own, 4 * mean_l1(i, j) * (1 + 1e-6)) << i << "," << j;
      EXPECT_GE(*own, 0.8 * 4 * mean_l1(i, j)) << i << "," << j;
    }
  }
  // NN and FT of the recomputed matrix (models are in class order).
  double nn = 0, ft = 0;
  for (int q = 0; q < kModels; ++q) {
    std::vector<int> others;
    for (int j = 0; j < kModels; ++j) {
      if (j != q) others.push_back(j);
    }
    std::stable_sort(others.begin(), others.end(), [&](int a, int b) {
      return want[q * kModels + a] < want[q * kModels + b];
    });
    auto hit = [&](int j) { return j / kPerClass == q / kPerClass; };
    nn += hit(others[0]);
    int hits = 0;
    for (int r = 0; r < kPerClass - 1; ++r) hits += hit(others[r]);
    ft += hits / double(kPerClass - 1);
  }
  EXPECT_NEAR(got.metrics.nn, nn / kModels, 1e-9);
  EXPECT_NEAR(got.metrics.ft, ft / kModels, 1e-9);
  EXPECT_GT(got.metrics.nn, 0.2);  // better than chance (1/39)

  // The default profile's contextual ranking applies to the baseline too.
  ASSERT_EQ(d2({"eval", "--cla", root_ + "/dev40.cla", "--descriptor", "d2",
                "--json"},
               &out),
            0)
      << out;
  d2_index.Signal(SIGTERM);
  d2_index.Wait(std::chrono::seconds(10));
}

// The quadratic-form twin: spider (cpca) records store z = Lᵀx with metric
// L2, so the eval matrix must be the paper's quadratic form divided by its
// largest pairwise value, from DescribeBaseline on the same files.
TEST_F(StackE2eTest,
       BaselineSpiderThroughTheServicesIsTheQuadraticFormDistance) {
  RADISH_REQUIRE_SHARED_DATA(dir);
  ASSERT_EQ(first_ingest_rc_, 0) << first_ingest_out_;
  const std::string addr =
      "127.0.0.1:" + std::to_string(testing::FreeLoopbackPort());
  testing::Subprocess index(
      {RADISH_INDEX_BIN, "--listen=" + addr, "--data=" + root_ + "/spider-data",
       "--metrics_listen="},
      root_ + "/spider-index.log");
  ASSERT_TRUE(WaitServing(addr)) << "radish-index (spider)";
  auto spider = [&](std::vector<std::string> args, std::string* text) {
    args.push_back("--index=" + addr);
    return Cli(std::move(args), text);
  };
  std::string out;
  ASSERT_EQ(spider({"ingest", "--descriptor", "spider", "--align", "cpca",
                    root_ + "/meshes"},
                   &out),
            0)
      << out;
  ASSERT_EQ(spider({"stats", "--json"}, &out), 0) << out;
  EXPECT_THAT(out, HasSubstr("radish-spider/2"));
  std::map<std::string, fs::path> file_of;
  for (const auto& e : fs::directory_iterator(root_ + "/meshes")) {
    file_of[e.path().stem().string()] = e.path();
  }
  // A query of the same kind under another alignment is another identity.
  EXPECT_NE(spider({"query", "--descriptor", "spider", "--align", "none",
                    file_of[models_[0]].string()},
                   &out),
            0)
      << out;
  EXPECT_THAT(out, HasSubstr("align=cpca")) << out;
  ASSERT_EQ(spider({"query", "--descriptor", "spider", "--align", "cpca",
                    file_of[models_[0]].string()},
                   &out),
            0)
      << out;
  EXPECT_THAT(out, HasSubstr(models_[0])) << out;
  const std::string matrix_path = root_ + "/spider.f32";
  ASSERT_EQ(
      spider({"eval", "--cla", root_ + "/dev40.cla", "--descriptor", "spider",
              "--context_k", "0", "--matrix", matrix_path, "--json"},
             &out),
      0)
      << out;
  absl::StatusOr<std::vector<eval::Results>> parsed =
      eval::ParseResultsJson(Lines(out).back());
  ASSERT_TRUE(parsed.ok()) << parsed.status() << "\n" << out;
  const eval::Results& got = (*parsed)[0];
  EXPECT_EQ(got.queries, kModels);

  std::vector<std::vector<float>> features;
  for (const std::string& id : models_) {
    ReadOptions options;
    options.filename = file_of[id].filename().string();
    absl::StatusOr<Mesh> mesh =
        ReadMesh(testing::ReadFileOrDie(file_of[id].string()), options);
    ASSERT_TRUE(mesh.ok()) << id << ": " << mesh.status();
    absl::StatusOr<std::vector<float>> f =
        DescribeBaseline("spider", *mesh, {.align = Alignment::kCpca});
    ASSERT_TRUE(f.ok()) << id << ": " << f.status();
    features.push_back(*std::move(f));
  }
  std::vector<double> qf(kModels * kModels, 0);
  double m = 0;
  for (int i = 0; i < kModels; ++i) {
    for (int j = 0; j < kModels; ++j) {
      absl::StatusOr<double> d =
          BaselineDistance("spider", features[i], features[j]);
      ASSERT_TRUE(d.ok()) << d.status();
      qf[i * kModels + j] = *d;
      m = std::max(m, *d);
    }
  }
  ASSERT_GT(m, 0);
  std::ifstream in(matrix_path, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
                          std::istreambuf_iterator<char>());
  ASSERT_EQ(bytes.size(), size_t{kModels} * kModels * 4);
  std::vector<float> d(kModels * kModels);
  std::memcpy(d.data(), bytes.data(), bytes.size());  // little-endian host
  for (int i = 0; i < kModels; ++i) {
    for (int j = 0; j < kModels; ++j) {
      EXPECT_NEAR(d[i * kModels + j], qf[i * kModels + j] / m, 1e-4)
          << models_[i] << " " << models_[j];
    }
  }
  // NN of the quadratic-form matrix (models are in class order).
  double nn = 0;
  for (int q = 0; q < kModels; ++q) {
    int best = q == 0 ? 1 : 0;
    for (int j = 0; j < kModels; ++j) {
      if (j != q && qf[q * kModels + j] < qf[q * kModels + best]) best = j;
    }
    nn += best / kPerClass == q / kPerClass;
  }
  EXPECT_NEAR(got.metrics.nn, nn / kModels, 1.5 / kModels)
      << "at most one near-tie may flip";
  index.Signal(SIGTERM);
  index.Wait(std::chrono::seconds(10));
}

TEST_F(StackE2eTest, StatsCountsTheModelsAndDeleteRemovesOne) {
  RADISH_REQUIRE_SHARED_DATA(dir);
  ASSERT_EQ(first_ingest_rc_, 0) << first_ingest_out_;
  EXPECT_EQ(StoredCount(), kModels);
  std::string out;
  ASSERT_EQ(Cli({"delete", models_[0]}, &out), 0) << out;
  EXPECT_EQ(StoredCount(), kModels - 1);
  // Unknown ids: nothing is deleted.
  EXPECT_EQ(Cli({"delete", models_[1], "no-such-model"}, &out), 1) << out;
  EXPECT_THAT(out, HasSubstr("no-such-model"));
  EXPECT_EQ(StoredCount(), kModels - 1);
  // Resumable: ingesting the folder again stores only the missing one.
  ASSERT_EQ(Cli({"ingest", "--json", root_ + "/meshes"}, &out), 0) << out;
  const std::string summary = LastJsonWith(out, "ingested");
  EXPECT_EQ(Number(summary, "ingested"), 1) << summary;
  EXPECT_EQ(Number(summary, "skipped"), kModels - 1) << summary;
  EXPECT_EQ(StoredCount(), kModels);
}

// Ctrl-C during a long ingest (all of shapes-dev, into an index of its own):
// whatever the moment, the summary comes out and what it counts as ingested
// is exactly what the index holds.
TEST_F(StackE2eTest, InterruptKeepsEverythingAcknowledged) {
  RADISH_REQUIRE_SHARED_DATA(dir);
  const std::string addr =
      "127.0.0.1:" + std::to_string(testing::FreeLoopbackPort());
  testing::Subprocess index({RADISH_INDEX_BIN, "--listen=" + addr,
                             "--data=" + root_ + "/data-interrupt"},
                            root_ + "/index-interrupt.log");
  ASSERT_TRUE(WaitServing(addr));
  const std::string log = root_ + "/ingest-interrupt.log";
  testing::Subprocess ingest(
      {RADISH_CLI_BIN, "--extractor=" + extractor_addr_, "--index=" + addr,
       "ingest", "--json", dir + "/meshes"},
      log);
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  ingest.Signal(SIGINT);
  const std::optional<int> rc = ingest.Wait(std::chrono::seconds(60));
  ASSERT_TRUE(rc.has_value());
  std::ifstream in(log);
  const std::string out((std::istreambuf_iterator<char>(in)),
                        std::istreambuf_iterator<char>());
  EXPECT_TRUE(*rc == 130 || *rc == 0) << *rc << "\n" << out;
  const std::string summary = LastJsonWith(out, "ingested");
  ASSERT_FALSE(summary.empty()) << out;
  EXPECT_EQ(Number(summary, "failed"), 0) << summary;
  EXPECT_EQ(Field(summary, "interrupted"), *rc == 130 ? "true" : "false");
  std::string stats;
  ASSERT_EQ(testing::RunCommand(
                {RADISH_CLI_BIN, "--index=" + addr, "stats", "--json"}, &stats),
            0)
      << stats;
  EXPECT_EQ(Number(LastJsonWith(stats, "count"), "count"),
            Number(summary, "ingested"))
      << summary;
  index.Signal(SIGTERM);
  index.Wait(std::chrono::seconds(10));
}

TEST(StackErrors, UnreachableIndexNamesTheAddress) {
  const std::string addr =
      "127.0.0.1:" + std::to_string(testing::FreeLoopbackPort());
  const std::string mesh = ::testing::TempDir() + "/unreachable.obj";
  std::ofstream(mesh) << testing::WriteObj(testing::Box({1, 1, 1}));
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"stats"},
        std::vector<std::string>{"ingest", mesh},
        std::vector<std::string>{"query", "--id", "x"},
        std::vector<std::string>{"delete", "x"}}) {
    std::vector<std::string> argv = {RADISH_CLI_BIN, "--index=" + addr,
                                     "--deadline_s=3"};
    argv.insert(argv.end(), args.begin(), args.end());
    std::string out;
    EXPECT_EQ(testing::RunCommand(argv, &out), 1) << args[0] << ": " << out;
    EXPECT_THAT(out, HasSubstr(addr)) << args[0];
    EXPECT_THAT(out, HasSubstr("radish-index --listen")) << args[0];
  }
}

}  // namespace
}  // namespace radish
