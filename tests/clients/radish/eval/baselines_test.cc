// The dev set's two public baselines (LightField v1.8, ShapeSPH): evaluating
// their distance matrices with shapes-dev.cla must reproduce the metrics that
// an independent evaluator published beside them (baselines/metrics.json,
// keys NN FT ST E DCG AP queries models pr), within 1e-3.
#include <string>

#include "clients/radish/eval/cla.h"
#include "clients/radish/eval/distance_matrix.h"
#include "clients/radish/eval/metrics.h"
#include "clients/radish/eval/results_json.h"
#include "gtest/gtest.h"
#include "tests/testing/shared_data.h"

namespace radish::eval {
namespace {

constexpr double kTolerance = 1e-3;

class Baselines : public ::testing::TestWithParam<std::string> {};

TEST_P(Baselines, ReproduceThePublishedMetrics) {
  RADISH_REQUIRE_SHARED_DATA(dir);
  const std::string name = GetParam();
  absl::StatusOr<Classification> cla = ReadClaFile(dir + "/shapes-dev.cla");
  ASSERT_TRUE(cla.ok()) << cla.status();
  absl::StatusOr<std::vector<std::string>> models =
      ReadModelListFile(dir + "/models.txt");
  ASSERT_TRUE(models.ok()) << models.status();
  absl::StatusOr<DistanceMatrix> d = ReadDistanceMatrixFile(
      dir + "/baselines/" + name + ".f32", models->size());
  ASSERT_TRUE(d.ok()) << d.status();
  absl::StatusOr<Evaluation> ev = Evaluate(*d, *cla, *models);
  ASSERT_TRUE(ev.ok()) << ev.status();

  absl::StatusOr<std::vector<Results>> published =
      ReadResultsJsonFile(dir + "/baselines/metrics.json");
  ASSERT_TRUE(published.ok()) << published.status();
  const Results* want = nullptr;
  for (const Results& r : *published) {
    if (r.label == name) want = &r;
  }
  ASSERT_NE(want, nullptr) << "metrics.json has no entry \"" << name << "\"";

  EXPECT_EQ(ev->queries, want->queries);
  EXPECT_EQ(ev->models, want->models);
  EXPECT_NEAR(ev->mean.nn, want->metrics.nn, kTolerance);
  EXPECT_NEAR(ev->mean.ft, want->metrics.ft, kTolerance);
  EXPECT_NEAR(ev->mean.st, want->metrics.st, kTolerance);
  EXPECT_NEAR(ev->mean.e, want->metrics.e, kTolerance);
  EXPECT_NEAR(ev->mean.dcg, want->metrics.dcg, kTolerance);
  EXPECT_NEAR(ev->mean.ap, want->metrics.ap, kTolerance);
  for (int l = 0; l < kRecallLevels; ++l) {
    EXPECT_NEAR(ev->mean.pr[l], want->metrics.pr[l], kTolerance)
        << "precision at recall " << RecallLevel(l);
  }
}

INSTANTIATE_TEST_SUITE_P(ShapesDev, Baselines,
                         ::testing::Values("lightfield-v1.8", "shapesph"),
                         [](const auto& info) {
                           return info.param == "shapesph"
                                      ? std::string("ShapeSPH")
                                      : std::string("LightField");
                         });

// The figures as issue 11 quotes them (rounded to 3 places), independent of
// reading metrics.json.
TEST(Baselines, MatchTheQuotedRoundedFigures) {
  RADISH_REQUIRE_SHARED_DATA(dir);
  absl::StatusOr<Classification> cla = ReadClaFile(dir + "/shapes-dev.cla");
  ASSERT_TRUE(cla.ok()) << cla.status();
  const std::vector<std::string> models =
      cla->ModelsInOrder();  // = models.txt order
  struct Quoted {
    const char* file;
    double nn, ft, st, dcg;
  };
  for (const Quoted& q : {Quoted{"lightfield-v1.8", 0.677, 0.385, 0.499, 0.658},
                          Quoted{"shapesph", 0.663, 0.384, 0.494, 0.658}}) {
    SCOPED_TRACE(q.file);
    absl::StatusOr<DistanceMatrix> d = ReadDistanceMatrixFile(
        dir + "/baselines/" + q.file + ".f32", models.size());
    ASSERT_TRUE(d.ok()) << d.status();
    absl::StatusOr<Evaluation> ev = Evaluate(*d, *cla, models);
    ASSERT_TRUE(ev.ok()) << ev.status();
    EXPECT_NEAR(ev->mean.nn, q.nn, 0.0005 + 1e-9);
    EXPECT_NEAR(ev->mean.ft, q.ft, 0.0005 + 1e-9);
    EXPECT_NEAR(ev->mean.st, q.st, 0.0005 + 1e-9);
    EXPECT_NEAR(ev->mean.dcg, q.dcg, 0.0005 + 1e-9);
  }
}

}  // namespace
}  // namespace radish::eval
