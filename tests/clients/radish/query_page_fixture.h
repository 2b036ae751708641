// The fixture of the `radish query --html` tests: both services in process,
// six small shapes ingested from files, and the query options that write a
// page (query_html_test.cc, query_page_screenshot_test.cc).
#ifndef RADISH_TESTS_CLIENTS_RADISH_QUERY_PAGE_FIXTURE_H_
#define RADISH_TESTS_CLIENTS_RADISH_QUERY_PAGE_FIXTURE_H_

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>

#include "absl/strings/str_cat.h"
#include "clients/radish/commands.h"
#include "gtest/gtest.h"
#include "tests/testing/in_process_services.h"
#include "tests/testing/mesh_factory.h"
#include "tests/testing/mesh_writers.h"

namespace radish::cli {

namespace fs = std::filesystem;

// How often `what` occurs in `text`.
inline int Count(std::string_view text, std::string_view what) {
  int n = 0;
  for (size_t at = text.find(what); at != std::string_view::npos;
       at = text.find(what, at + what.size())) {
    ++n;
  }
  return n;
}

inline std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct CommandResult {
  int code = -1;
  std::string out, err;
};

class QueryPageTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    root_ = fs::path(::testing::TempDir()) /
            absl::StrCat("radish_page_", info->test_suite_name(), "_",
                         info->name());
    fs::remove_all(root_);
    fs::create_directories(root_ / "meshes");
    ASSERT_TRUE(services_.Start((root_ / "data").string()).ok());
    common_.services.extractor = services_.extractor_address();
    common_.services.index = services_.index_address();
    common_.services.deadline_s = 60;
    common_.profile.width = 64;  // small views: quick on the CPU renderer
  }
  void TearDown() override { fs::remove_all(root_); }

  // Six distinct shapes, ingested under their stems.
  void IngestShapes() {
    const std::pair<const char*, Mesh> shapes[] = {
        {"sphere.obj", testing::Icosphere(2)},
        {"brick.off", testing::Box({1, 2, 3})},
        {"cube.obj", testing::Box({1, 1, 1})},
        {"ring.stl", testing::Torus(1, 0.3, 24, 12)},
        {"donut.obj", testing::Torus(1, 0.6, 24, 12)},
        {"blob.obj", testing::AsymmetricBlob(2)}};
    for (const auto& [name, mesh] : shapes) {
      const std::string ext = fs::path(name).extension().string();
      const std::string bytes = ext == ".off"   ? testing::WriteOff(mesh)
                                : ext == ".stl" ? testing::WriteStlBinary(mesh)
                                                : testing::WriteObj(mesh);
      std::ofstream(root_ / "meshes" / name, std::ios::binary) << bytes;
    }
    IngestOptions ingest;
    ingest.common = common_;
    ingest.common.json = true;
    const CommandResult r =
        Run(&RunIngest, ingest, {(root_ / "meshes").string()});
    ASSERT_EQ(r.code, 0) << r.out << r.err;
  }

  QueryOptions Query(int k) const {
    QueryOptions o;
    o.common = common_;
    o.common.json = true;
    o.k = k;
    o.html = (root_ / "page.html").string();
    return o;
  }
  std::string MeshPath(const std::string& name) const {
    return (root_ / "meshes" / name).string();
  }

  template <typename Options>
  static CommandResult Run(int (*command)(const Options&, const Args&,
                                          const CommandIo&),
                           const Options& options, const Args& args) {
    std::ostringstream out, err;
    CommandResult r;
    r.code = command(options, args, CommandIo{out, err});
    r.out = out.str();
    r.err = err.str();
    return r;
  }

  fs::path root_;
  testing::InProcessServices services_;
  CommonOptions common_;
};

}  // namespace radish::cli

#endif  // RADISH_TESTS_CLIENTS_RADISH_QUERY_PAGE_FIXTURE_H_
