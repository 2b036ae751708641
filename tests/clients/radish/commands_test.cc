// The CLI's commands as library functions (clients/radish/commands.h), run
// with an options struct and string streams against the real
// ExtractorService and IndexService, in process on free loopback ports:
// output, messages and exit codes, as `radish` prints them.
#include "clients/radish/commands.h"

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "clients/radish/cli_common.h"
#include "clients/radish/ingest_pipeline.h"
#include "clients/radish/ingest_report.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "index/index.h"
#include "nlohmann/json.hpp"
#include "tests/testing/in_process_services.h"
#include "tests/testing/mesh_factory.h"
#include "tests/testing/mesh_writers.h"

namespace radish::cli {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;
using Json = nlohmann::json;

// What a command printed and returned.
struct Result {
  int code = -1;
  std::string out;
  std::string err;
};

template <typename Options>
Result Capture(int (*command)(const Options&, const Args&, const CommandIo&),
               const Options& options, const Args& args) {
  std::ostringstream out, err;
  Result r;
  r.code = command(options, args, CommandIo{out, err});
  r.out = out.str();
  r.err = err.str();
  return r;
}

// The lines of `text` that are JSON objects, parsed.
std::vector<Json> JsonLines(const std::string& text) {
  std::vector<Json> lines;
  for (absl::string_view l : absl::StrSplit(text, '\n', absl::SkipEmpty())) {
    if (l.front() == '{') lines.push_back(Json::parse(l));
  }
  return lines;
}

class CommandsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    root_ = fs::path(::testing::TempDir()) /
            absl::StrCat("radish_commands_", info->name());
    fs::remove_all(root_);
    fs::create_directories(root_ / "meshes");
    ASSERT_TRUE(services_.Start((root_ / "data").string()).ok());
    common_.services.extractor = services_.extractor_address();
    common_.services.index = services_.index_address();
    common_.services.deadline_s = 30;
    common_.profile.width = 64;  // small views: quick on the CPU renderer
  }

  void TearDown() override { fs::remove_all(root_); }

  // Writes `bytes` to root_/rel and returns its path.
  std::string WriteFile(const std::string& rel, const std::string& bytes) {
    const fs::path path = root_ / rel;
    fs::create_directories(path.parent_path());
    std::ofstream(path, std::ios::binary) << bytes;
    return path.string();
  }

  // root_/meshes with three meshes of three formats and a file of notes.
  std::string MeshFolder() {
    WriteFile("meshes/sphere.obj", testing::WriteObj(testing::Icosphere(1)));
    WriteFile("meshes/box.off", testing::WriteOff(testing::Box({1, 2, 3})));
    WriteFile("meshes/sub/torus.stl",
              testing::WriteStlBinary(testing::Torus(1, 0.3, 12, 6)));
    WriteFile("meshes/notes.txt", "not a mesh\n");
    return (root_ / "meshes").string();
  }

  IngestOptions Ingest(bool json = true) const {
    IngestOptions o;
    o.common = common_;
    o.common.json = json;
    return o;
  }
  QueryOptions Query() const {
    QueryOptions o;
    o.common = common_;
    o.common.json = true;
    o.k = 3;
    return o;
  }
  int StoredCount() {
    CommonOptions o = common_;
    o.json = true;
    const Result r = Capture(&RunStats, o, {});
    EXPECT_EQ(r.code, 0) << r.err;
    return JsonLines(r.out).at(0).at("count").get<int>();
  }

  fs::path root_;
  CommonOptions common_;
  testing::InProcessServices services_;
};

