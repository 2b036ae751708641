#include "clients/radish/eval/results_json.h"

#include <limits>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace radish::eval {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

Results Sample() {
  Results r;
  r.label = "hybrid \"paper\" \\ 1";
  r.metrics = {0.1, 0.2, 0.3, 0.4, 0.5, 0.0, {}};
  for (int l = 0; l < kRecallLevels; ++l) r.metrics.pr[l] = 1.0 / (l + 3);
  r.metrics.ap = 0.123456789012345678;
  r.queries = 299;
  r.models = 300;
  r.skipped = 1;
  r.cla = "a.cla";
  r.matrix = "m.f32";
  return r;
}

TEST(ResultsJson, IsOneLineAndRoundTripsExactly) {
  const Results r = Sample();
  const std::string json = ResultsToJson(r);
  EXPECT_EQ(json.find('\n'), std::string::npos);
  EXPECT_THAT(json, HasSubstr("\"NN\": 0.1, \"FT\": 0.2"));
  EXPECT_THAT(json, HasSubstr("\"queries\": 299, \"models\": 300"));
  EXPECT_THAT(json, HasSubstr("\"recall\": [0.05, 0.1, 0.15"));
  absl::StatusOr<std::vector<Results>> back = ParseResultsJson(json);
  ASSERT_TRUE(back.ok()) << back.status();
  ASSERT_EQ(back->size(), 1u);
  const Results& b = (*back)[0];
  EXPECT_EQ(b.label, r.label);
  EXPECT_EQ(b.metrics.nn, r.metrics.nn);
  EXPECT_EQ(b.metrics.dcg, r.metrics.dcg);
  EXPECT_EQ(b.metrics.ap, r.metrics.ap);  // shortest round-trip digits
  EXPECT_EQ(b.metrics.pr, r.metrics.pr);
  EXPECT_EQ(b.queries, 299);
  EXPECT_EQ(b.models, 300);
  EXPECT_EQ(b.skipped, 1);
  EXPECT_EQ(b.cla, "a.cla");
  EXPECT_EQ(b.matrix, "m.f32");
}

TEST(ResultsJson, ReadsAnObjectOfResultsLabelledByKey) {
  std::string pr = "[";
  for (int l = 0; l < kRecallLevels; ++l)
    pr += (l ? ", " : "") + std::to_string(1 - l / 20.0);
  pr += "]";
  const std::string text =
      "{\n \"lf\": {\"NN\": 0.6, \"FT\": 0.3, \"ST\": 0.4, \"E\": 0.2, "
      "\"DCG\": 0.6, \"AP\": 0.4, \"queries\": 300, \"pr\": " +
      pr +
      "},\n \"sph\": {\"label\": \"SPH\", \"NN\": 0.6, \"FT\": 0.3, "
      "\"ST\": 0.4, \"E\": 0.2, \"DCG\": 0.6, \"AP\": 0.4, \"pr\": " +
      pr + "},\n \"note\": \"ignored\"\n}\n";
  absl::StatusOr<std::vector<Results>> rs = ParseResultsJson(text);
  ASSERT_TRUE(rs.ok()) << rs.status();
  ASSERT_EQ(rs->size(), 2u);
  EXPECT_EQ((*rs)[0].label, "lf");
  EXPECT_EQ((*rs)[1].label, "SPH");
  EXPECT_EQ((*rs)[0].queries, 300);
  EXPECT_DOUBLE_EQ((*rs)[0].metrics.pr[19], 0.05);
}

