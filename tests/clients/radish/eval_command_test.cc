// `radish eval` and `radish plot` as a user runs them: exit codes, messages,
// the --json line, the results file and the plot (no services needed).
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "absl/strings/str_split.h"
#include "clients/radish/eval/results_json.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/testing/shared_data.h"
#include "tests/testing/subprocess.h"

namespace radish {
namespace {

using ::testing::HasSubstr;

std::string Temp(const std::string& name) {
  return (std::filesystem::path(::testing::TempDir()) / name).string();
}

void WriteFile(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
}

int Radish(std::vector<std::string> args, std::string* output) {
  args.insert(args.begin(), RADISH_CLI_BIN);
  return testing::RunCommand(args, output);
}

TEST(EvalCommand, JsonOnTheLastLineAndResultsFilesThatPlotTogether) {
  RADISH_REQUIRE_SHARED_DATA(dir);
  const std::string lf = Temp("lf.json"), sph = Temp("sph.json"),
                    svg = Temp("pr.svg");
  std::string out;
  ASSERT_EQ(
      Radish({"eval", "--cla", dir + "/shapes-dev.cla", "--models",
              dir + "/models.txt", "--from_matrix",
              dir + "/baselines/lightfield-v1.8.f32", "--json", "--out", lf},
             &out),
      0)
      << out;
  std::vector<std::string> lines = absl::StrSplit(out, '\n', absl::SkipEmpty());
  ASSERT_FALSE(lines.empty());
  absl::StatusOr<std::vector<eval::Results>> r =
      eval::ParseResultsJson(lines.back());
  ASSERT_TRUE(r.ok()) << r.status() << "\n" << out;
  EXPECT_EQ((*r)[0].label, "lightfield-v1.8");
  EXPECT_NEAR((*r)[0].metrics.nn, 0.6767, 1e-4);
  EXPECT_EQ((*r)[0].queries, 300);
  EXPECT_EQ((*r)[0].models, 300);
  EXPECT_TRUE(eval::ReadResultsJsonFile(lf).ok());

  ASSERT_EQ(Radish({"eval", "--cla", dir + "/shapes-dev.cla", "--from_matrix",
                    dir + "/baselines/shapesph.f32", "--label", "ShapeSPH",
                    "--out", sph},
                   &out),
            0)
      << out;
  EXPECT_THAT(out, HasSubstr("NN"));
  EXPECT_THAT(out, HasSubstr("0.6633"));  // the table

  ASSERT_EQ(Radish({"plot", lf, sph, "--out", svg}, &out), 0) << out;
  const std::string text = testing::ReadFileOrDie(svg);
  EXPECT_THAT(text, HasSubstr("lightfield-v1.8 (AP 0.417)"));
  EXPECT_THAT(text, HasSubstr("ShapeSPH (AP 0.414)"));
}

class EvalErrors : public ::testing::Test {
 protected:
  void SetUp() override {
    cla_ = Temp("e.cla");
    WriteFile(cla_, "PSB 1\n2 3\nA 0 2\na1\na2\nB 0 1\nb1\n");
    matrix_ = Temp("e.f32");
    WriteFile(matrix_, std::string(3 * 3 * 4, '\0'));
  }
  std::string cla_, matrix_;
};

TEST_F(EvalErrors, UsageErrorsExitTwo) {
  std::string out;
  EXPECT_EQ(Radish({"eval", "--from_matrix", matrix_}, &out), 2);
  EXPECT_THAT(out, HasSubstr("--cla is required"));
  EXPECT_THAT(out, HasSubstr("example:"));
  EXPECT_EQ(
      Radish({"eval", "--cla", cla_, "--from_matrix", matrix_, "extra"}, &out),
      2);
  EXPECT_EQ(Radish({"plot", "--out", Temp("x.svg")}, &out), 2);
  EXPECT_THAT(out, HasSubstr("name at least one results file"));
}

TEST_F(EvalErrors, StoredModelsNeedAReachableIndex) {
  std::string out;
  const std::string addr =
      "127.0.0.1:" + std::to_string(testing::FreeLoopbackPort());
  EXPECT_EQ(Radish({"eval", "--cla", cla_, "--index=" + addr, "--deadline_s=3"},
                   &out),
            1);
  EXPECT_THAT(out, HasSubstr("cannot reach radish-index at " + addr));
  EXPECT_THAT(out, HasSubstr("radish-index --listen"));
}

TEST_F(EvalErrors, BadInputsExitOneWithTheReason) {
  std::string out;
  WriteFile(Temp("bad.cla"), "PSB 1\n2 4\nA 0 2\na1\na2\nB 0 1\nb1\n");
  EXPECT_EQ(Radish({"eval", "--cla", Temp("bad.cla"), "--from_matrix", matrix_},
                   &out),
            1);
  EXPECT_THAT(
      out, HasSubstr("declares 4 models but the classes' counts add up to 3"));

  WriteFile(Temp("list.txt"), "a1\nzz\nb1\n");
  EXPECT_EQ(Radish({"eval", "--cla", cla_, "--models", Temp("list.txt"),
                    "--from_matrix", matrix_},
                   &out),
            1);
  EXPECT_THAT(out, HasSubstr("line 2 (model 'zz'): not in the class file"));

  WriteFile(Temp("short.f32"), std::string(35, '\0'));
  EXPECT_EQ(
      Radish({"eval", "--cla", cla_, "--from_matrix", Temp("short.f32")}, &out),
      1);
  EXPECT_THAT(out, HasSubstr("is 35 bytes; 3 models need 3 × 3 × 4 = 36"));

  std::string nan(36, '\0');
  nan.replace(4 * 5, 4, std::string("\x00\x00\xc0\x7f", 4));  // row 1, column 2
  WriteFile(Temp("nan.f32"), nan);
  EXPECT_EQ(
      Radish({"eval", "--cla", cla_, "--from_matrix", Temp("nan.f32")}, &out),
      1);
  EXPECT_THAT(
      out,
      HasSubstr("the distance from 'a2' (row 1) to 'b1' (column 2) is NaN"));

  WriteFile(Temp("broken.json"), "{\"NN\": ");
  EXPECT_EQ(Radish({"plot", Temp("broken.json"), "--out", Temp("y.svg")}, &out),
            1);
  EXPECT_THAT(out, HasSubstr("not valid JSON"));
}

TEST(EvalCommand, HelpShowsAnExample) {
  std::string out;
  EXPECT_EQ(Radish({"help", "eval"}, &out), 0);
  EXPECT_THAT(out, HasSubstr("radish eval --cla shapes-dev.cla"));
  EXPECT_EQ(Radish({"plot", "--help"}, &out), 0);
  EXPECT_THAT(out, HasSubstr("radish plot"));
}

}  // namespace
}  // namespace radish