TEST_F(CommandsTest, IngestStoresAGeneratedFolderAndARerunSkipsIt) {
  const std::string folder = MeshFolder();
  Result r = Capture(&RunIngest, Ingest(), {folder});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  std::vector<Json> lines = JsonLines(r.out);
  ASSERT_EQ(lines.size(), 4u) << r.out;  // three events and the summary
  for (int i = 0; i < 3; ++i) EXPECT_EQ(lines[i]["event"], "ingested");
  const Json& summary = lines.back();
  EXPECT_EQ(summary["ingested"], 3) << summary;
  EXPECT_EQ(summary["skipped"], 0);
  EXPECT_EQ(summary["failed"], 0);
  EXPECT_EQ(summary["not_sent"], 0);
  EXPECT_EQ(summary["interrupted"], false);
  EXPECT_EQ(summary["not_meshes"], Json({{".txt", 1}}));
  EXPECT_EQ(summary["failures"], Json::array());
  // The layout scripts grep, separators included.
  EXPECT_THAT(r.out, HasSubstr("\"not_meshes\": {\".txt\": 1}, "));
  EXPECT_EQ(StoredCount(), 3);

  // Resumable: the text form says the same in words.
  r = Capture(&RunIngest, Ingest(/*json=*/false), {folder});
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_THAT(r.out, HasSubstr("skipped sphere ("));
  EXPECT_THAT(r.out, HasSubstr("ingested 0, skipped 3 (already stored)"));
  EXPECT_THAT(r.out, HasSubstr("1 files in the folders are not meshes"));
  EXPECT_EQ(StoredCount(), 3);
}

TEST_F(CommandsTest, IngestReadsGlbAndGltfAndNamesAnExternalBuffer) {
  const testing::GltfScene box = testing::OneMeshScene(testing::Box({1, 2, 3}));
  WriteFile("gltf/box.glb", testing::WriteGlb(box));
  WriteFile("gltf/inline.gltf", testing::WriteGltfDataUri(box));
  std::string bin;
  WriteFile("gltf/external.gltf",
            testing::WriteGltfExternal(box, "external.bin", &bin));
  WriteFile("gltf/external.bin", bin);
  const Result r = Capture(&RunIngest, Ingest(), {(root_ / "gltf").string()});
  EXPECT_EQ(r.code, 1) << r.out << r.err;  // one item failed
  const Json summary = JsonLines(r.out).back();
  EXPECT_EQ(summary["ingested"], 2) << summary;
  EXPECT_EQ(summary["failed"], 1) << summary;
  EXPECT_EQ(summary["not_meshes"], Json({{".bin", 1}})) << summary;
  EXPECT_THAT(r.out, HasSubstr("external file")) << r.out;
  EXPECT_EQ(StoredCount(), 2);
}

TEST_F(CommandsTest, IngestForceReplacesAndRelpathIdsKeepTheFolders) {
  const std::string folder = MeshFolder();
  ASSERT_EQ(Capture(&RunIngest, Ingest(), {folder}).code, 0);
  IngestOptions force = Ingest();
  force.force = true;
  Result r = Capture(&RunIngest, force, {folder});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_EQ(JsonLines(r.out).back()["ingested"], 3) << r.out;
  EXPECT_EQ(StoredCount(), 3);

  IngestOptions relpath = Ingest();
  relpath.id_from = "relpath";
  relpath.id_prefix = "p/";
  r = Capture(&RunIngest, relpath, {folder});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  std::vector<std::string> ids;
  for (const Json& line : JsonLines(r.out)) {
    if (line.contains("event")) ids.push_back(line["id"]);
  }
  EXPECT_THAT(
      ids, ::testing::UnorderedElementsAre("p/box", "p/sphere", "p/sub/torus"));
  EXPECT_EQ(StoredCount(), 6);
}

