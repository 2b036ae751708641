// `radish eval` and `radish plot` as a user runs them: exit codes, messages,
// the --json line, the results file and the plot (no services needed).
#include <cstring>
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

// --per_class with a baseline beside: the tables, and JSON lines whose
// whole-set figures are the published ones and whose class means, weighted
// by their queries, give them back.
TEST(EvalCommand, PerClassWithABaselineBesideOnTheRealBaselines) {
  RADISH_REQUIRE_SHARED_DATA(dir);
  const std::string results = Temp("both.json");
  std::string out;
  ASSERT_EQ(
      Radish({"eval", "--cla", dir + "/shapes-dev.cla", "--from_matrix",
              dir + "/baselines/lightfield-v1.8.f32", "--baseline",
              "ShapeSPH=" + dir + "/baselines/shapesph.f32", "--per_class"},
             &out),
      0)
      << out;
  EXPECT_THAT(out, HasSubstr("per class:"));
  EXPECT_THAT(out, HasSubstr("ShapeSPH"));
  EXPECT_THAT(out, HasSubstr("Bicycle"));

  ASSERT_EQ(Radish({"eval", "--cla", dir + "/shapes-dev.cla", "--from_matrix",
                    dir + "/baselines/lightfield-v1.8.f32", "--baseline",
                    "shapesph=" + dir + "/baselines/shapesph.f32",
                    "--per_class", "--json", "--out", results},
                   &out),
            0)
      << out;
  absl::StatusOr<std::vector<eval::Results>> got =
      eval::ReadResultsJsonFile(results);
  ASSERT_TRUE(got.ok()) << got.status();
  ASSERT_EQ(got->size(), 2u);
  absl::StatusOr<std::vector<eval::Results>> published =
      eval::ReadResultsJsonFile(dir + "/baselines/metrics.json");
  ASSERT_TRUE(published.ok()) << published.status();
  for (const eval::Results& r : *got) {
    SCOPED_TRACE(r.label);
    const eval::Results* want = nullptr;
    for (const eval::Results& p : *published) {
      if (p.label == r.label) want = &p;
    }
    ASSERT_NE(want, nullptr);
    EXPECT_NEAR(r.metrics.nn, want->metrics.nn, 1e-3);
    EXPECT_NEAR(r.metrics.ft, want->metrics.ft, 1e-3);
    EXPECT_NEAR(r.metrics.st, want->metrics.st, 1e-3);
    EXPECT_NEAR(r.metrics.dcg, want->metrics.dcg, 1e-3);
    ASSERT_FALSE(r.per_class.empty());
    double nn = 0, dcg = 0;
    int queries = 0;
    for (const eval::ClassResult& c : r.per_class) {
      queries += c.queries;
      nn += c.queries * c.mean.nn;
      dcg += c.queries * c.mean.dcg;
    }
    EXPECT_EQ(queries, r.queries);
    EXPECT_NEAR(nn / queries, r.metrics.nn, 1e-12);
    EXPECT_NEAR(dcg / queries, r.metrics.dcg, 1e-12);
  }
  EXPECT_EQ((*got)[0].per_class.size(), (*got)[1].per_class.size());
  // The same lines on stdout, and `radish plot` draws both curves.
  std::vector<std::string> lines = absl::StrSplit(out, '\n', absl::SkipEmpty());
  EXPECT_EQ(lines.size(), 2u);
  ASSERT_EQ(Radish({"plot", results, "--out", Temp("both.svg")}, &out), 0)
      << out;
  EXPECT_THAT(out, HasSubstr("2 curves"));
}

