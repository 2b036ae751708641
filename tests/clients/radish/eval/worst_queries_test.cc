#include "clients/radish/eval/worst_queries.h"

#include <algorithm>
#include <string>
#include <vector>

#include "gtest/gtest.h"

namespace radish::eval {
namespace {

// Classes A = {a1, a2, a3}, B = {b1, b2}; models list a1 a2 a3 b1 b2. Same
// class .1 apart, other classes 1, except that b1's nearest two are a1 (.02)
// and a2 (.03), and a3's nearest is b2 (.05): b1's one hit is at rank 3
// (DCG 1/log2 3 = .63), a3's two at ranks 2 and 3 (DCG (1 + 1/log2 3)/2 =
// .82), every other query DCG 1.
struct Example {
  Classification cla;
  std::vector<std::string> models = {"a1", "a2", "a3", "b1", "b2"};
  DistanceMatrix d{5};
};

Example MakeExample() {
  Example ex;
  ex.cla = *Classification::FromClasses(
      {{"A", "0", {"a1", "a2", "a3"}}, {"B", "0", {"b1", "b2"}}});
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j) {
      if (i != j) ex.d.at(i, j) = (i < 3) == (j < 3) ? .1f : 1.0f;
    }
  }
  ex.d.at(3, 0) = .02f;
  ex.d.at(3, 1) = .03f;
  ex.d.at(2, 4) = .05f;
  return ex;
}

TEST(WorstQueries, AreTheLowestDcgFirstWithTheirTopHits) {
  const Example ex = MakeExample();
  absl::StatusOr<Evaluation> ev = Evaluate(ex.d, ex.cla, ex.models);
  ASSERT_TRUE(ev.ok()) << ev.status();
  const std::vector<WorstQuery> worst =
      WorstQueries(*ev, ex.d, ex.cla, ex.models, 2, 3);
  ASSERT_EQ(worst.size(), 2u);
  EXPECT_EQ(worst[0].id, "b1");
  EXPECT_EQ(worst[0].class_name, "B");
  EXPECT_EQ(worst[0].class_size, 2);
  ASSERT_EQ(worst[0].top.size(), 3u);
  EXPECT_EQ(worst[0].top[0].id, "a1");
  EXPECT_EQ(worst[0].top[0].class_name, "A");
  EXPECT_FALSE(worst[0].top[0].same_class);
  EXPECT_EQ(worst[0].top[1].id, "a2");
  EXPECT_FALSE(worst[0].top[1].same_class);
  EXPECT_EQ(worst[0].top[2].id, "b2");
  EXPECT_TRUE(worst[0].top[2].same_class);
  EXPECT_EQ(worst[1].id, "a3");
  EXPECT_EQ(worst[1].top[0].id, "b2");
  EXPECT_TRUE(worst[1].top[1].same_class);

  // Checked against the per-query scores: nothing left out scores lower.
  for (const QueryResult& qr : ev->per_query) {
    const std::string& id = ex.models[qr.model];
    if (id == "b1" || id == "a3") continue;
    EXPECT_GE(qr.scores.dcg, worst[1].scores.dcg) << id;
  }
  EXPECT_LT(worst[0].scores.dcg, worst[1].scores.dcg);
}

TEST(WorstQueries, EqualDcgsFollowTheListAndNIsCapped) {
  const Example ex = MakeExample();
  absl::StatusOr<Evaluation> ev = Evaluate(ex.d, ex.cla, ex.models);
  ASSERT_TRUE(ev.ok()) << ev.status();
  const std::vector<WorstQuery> all =
      WorstQueries(*ev, ex.d, ex.cla, ex.models, 99);
  ASSERT_EQ(all.size(), 5u);
  std::vector<std::string> ids;
  for (const WorstQuery& w : all) ids.push_back(w.id);
  EXPECT_EQ(ids, (std::vector<std::string>{"b1", "a3", "a1", "a2", "b2"}));
  EXPECT_EQ(all[2].top.size(), 4u);  // every other model: fewer than 5
  EXPECT_TRUE(WorstQueries(*ev, ex.d, ex.cla, ex.models, 0).empty());
}

}  // namespace
}  // namespace radish::eval