// The pipeline itself: an interruption before anything is sent sends
// nothing, and everything counts as not sent rather than failed.
TEST_F(CommandsTest, AnInterruptedPipelineSendsNothingAndSaysSo) {
  MeshFolder();
  const std::vector<IngestItem> items = {
      {(root_ / "meshes/sphere.obj").string(), "sphere"},
      {(root_ / "meshes/box.off").string(), "box"}};
  std::ostringstream out;
  IngestReport report(out, /*json=*/false, /*terminal=*/false);
  report.Start(&items, 2);
  absl::StatusOr<ChosenProfile> chosen =
      ChooseProfile(common_.profile, nullptr);
  ASSERT_TRUE(chosen.ok()) << chosen.status();
  ExtractorClient extractor = MakeExtractorClient(common_, *chosen);
  IndexClient index = MakeIndexClient(common_.services);
  const std::atomic<bool> interrupted{true};
  IngestPipelineOptions options;
  absl::StatusOr<v1::DescriptorParams> params =
      ParamsFrom(common_.profile, *chosen);
  ASSERT_TRUE(params.ok()) << params.status();
  options.params = *params;
  options.interrupted = &interrupted;
  IngestPipeline pipeline(&extractor, &index, &items, {0, 1}, &report, options);
  const IngestPipeline::Outcome outcome = pipeline.Run();
  EXPECT_TRUE(outcome.interrupted);
  EXPECT_EQ(outcome.not_sent, 2);
  EXPECT_EQ(report.failed(), 0);
  report.Summary(outcome.not_sent, outcome.interrupted);
  EXPECT_THAT(out.str(), StartsWith("interrupted: ingested 0, skipped 0"));
  EXPECT_THAT(out.str(), HasSubstr("2 files not sent; run the same command "
                                   "again to go on"));
  EXPECT_EQ(StoredCount(), 0);
}

TEST_F(CommandsTest, IngestReportsBadInputAndGoesOn) {
  WriteFile("mixed/good.obj", testing::WriteObj(testing::Icosphere(1)));
  const std::string bad = WriteFile("mixed/bad.off", "OFF\n3 1 0\n0 0 0\n");
  const std::string missing = (root_ / "no-such-folder").string();
  Result r =
      Capture(&RunIngest, Ingest(), {(root_ / "mixed").string(), missing});
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  const Json summary = JsonLines(r.out).back();
  EXPECT_EQ(summary["ingested"], 1) << summary;
  EXPECT_EQ(summary["failed"], 2) << summary;
  std::vector<std::string> failed;
  for (const Json& f : summary["failures"]) failed.push_back(f["path"]);
  EXPECT_THAT(failed, ::testing::UnorderedElementsAre(bad, missing));
  EXPECT_THAT(r.out, HasSubstr("no such file or folder"));

  // Only a missing folder: nothing to send, still a failure.
  r = Capture(&RunIngest, Ingest(/*json=*/false), {missing});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.out, HasSubstr("failed no-such-folder (" + missing +
                               "): no such file or folder"));
  // An empty folder holds no mesh.
  fs::create_directories(root_ / "empty");
  r = Capture(&RunIngest, Ingest(), {(root_ / "empty").string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(
      r.err,
      "radish ingest: no mesh files (.off .obj .ply .stl .glb .gltf) found\n");

  // Usage errors, before any call.
  r = Capture(&RunIngest, Ingest(), {});
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, StartsWith("radish ingest: name at least one mesh file"));
  IngestOptions by_path = Ingest();
  by_path.id_from = "path";
  r = Capture(&RunIngest, by_path, {(root_ / "mixed").string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err,
              HasSubstr("--id_from must be stem or relpath, not 'path'"));
  EXPECT_EQ(r.out, "");
}

TEST_F(CommandsTest, QueryByMeshAndById) {
  const std::string folder = MeshFolder();
  ASSERT_EQ(Capture(&RunIngest, Ingest(), {folder}).code, 0);

  Result r = Capture(&RunQuery, Query(), {folder + "/sphere.obj"});
  ASSERT_EQ(r.code, 0) << r.err;
  std::vector<Json> results = JsonLines(r.out);
  ASSERT_EQ(results.size(), 3u) << r.out;
  EXPECT_EQ(results[0]["id"], "sphere");
  EXPECT_EQ(results[0]["rank"], 1);
  EXPECT_NEAR(results[0]["distance"].get<double>(), 0, 1e-9);
  EXPECT_THAT(r.out, StartsWith("{\"rank\": 1, \"id\": \"sphere\", "));

  QueryOptions by_id = Query();
  by_id.id = "box";
  by_id.common.json = false;
  by_id.exact = true;
  r = Capture(&RunQuery, by_id, {});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<std::string> table =
      absl::StrSplit(r.out, '\n', absl::SkipEmpty());
  // The ranking, the header and three results.
  ASSERT_EQ(table.size(), 5u) << r.out;
  EXPECT_THAT(table[0], StartsWith("ranking: hybrid"));
  EXPECT_THAT(table[1], HasSubstr("rank  id"));
  EXPECT_THAT(table[1], HasSubstr("d_global"));
  EXPECT_THAT(table[2], StartsWith("    1  box "));

  // Refusals: an unknown id (the index's NotFound), bad options (usage).
  by_id.id = "no-such-model";
  r = Capture(&RunQuery, by_id, {});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("no-such-model"));
  EXPECT_THAT(r.err, Not(HasSubstr("hint:")));
  QueryOptions bad = Query();
  bad.k = 0;
  r = Capture(&RunQuery, bad, {folder + "/sphere.obj"});
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, StartsWith("radish query: -k must be at least 1\n"));
  r = Capture(&RunQuery, Query(), {});
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("name a mesh file, --id ID or --ids FILE"));
}