TEST(ResultsJson, ExplainsWhatIsMissing) {
  absl::StatusOr<std::vector<Results>> bad =
      ParseResultsJson("{\"NN\": 1,", "r.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(bad.status().message(),
              HasSubstr("r.json: not valid JSON at byte"));

  bad = ParseResultsJson("{\"NN\": 1, \"pr\": []}", "r.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(bad.status().message(),
              HasSubstr("r.json: missing the number \"FT\""));

  bad = ParseResultsJson(
      "{\"NN\": 1, \"FT\": 1, \"ST\": 1, \"E\": 1, \"DCG\": 1, \"AP\": 1, "
      "\"pr\": [1, 2]}",
      "r.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(bad.status().message(),
              HasSubstr("\"pr\" must be an array of 20 precisions"));

  bad = ParseResultsJson("[1, 2, 3]", "r.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(bad.status().message(), HasSubstr("no evaluation result in it"));
}

TEST(ResultsJson, EscapesTheLabelAndFilesAndReadsThemBack) {
  Results r = Sample();
  r.label = "a\"b\\c\nd\x01";
  r.cla = "dir \"x\"/a.cla";
  const std::string json = ResultsToJson(r);
  EXPECT_THAT(json, HasSubstr("{\"label\": \"a\\\"b\\\\c\\nd\\u0001\", "));
  EXPECT_THAT(json, HasSubstr("\"cla\": \"dir \\\"x\\\"/a.cla\""));
  absl::StatusOr<std::vector<Results>> back = ParseResultsJson(json);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ((*back)[0].label, r.label);
  EXPECT_EQ((*back)[0].cla, r.cla);
}

TEST(ResultsJson, NonFiniteMetricsAreNull) {
  Results r = Sample();
  r.metrics.nn = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(ResultsToJson(r), HasSubstr("\"NN\": null, "));
}

TEST(ResultsJson, PerClassRoundTripsAndIsLeftOutWhenEmpty) {
  Results r = Sample();
  EXPECT_THAT(ResultsToJson(r), Not(HasSubstr("per_class")));
  r.per_class = {{"chair <&>", 12, 12, {1, 0.5, 0.75, 0.25, 0.8, 0.6, {}}},
                 {"table", 2, 2, {0, 0, 1.0 / 3, 0.1, 0.5, 0.2, {}}}};
  const std::string json = ResultsToJson(r);
  EXPECT_EQ(json.find('\n'), std::string::npos);
  EXPECT_THAT(json, HasSubstr("\"per_class\": [{\"class\": \"chair <&>\", "
                              "\"size\": 12, \"queries\": 12, \"NN\": 1"));
  absl::StatusOr<std::vector<Results>> back = ParseResultsJson(json);
  ASSERT_TRUE(back.ok()) << back.status();
  const std::vector<ClassResult>& pc = (*back)[0].per_class;
  ASSERT_EQ(pc.size(), 2u);
  for (size_t i = 0; i < pc.size(); ++i) {
    SCOPED_TRACE(i);
    const ClassResult& want = r.per_class[i];
    EXPECT_EQ(pc[i].name, want.name);
    EXPECT_EQ(pc[i].size, want.size);
    EXPECT_EQ(pc[i].queries, want.queries);
    EXPECT_EQ(pc[i].mean.nn, want.mean.nn);
    EXPECT_EQ(pc[i].mean.ft, want.mean.ft);
    EXPECT_EQ(pc[i].mean.st, want.mean.st);
    EXPECT_EQ(pc[i].mean.e, want.mean.e);
    EXPECT_EQ(pc[i].mean.dcg, want.mean.dcg);
    EXPECT_EQ(pc[i].mean.ap, want.mean.ap);
  }
  // What `radish plot` reads is unchanged by it.
  EXPECT_EQ((*back)[0].metrics.pr, r.metrics.pr);
  EXPECT_EQ((*back)[0].label, r.label);
}

TEST(ResultsJson, ABadPerClassEntryIsNamed) {
  Results r = Sample();
  r.per_class = {{"chair", 3, 3, {}}};
  std::string json = ResultsToJson(r);
  json.replace(json.find("\"size\""), 6, "\"sise\"");
  absl::StatusOr<std::vector<Results>> bad = ParseResultsJson(json, "r.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(bad.status().message(),
              HasSubstr("r.json: \"per_class\"[0] (class 'chair'): missing the "
                        "number \"size\""));
}

TEST(ResultsJson, ReadsOneResultALine) {
  Results a = Sample(), b = Sample();
  a.label = "radish";
  b.label = "lightfield";
  b.metrics.nn = 0.75;
  const std::string text = ResultsToJson(a) + "\n" + ResultsToJson(b) + "\n";
  absl::StatusOr<std::vector<Results>> rs = ParseResultsJson(text);
  ASSERT_TRUE(rs.ok()) << rs.status();
  ASSERT_EQ(rs->size(), 2u);
  EXPECT_EQ((*rs)[0].label, "radish");
  EXPECT_EQ((*rs)[1].label, "lightfield");
  EXPECT_EQ((*rs)[1].metrics.nn, 0.75);

  absl::StatusOr<std::vector<Results>> bad =
      ParseResultsJson(ResultsToJson(a) + "\n{\"NN\": ", "r.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(bad.status().message(),
              HasSubstr("r.json result 2: not valid JSON at byte"));
}

}  // namespace
}  // namespace radish::eval