TEST(EvalCommand, HtmlReportOnTheRealBaselines) {
  RADISH_REQUIRE_SHARED_DATA(dir);
  const std::string page = Temp("report.html");
  std::string out;
  ASSERT_EQ(Radish({"eval", "--cla", dir + "/shapes-dev.cla", "--from_matrix",
                    dir + "/baselines/lightfield-v1.8.f32", "--baseline",
                    "shapesph=" + dir + "/baselines/shapesph.f32", "--html",
                    page, "--worst", "3"},
                   &out),
            0)
      << out;
  EXPECT_THAT(out, HasSubstr("report: " + page));
  const std::string text = testing::ReadFileOrDie(page);
  EXPECT_THAT(text, HasSubstr("<svg "));
  EXPECT_THAT(text, HasSubstr("shapesph (AP 0.414)"));
  EXPECT_THAT(text, HasSubstr("300 models"));
  EXPECT_THAT(
      text, HasSubstr("no thumbnails: the distances come from --from_matrix"));
  size_t queries = 0;
  for (size_t i = text.find("<div class=\"query\">"); i != std::string::npos;
       i = text.find("<div class=\"query\">", i + 1)) {
    ++queries;
  }
  EXPECT_EQ(queries, 3u);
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

TEST_F(EvalErrors, ABadBaselineIsAClearErrorAndWritesNothing) {
  std::string out;
  const std::string results = Temp("never.json");
  std::filesystem::remove(results);
  const auto eval = [&](const std::string& baseline, std::string* output) {
    return Radish({"eval", "--cla", cla_, "--from_matrix", matrix_,
                   "--baseline", baseline, "--out", results},
                  output);
  };
  EXPECT_EQ(eval(matrix_, &out), 2);  // no LABEL=
  EXPECT_THAT(out, HasSubstr("--baseline wants LABEL=PATH"));
  EXPECT_EQ(eval("=" + matrix_, &out), 2);
  EXPECT_THAT(out, HasSubstr("--baseline wants LABEL=PATH"));
  EXPECT_EQ(eval("b=", &out), 2);
  EXPECT_EQ(eval("b=" + matrix_ + ",b=" + matrix_, &out), 2);
  EXPECT_THAT(out, HasSubstr("--baseline label 'b' is given twice"));
  EXPECT_EQ(eval("e=" + matrix_, &out), 2);  // the main result's label
  EXPECT_THAT(out, HasSubstr("is the main result's label too"));

  WriteFile(Temp("short.f32"), std::string(35, '\0'));
  EXPECT_EQ(eval("s=" + Temp("short.f32"), &out), 1);
  EXPECT_THAT(out, HasSubstr("--baseline s=" + Temp("short.f32") + ": "));
  EXPECT_THAT(out, HasSubstr("is 35 bytes; 3 models need 3 × 3 × 4 = 36"));
  EXPECT_EQ(eval("m=" + Temp("missing.f32"), &out), 1);
  EXPECT_THAT(out, HasSubstr(Temp("missing.f32")));
  EXPECT_FALSE(std::filesystem::exists(results));

  EXPECT_EQ(
      Radish({"eval", "--cla", cla_, "--from_matrix", matrix_, "--worst", "-1"},
             &out),
      2);
  EXPECT_THAT(out, HasSubstr("--worst wants 0 or more"));
}

TEST_F(EvalErrors, SyntheticBaselinesStandBesideTheMain) {
  // a1 and a2 are each other's nearest in "good", never in the main matrix.
  std::string good(36, '\0');
  const float far = 1.0f;
  for (int cell : {2, 5, 6, 7}) std::memcpy(&good[4 * cell], &far, 4);
  WriteFile(Temp("good.f32"), good);
  std::string bad(36, '\0');
  for (int cell : {1, 3}) std::memcpy(&bad[4 * cell], &far, 4);
  WriteFile(Temp("bad.f32"), bad);
  std::string out;
  ASSERT_EQ(Radish({"eval", "--cla", cla_, "--from_matrix", Temp("bad.f32"),
                    "--baseline", "good=" + Temp("good.f32"), "--per_class",
                    "--json"},
                   &out),
            0)
      << out;
  absl::StatusOr<std::vector<eval::Results>> r = eval::ParseResultsJson(out);
  ASSERT_TRUE(r.ok()) << r.status() << "\n" << out;
  ASSERT_EQ(r->size(), 2u);
  EXPECT_EQ((*r)[0].label, "bad");
  EXPECT_EQ((*r)[1].label, "good");
  EXPECT_EQ((*r)[0].metrics.nn, 0);
  EXPECT_EQ((*r)[1].metrics.nn, 1);
  ASSERT_EQ((*r)[1].per_class.size(), 1u);  // A; B is a class of one
  EXPECT_EQ((*r)[1].per_class[0].name, "A");
  EXPECT_EQ((*r)[1].per_class[0].mean.dcg, 1);
  EXPECT_EQ((*r)[1].skipped, 1);

  // --baseline given twice: both stand beside the main result, in order.
  ASSERT_EQ(Radish({"eval", "--cla", cla_, "--from_matrix", Temp("bad.f32"),
                    "--baseline", "good=" + Temp("good.f32"), "--baseline",
                    "again=" + Temp("bad.f32"), "--json"},
                   &out),
            0)
      << out;
  r = eval::ParseResultsJson(out);
  ASSERT_TRUE(r.ok()) << r.status() << "\n" << out;
  ASSERT_EQ(r->size(), 3u);
  EXPECT_EQ((*r)[1].label, "good");
  EXPECT_EQ((*r)[2].label, "again");
  EXPECT_EQ((*r)[2].metrics.nn, 0);
}

TEST(EvalCommand, HelpShowsAnExample) {
  std::string out;
  EXPECT_EQ(Radish({"help", "eval"}, &out), 0);
  EXPECT_THAT(out, HasSubstr("radish eval --cla shapes-dev.cla"));
  EXPECT_THAT(out, HasSubstr("--baseline"));
  EXPECT_THAT(out, HasSubstr("--per_class --html report.html"));
  EXPECT_EQ(Radish({"eval", "--help"}, &out), 0);
  EXPECT_THAT(out, HasSubstr("--worst"));
  EXPECT_EQ(Radish({"plot", "--help"}, &out), 0);
  EXPECT_THAT(out, HasSubstr("radish plot"));
}

}  // namespace
}  // namespace radish