// Descriptors of other parameters are refused by the index, and the CLI
// says what to do about it.
// Several queries in one call: mesh files, --id and an --ids file, one
// result list each in order, tagged; a mesh that cannot be described and an
// unknown id fail alone, and the exit status says some failed.
TEST_F(CommandsTest, SeveralQueriesAnswerEachInOrder) {
  const std::string folder = MeshFolder();
  ASSERT_EQ(Capture(&RunIngest, Ingest(), {folder}).code, 0);
  const std::string ids = WriteFile("ids.txt", "# stored ids\nbox\n\ntorus\n");
  const std::string bad = WriteFile("bad.off", "OFF\n3 1 0\n0 0 0\n");
  QueryOptions query = Query();
  query.ids_file = ids;
  query.id = "sphere";
  Result r = Capture(&RunQuery, query, {folder + "/box.off", bad});
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  std::vector<std::string> order;  // each query's name, once, in order
  std::map<std::string, std::vector<Json>> by_query;
  for (const Json& line : JsonLines(r.out)) {
    const std::string q = line.at("query");
    if (order.empty() || order.back() != q) order.push_back(q);
    by_query[q].push_back(line);
  }
  EXPECT_THAT(order, ::testing::ElementsAre(folder + "/box.off", bad, "sphere",
                                            "box", "torus"));
  EXPECT_THAT(by_query[bad].at(0).at("error").get<std::string>(),
              HasSubstr("bad.off"));
  for (const char* q : {"sphere", "box", "torus"}) {
    ASSERT_EQ(by_query[q].size(), 3u) << q << r.out;
    EXPECT_EQ(by_query[q][0]["id"], q);
    EXPECT_EQ(by_query[q][0]["rank"], 1);
  }
  EXPECT_EQ(by_query[folder + "/box.off"].at(0)["id"], "box");

  // All good: 0, and the text form heads each list with its query.
  query.ids_file = "";
  query.common.json = false;
  r = Capture(&RunQuery, query, {folder + "/box.off"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, StartsWith("query " + folder + "/box.off\nranking: "));
  EXPECT_THAT(r.out, HasSubstr("\nquery sphere\n rank  id"));
  // An unknown id fails alone.
  query.id = "no-such-model";
  r = Capture(&RunQuery, query, {folder + "/box.off"});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("radish query: no-such-model: "));
  EXPECT_THAT(r.out, HasSubstr("    1  box "));
  // An --ids file that cannot be read, or holds no id: usage.
  query.id = "";
  query.ids_file = (root_ / "no-such-file").string();
  EXPECT_EQ(Capture(&RunQuery, query, {}).code, 2);
  query.ids_file = WriteFile("empty.txt", "# nothing\n");
  r = Capture(&RunQuery, query, {});
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("none holds an id"));
}

// list pages through the ids in order; export writes every item and
// descriptor, and import brings them back bit for bit without describing.
TEST_F(CommandsTest, ListExportAndImportRoundTripEveryItem) {
  ASSERT_EQ(Capture(&RunIngest, Ingest(), {MeshFolder()}).code, 0);
  ListOptions list;
  list.common = common_;
  list.common.json = true;
  list.limit = 2;
  Result r = Capture(&RunList, list, {});
  ASSERT_EQ(r.code, 0) << r.err;
  std::vector<Json> lines = JsonLines(r.out);
  ASSERT_EQ(lines.size(), 3u) << r.out;
  EXPECT_EQ(lines[0]["id"], "box");
  EXPECT_EQ(lines[1]["id"], "sphere");
  EXPECT_EQ(lines[0]["metadata"]["path"], (root_ / "meshes/box.off").string());
  EXPECT_EQ(lines[2]["next_after"], "sphere");
  list.after = "sphere";
  list.limit = 0;
  list.common.json = false;
  r = Capture(&RunList, list, {});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, StartsWith("torus  bytes="));
  EXPECT_THAT(r.out,
              HasSubstr("  format=stl  path=" +
                        (root_ / "meshes/sub/torus.stl").string() + "\n"));
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1);

  std::map<std::string, index::DescriptorRecord> before;
  for (const char* id : {"box", "sphere", "torus"}) {
    before[id] = *services_.index().Get(id);
  }
  CommonOptions out = common_;
  out.out = (root_ / "export").string();
  r = Capture(&RunExport, out, {});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "exported 3 models to " + out.out + "\n");
  EXPECT_TRUE(fs::exists(root_ / "export/g.npy"));
  // Never over an existing export.
  EXPECT_EQ(Capture(&RunExport, out, {}).code, 2);

  ASSERT_EQ(Capture(&RunDelete, common_, {"box", "sphere", "torus"}).code, 0);
  ImportOptions import;
  import.common = common_;
  r = Capture(&RunImport, import, {out.out});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_EQ(r.out, "imported 3 models\n");
  for (const auto& [id, want] : before) {
    absl::StatusOr<index::DescriptorRecord> got = services_.index().Get(id);
    ASSERT_TRUE(got.ok()) << id;
    EXPECT_EQ(got->descriptor.version, want.descriptor.version);
    EXPECT_EQ(got->descriptor.params, want.descriptor.params);
    EXPECT_EQ(got->descriptor.g, want.descriptor.g) << id;  // bit for bit
    EXPECT_EQ(got->descriptor.l, want.descriptor.l) << id;
    EXPECT_EQ(got->metadata, want.metadata) << id;  // payload and facts
  }
  // Stored ids are refused, each named, unless --force.
  r = Capture(&RunImport, import, {out.out});
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.out, "imported 0 models, 3 failed\n");
  EXPECT_THAT(r.err, HasSubstr("radish import: box: "));
  import.force = true;
  EXPECT_EQ(Capture(&RunImport, import, {out.out}).code, 0);

  // A folder of other records is refused before anything is sent.
  fs::copy(out.out, root_ / "other", fs::copy_options::recursive);
  Json manifest = Json::parse(std::ifstream(root_ / "other/manifest.json"));
  manifest["record"]["params"]["grid"] = 4;
  std::ofstream(root_ / "other/manifest.json", std::ios::trunc)
      << manifest.dump();
  r = Capture(&RunImport, import, {(root_ / "other").string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("grid=4"));
  // Not an export at all: usage.
  r = Capture(&RunImport, import, {(root_ / "meshes").string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("not a radish export"));
  // A truncated array is named.
  fs::resize_file(root_ / "other/g.npy", 200);
  manifest["record"]["params"]["grid"] = 2;
  std::ofstream(root_ / "other/manifest.json", std::ios::trunc)
      << manifest.dump();
  r = Capture(&RunImport, import, {(root_ / "other").string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("g.npy"));
  EXPECT_EQ(StoredCount(), 3);
}

// Folder ingest takes the formats read through assimp too (a COLLADA file
// the test writes), and the payload names the format.
TEST_F(CommandsTest, IngestReadsColladaThroughAssimp) {
  WriteFile("scenes/ico.dae", testing::WriteDae(testing::Icosphere(1)));
  WriteFile("scenes/readme.md", "not a mesh\n");
  Result r = Capture(&RunIngest, Ingest(), {(root_ / "scenes").string()});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_EQ(JsonLines(r.out).back()["ingested"], 1) << r.out;
  absl::StatusOr<index::DescriptorRecord> stored = services_.index().Get("ico");
  ASSERT_TRUE(stored.ok()) << stored.status();
  ListOptions list;
  list.common = common_;
  list.common.json = true;
  r = Capture(&RunList, list, {});
  ASSERT_EQ(r.code, 0);
  EXPECT_EQ(JsonLines(r.out).at(0)["metadata"]["format"], "dae");
  EXPECT_EQ(JsonLines(r.out).at(0)["triangles"], 80);
}

// A tagged collection: ingest stores format, size and tags (--tag for all,
// --tags for each id); a filtered query returns exactly the matching items
// in the unfiltered exact order, with their payloads.
TEST_F(CommandsTest, TaggedIngestAndFilteredQueries) {
  const std::string folder = MeshFolder();
  WriteFile("meshes/box2.off", testing::WriteOff(testing::Box({1, 1, 3})));
  WriteFile("meshes/ball.obj", testing::WriteObj(testing::Icosphere(2)));
  const std::string csv =
      WriteFile("tags.csv",
                "id,class,licence\nbox,crate,cc0\nbox2,crate,\n"
                "sphere,ball,cc-by\nball,ball,cc0\ntorus,ring,cc0\n");
  IngestOptions ingest = Ingest();
  ingest.tags = {"source=test"};
  ingest.tags_file = csv;
  Result r = Capture(&RunIngest, ingest, {folder});
  ASSERT_EQ(r.code, 0) << r.out << r.err;

  QueryOptions all = Query();
  all.k = 5;
  all.exact = true;
  all.common.profile.context_k = 0;
  r = Capture(&RunQuery, all, {folder + "/box.off"});
  ASSERT_EQ(r.code, 0) << r.err;
  std::vector<std::string> order;
  for (const Json& line : JsonLines(r.out)) order.push_back(line["id"]);
  ASSERT_EQ(order.size(), 5u);

  const std::map<std::string, std::pair<std::string, std::string>> tags = {
      {"box", {"crate", "cc0"}},
      {"box2", {"crate", ""}},
      {"sphere", {"ball", "cc-by"}},
      {"ball", {"ball", "cc0"}},
      {"torus", {"ring", "cc0"}}};
  QueryOptions filtered = all;
  filtered.exact = false;
  filtered.payload = true;
  filtered.filters = {"class=crate", "class=ring", "licence=cc0"};
  r = Capture(&RunQuery, filtered, {folder + "/box.off"});
  ASSERT_EQ(r.code, 0) << r.err;
  std::vector<std::string> want;  // brute force over the exact order
  for (const std::string& id : order) {
    const auto& [cls, licence] = tags.at(id);
    if ((cls == "crate" || cls == "ring") && licence == "cc0") {
      want.push_back(id);
    }
  }
  std::vector<std::string> got;
  for (const Json& line : JsonLines(r.out)) {
    got.push_back(line["id"]);
    const Json& m = line.at("metadata");
    EXPECT_EQ(m["source"], "test");
    EXPECT_EQ(m["licence"], "cc0");
    EXPECT_THAT(m["format"].get<std::string>(), ::testing::AnyOf("off", "stl"));
    EXPECT_GT(std::stoll(m["bytes"].get<std::string>()), 0);
  }
  EXPECT_EQ(got, want);
  EXPECT_THAT(got, ::testing::ElementsAre("box", "torus"));

  // Bad tags and filters are usage errors, before anything is stored.
  ingest.tags = {"path=/x"};
  r = Capture(&RunIngest, ingest, {folder});
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("'path' is set by ingest itself"));
  ingest.tags = {};
  ingest.tags_file = WriteFile("bad.csv", "name,class\nbox,crate\n");
  r = Capture(&RunIngest, ingest, {folder});
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("the header must be id,key"));
  filtered.filters = {"class"};
  r = Capture(&RunQuery, filtered, {folder + "/box.off"});
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("--filter 'class' is not key=value"));
}

// Another profile than the index's is refused before anything is described,
// naming both; the index's own takes no flags at all (next test).
TEST_F(CommandsTest, AQueryOfAnotherProfileIsRefusedNamingBoth) {
  ASSERT_EQ(Capture(&RunIngest, Ingest(), {MeshFolder()}).code, 0);
  QueryOptions paper = Query();
  paper.common.profile.profile = "paper";
  Result r =
      Capture(&RunQuery, paper, {(root_ / "meshes/sphere.obj").string()});
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_THAT(r.err, HasSubstr("the index's profile is custom"));
  EXPECT_THAT(r.err, HasSubstr("align=none,views=13]; drop --profile"));
  EXPECT_EQ(r.out, "");
  IngestOptions ingest = Ingest();
  ingest.common.profile.profile = "paper";
  r = Capture(&RunIngest, ingest, {(root_ / "meshes").string()});
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_THAT(r.err, HasSubstr("the index's profile is custom"));
  EXPECT_EQ(StoredCount(), 3);
}

// The index owns its configuration: created with a profile (as
// radish-index --profile does), it is filled and searched by commands
// given no descriptor or ranking flag at all, which take every parameter
// (here a width no named profile has) and the ranking from it.
TEST_F(CommandsTest, AnIndexsProfileIsWhatCommandsWithoutFlagsUse) {
  DescriptorParams params;  // spec's, at a width of 64 for speed
  params.image_size = 64;
  ASSERT_TRUE(services_.index()
                  .SetProfile({.name = "small",
                               .version = kDescriptorVersion,
                               .params = ParamsKey(params),
                               .weight_local = 0.7,
                               .context_k = 2})
                  .ok());
  common_.profile = ProfileOptions{};  // no flags
  const std::string folder = MeshFolder();
  Result r = Capture(&RunIngest, Ingest(), {folder});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_EQ(StoredCount(), 3);
  const index::IndexStats stats = services_.index().Stats();
  ASSERT_TRUE(stats.identity.has_value());
  EXPECT_EQ(stats.identity->params, ParamsKey(params));

  QueryOptions query = Query();
  query.common.json = false;
  r = Capture(&RunQuery, query, {folder + "/box.off"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, StartsWith("ranking: hybrid, local weight w 0.7, global "
                                "normalisation; contextual over k = 2 "
                                "neighbours: distance is d / sqrt(r_query "
                                "r_item)"));
  EXPECT_THAT(r.out, HasSubstr("  box "));
  // Flags still override the index's ranking, and the line says so.
  query.common.profile.context_k = 0;
  query.common.profile.weight_local = 0.5;
  query.id = "box";
  r = Capture(&RunQuery, query, {});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, StartsWith("ranking: hybrid, local weight w 0.5, global "
                                "normalisation; distance is spec's d\n"));
}

TEST_F(CommandsTest, StatsAndDelete) {
  ASSERT_EQ(Capture(&RunIngest, Ingest(), {MeshFolder()}).code, 0);
  CommonOptions json = common_;
  json.json = true;
  Result r = Capture(&RunStats, json, {});
  ASSERT_EQ(r.code, 0) << r.err;
  const Json stats = JsonLines(r.out).at(0);
  EXPECT_EQ(stats["count"], 3);
  EXPECT_EQ(stats["address"], services_.index_address());
  EXPECT_EQ(stats["data_dir"], (root_ / "data").string());
  EXPECT_THAT(r.out, StartsWith("{\"count\": 3, \"descriptor_version\": "));
  r = Capture(&RunStats, common_, {});
  ASSERT_EQ(r.code, 0);
  EXPECT_THAT(
      r.out, StartsWith("radish-index at " + services_.index_address() + "\n"));
  EXPECT_THAT(r.out, HasSubstr("  models       3\n"));
  // Filled with width 64, which no named profile has.
  EXPECT_THAT(r.out, HasSubstr("  profile      custom (w 0.5, no contextual "
                               "ranking)\n"));
  EXPECT_EQ(stats["profile"]["name"], "custom");
  EXPECT_EQ(stats["profile"]["descriptor_kind"], "hybrid");
  r = Capture(&RunStats, common_, {"extra"});
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("unexpected argument 'extra'"));

  r = Capture(&RunDelete, common_, {"box"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "deleted 1 model\n");
  r = Capture(&RunDelete, json, {"sphere", "torus"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "{\"deleted\": 2}\n");
  // All or nothing.
  ASSERT_EQ(Capture(&RunIngest, Ingest(), {(root_ / "meshes").string()}).code,
            0);
  r = Capture(&RunDelete, common_, {"box", "no-such-model"});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("no-such-model"));
  EXPECT_THAT(r.err, HasSubstr("(nothing was deleted)"));
  EXPECT_EQ(StoredCount(), 3);
  EXPECT_EQ(Capture(&RunDelete, common_, {}).code, 2);
}

// An id with a quote, a backslash and a newline in it comes out of every
// --json line escaped, and reads back as itself.
TEST_F(CommandsTest, JsonEscapesIdsAndPaths) {
  const std::string stem = "odd \"name\" \\ two\nlines";
  const std::string mesh = WriteFile("odd/" + stem + ".obj",
                                     testing::WriteObj(testing::Icosphere(1)));
  CommonOptions json = common_;
  json.json = true;
  Result r = Capture(&RunDescribe, json, {mesh});
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_EQ(JsonLines(r.out).size(), 1u) << r.out;  // the newline escaped
  EXPECT_THAT(r.out,
              StartsWith("{\"id\": \"odd \\\"name\\\" \\\\ two\\nlines\", "));
  const Json described = JsonLines(r.out).at(0);
  EXPECT_EQ(described["id"], stem);
  EXPECT_EQ(described["triangles"], 80);
  EXPECT_FALSE(described["global"].empty());

  r = Capture(&RunIngest, Ingest(), {mesh});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  std::vector<Json> lines = JsonLines(r.out);
  ASSERT_EQ(lines.size(), 2u) << r.out;
  EXPECT_EQ(lines[0]["id"], stem);
  EXPECT_EQ(lines[0]["path"], mesh);

  QueryOptions by_id = Query();
  by_id.id = stem;
  r = Capture(&RunQuery, by_id, {});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(JsonLines(r.out).at(0)["id"], stem);
}

TEST_F(CommandsTest, DescribeReportsAnUnreadableMeshAndGoesOn) {
  const std::string bad = WriteFile("bad.off", "OFF\n3 1 0\n0 0 0\n");
  const std::string good =
      WriteFile("box.obj", testing::WriteObj(testing::Box({1, 2, 3})));
  const Result r = Capture(&RunDescribe, common_,
                           {bad, good, (root_ / "missing.obj").string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.out, StartsWith("box "));
  EXPECT_THAT(r.out, HasSubstr("12 triangles"));
  EXPECT_THAT(r.err, HasSubstr(bad + ": "));
  EXPECT_THAT(r.err, HasSubstr("missing.obj: no such file"));
  EXPECT_EQ(Capture(&RunDescribe, common_, {}).code, 2);
}

TEST_F(CommandsTest, AnUnreachableIndexNamesTheAddress) {
  CommonOptions gone = common_;
  gone.services.index = "127.0.0.1:1";
  gone.services.deadline_s = 3;
  for (const auto& [name, code] : {std::pair<const char*, int>{
           "stats", Capture(&RunStats, gone, {}).code}}) {
    EXPECT_EQ(code, 1) << name;
  }
  const Result stats = Capture(&RunStats, gone, {});
  EXPECT_EQ(stats.code, 1);
  EXPECT_THAT(stats.err, HasSubstr("radish stats: cannot reach radish-index at "
                                   "127.0.0.1:1"));
  EXPECT_THAT(stats.err, HasSubstr("radish-index --listen 127.0.0.1:1"));
  IngestOptions ingest = Ingest();
  ingest.common = gone;
  const Result r = Capture(&RunIngest, ingest, {MeshFolder()});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("radish ingest: cannot reach radish-index"));
}

}  // namespace
}  // namespace radish::cli
