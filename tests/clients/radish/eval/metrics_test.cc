// The metrics of spec §4 against examples worked out by hand (the expected
// numbers below come from the arithmetic in the comments, not from the code).
#include "clients/radish/eval/metrics.h"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "gtest/gtest.h"

namespace radish::eval {
namespace {

constexpr double kEps = 1e-12;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Six models, three classes. The class file lists them in another order than
// the models list, so that "ties broken by list order" is the list's order:
//
//   class file:  B = {b1, b2} (a class of two), C = {c1} (singleton, skipped),
//                A = {a1, a2, a3}
//   models list: a1 a2 a3 b1 b2 c1   (indices 0..5: rows and columns)
//
// Rows (distance from the query to a1 a2 a3 b1 b2 c1), the ranked list of
// every OTHER model (ties in list order), and hits (1 = same class):
//
//   a1: 0   .5  .2  .2  .9  .1   -> c1 a3 b1 a2 b2       0 1 0 1 0   (a3/b1
//   tie) a2: .3  0   .4  .3  .8  .7   -> a1 b1 a3 c1 b2       1 0 1 0 0 (a1/b1
//   tie) a3: .6  .6  0   0   .6  .6   -> b1 a1 a2 b2 c1       0 1 1 0 0   (b1 =
//   0 like
//                                                          the query; 4-way
//                                                          tie)
//   b1: .4  .1  .3  0   .4  .2   -> a2 c1 a3 a1 b2       0 0 0 0 1   (a1/b2
//   tie) b2: inf .5  .5  .2  0   .2   -> b1 c1 a2 a3 a1       1 0 0 0 0 (b1/c1
//   tie) c1: .1  .1  .1  .1  .1  0    -> skipped (C = 1)
//
// Class A: C − 1 = 2; class B: C − 1 = 1. With l2(x) = log2 x:
//        NN  FT            ST            E (top 32)                 DCG
//   a1   0   1/2           2/2 = 1       P=2/32,R=1: 2PR/(P+R)=2/17  (1/l2 2 +
//   1/l2 4)/2 = 1.5/2 = .75 a2   1   1/2           1             2/17 (1 + 1/l2
//   3)/2 = .8154648767857287 a3   0   1/2           1             2/17 (1/l2 2
//   + 1/l2 3)/2 = .8154648767857287 b1   0   0             0 (top 2)
//   P=1/32,R=1: 2/33           (1/l2 5)/1 = .43067655807339306 b2   1   1 1
//   2/33                       1/1 = 1
// (ideal DCG: A: 1 + 1/l2 2 = 2; B: 1.)
//
// PR (recall of the k-th hit = k/(C−1); interpolated = max precision at a
// rank whose recall >= level):
//   a1: hits at ranks 2 (P 1/2, R .5), 4 (P 2/4, R 1)  -> .5 at all 20 levels;
//   AP .5 a2: ranks 1 (P 1, R .5), 3 (P 2/3, R 1)            -> 1 at .05–.50,
//   2/3 at .55–1; AP 5/6 a3: ranks 2 (P 1/2, R .5), 3 (P 2/3, R 1)          ->
//   2/3 everywhere (interpolated up
//                                                         from 1/2 at .05–.50);
//                                                         AP 2/3
//   b1: rank 5 (P 1/5, R 1)                            -> .2 everywhere; AP .2
//   b2: rank 1 (P 1, R 1)                              -> 1 everywhere; AP 1
//
// Means over the 5 queries:
//   NN  = 2/5 = .4;  FT = 2.5/5 = .5;  ST = 4/5 = .8
//   E   = (3·2/17 + 2·2/33)/5 = (6/17 + 4/33)/5 = 266/2805
//   DCG = (.75 + 2·.8154648767857287 + .43067655807339306 + 1)/5 =
//   .7623212623289702 PR  = (.5 + 1 + 2/3 + .2 + 1)/5 = 101/150 at .05–.50, (.5
//   + 2/3 + 2/3 + .2 + 1)/5
//         = 91/150 at .55–1.00;  AP = (.5 + 5/6 + 2/3 + .2 + 1)/5 = 3.2/5 = .64
struct Example {
  Classification cla;
  std::vector<std::string> models = {"a1", "a2", "a3", "b1", "b2", "c1"};
  DistanceMatrix d;
};

Example MakeExample() {
  Example ex;
  ex.cla = *Classification::FromClasses({{"B", "0", {"b1", "b2"}},
                                         {"C", "0", {"c1"}},
                                         {"A", "0", {"a1", "a2", "a3"}}});
  const std::vector<std::vector<double>> rows = {
      {0, .5, .2, .2, .9, .1},   {.3, 0, .4, .3, .8, .7},
      {.6, .6, 0, 0, .6, .6},    {.4, .1, .3, 0, .4, .2},
      {kInf, .5, .5, .2, 0, .2}, {.1, .1, .1, .1, .1, 0}};
  ex.d = DistanceMatrix(6);
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) ex.d.at(i, j) = static_cast<float>(rows[i][j]);
  }
  return ex;
}

void ExpectConstantPr(const PrCurve& pr, double lo_half, double hi_half) {
  for (int l = 0; l < kRecallLevels; ++l) {
    EXPECT_NEAR(pr[l], l < 10 ? lo_half : hi_half, kEps)
        << "recall level " << RecallLevel(l);
  }
}

TEST(Metrics, HandWorkedExampleMeans) {
  const Example ex = MakeExample();
  absl::StatusOr<Evaluation> ev = Evaluate(ex.d, ex.cla, ex.models);
  ASSERT_TRUE(ev.ok()) << ev.status();
  EXPECT_EQ(ev->models, 6);
  EXPECT_EQ(ev->queries, 5);
  EXPECT_EQ(ev->skipped, 1);
  const Scores& m = ev->mean;
  EXPECT_NEAR(m.nn, 0.4, kEps);
  EXPECT_NEAR(m.ft, 0.5, kEps);
  EXPECT_NEAR(m.st, 0.8, kEps);
  EXPECT_NEAR(m.e, 266.0 / 2805.0, kEps);
  EXPECT_NEAR(m.dcg, 0.7623212623289702, kEps);
  EXPECT_NEAR(m.ap, 0.64, kEps);
  ExpectConstantPr(m.pr, 101.0 / 150.0, 91.0 / 150.0);
}

TEST(Metrics, HandWorkedExamplePerQuery) {
  const Example ex = MakeExample();
  absl::StatusOr<Evaluation> ev = Evaluate(ex.d, ex.cla, ex.models);
  ASSERT_TRUE(ev.ok()) << ev.status();
  ASSERT_EQ(ev->per_query.size(), 5u);
  struct Want {
    int model, class_size;
    double nn, ft, st, e, dcg, ap, pr_lo, pr_hi;
  };
  const double l3 = 1 / std::log2(3.0);
  const Want want[] = {
      {0, 3, 0, .5, 1, 2.0 / 17, .75, .5, .5, .5},
      {1, 3, 1, .5, 1, 2.0 / 17, (1 + l3) / 2, 5.0 / 6, 1, 2.0 / 3},
      {2, 3, 0, .5, 1, 2.0 / 17, (1 + l3) / 2, 2.0 / 3, 2.0 / 3, 2.0 / 3},
      {3, 2, 0, 0, 0, 2.0 / 33, 1 / std::log2(5.0), .2, .2, .2},
      {4, 2, 1, 1, 1, 2.0 / 33, 1, 1, 1, 1},
  };
  for (int q = 0; q < 5; ++q) {
    SCOPED_TRACE("query " + ex.models[want[q].model]);
    const QueryResult& r = ev->per_query[q];
    EXPECT_EQ(r.model, want[q].model);
    EXPECT_EQ(r.class_size, want[q].class_size);
    EXPECT_NEAR(r.scores.nn, want[q].nn, kEps);
    EXPECT_NEAR(r.scores.ft, want[q].ft, kEps);
    EXPECT_NEAR(r.scores.st, want[q].st, kEps);
    EXPECT_NEAR(r.scores.e, want[q].e, kEps);
    EXPECT_NEAR(r.scores.dcg, want[q].dcg, kEps);
    EXPECT_NEAR(r.scores.ap, want[q].ap, kEps);
    ExpectConstantPr(r.scores.pr, want[q].pr_lo, want[q].pr_hi);
  }
}

TEST(Metrics, RankOthersBreaksTiesByListOrderAndSkipsTheQuery) {
  const Example ex = MakeExample();
  EXPECT_EQ(RankOthers(ex.d, 0), (std::vector<int>{5, 2, 3, 1, 4}));
  EXPECT_EQ(RankOthers(ex.d, 2), (std::vector<int>{3, 0, 1, 4, 5}));
  EXPECT_EQ(RankOthers(ex.d, 4), (std::vector<int>{3, 5, 1, 2, 0}));
}

// The same matrix with b1 moved before a3 in the list (rows and columns
// permuted alike): a1's tie a3/b1 now goes to b1, so a1 ranks c1 b1 a3 a2 b2
// (hits 0 0 1 1 0): FT 0/2 = 0, ST 2/2 = 1, DCG (1/l2 3 + 1/l2 4)/2 =
// (.6309297535714574 + .5)/2 = .5654648767857287, PR .5 everywhere (rank 4: P
// 2/4, R 1; rank 3: P 1/3 < .5). No other query's ties involve that pair.
TEST(Metrics, TiesFollowTheModelsListOrder) {
  const Example ex = MakeExample();
  const std::vector<int> perm = {0, 1, 3, 2, 4, 5};  // new position -> old
  std::vector<std::string> models;
  DistanceMatrix d(6);
  for (int i = 0; i < 6; ++i) {
    models.push_back(ex.models[perm[i]]);
    for (int j = 0; j < 6; ++j) d.at(i, j) = ex.d.at(perm[i], perm[j]);
  }
  absl::StatusOr<Evaluation> ev = Evaluate(d, ex.cla, models);
  ASSERT_TRUE(ev.ok()) << ev.status();
  const Scores& a1 = ev->per_query[0].scores;
  EXPECT_NEAR(a1.nn, 0, kEps);
  EXPECT_NEAR(a1.ft, 0, kEps);
  EXPECT_NEAR(a1.st, 1, kEps);
  EXPECT_NEAR(a1.dcg, 0.5654648767857287, kEps);
  EXPECT_NEAR(a1.ap, 0.5, kEps);
  EXPECT_NEAR(ev->mean.ft, 2.0 / 5, kEps);  // (0 + .5 + .5 + 0 + 1)/5
}

// hits at ranks 1, 4, 5, 10 of 10; C − 1 = 4, so the hits' recalls are
// .25, .5, .75, 1 and their precisions 1/1, 2/4, 3/5, 4/10.
//   levels .05–.25: max(1, .5, .6, .4) = 1   (.25 counts: recall >= level)
//   levels .30–.50: max(.5, .6, .4)    = .6  (interpolated up from .5 at .50)
//   levels .55–.75: max(.6, .4)        = .6  (.75 counts)
//   levels .80–1.0: .4
// AP = (5·1 + 10·.6 + 5·.4)/20 = 13/20 = .65.
TEST(PrInterpolation, TwentyLevelsHandExample) {
  std::vector<bool> hits(10, false);
  for (int rank : {1, 4, 5, 10}) hits[rank - 1] = true;
  const Scores s = ScoreRanking(hits);
  const double want[kRecallLevels] = {1,  1,  1,  1,  1,  .6, .6, .6, .6, .6,
                                      .6, .6, .6, .6, .6, .4, .4, .4, .4, .4};
  for (int l = 0; l < kRecallLevels; ++l) {
    EXPECT_NEAR(s.pr[l], want[l], kEps) << "recall level " << RecallLevel(l);
  }
  EXPECT_NEAR(s.ap, 0.65, kEps);
}

// C − 1 = 10; hits at ranks 1, 2, 3 and 7..13 of 20. The third hit has recall
// 3/10 = .30 exactly (a level: 0.05·6 in floating point is 0.30000000000000004,
// which must not exclude it), precision 1. Hits 4..10 at ranks 7..13 have
// recall .4 .. 1 and precision (k − 3)/k, rising to 10/13 at rank 13.
//   levels .05–.30 (6): 1;  levels .35–1.0 (14): 10/13
// AP = (6 + 14·10/13)/20 = 218/260.
TEST(PrInterpolation, RecallExactlyOnALevelCounts) {
  std::vector<bool> hits(20, false);
  for (int rank : {1, 2, 3, 7, 8, 9, 10, 11, 12, 13}) hits[rank - 1] = true;
  const Scores s = ScoreRanking(hits);
  for (int l = 0; l < kRecallLevels; ++l) {
    EXPECT_NEAR(s.pr[l], l < 6 ? 1.0 : 10.0 / 13, kEps)
        << "recall level " << RecallLevel(l);
  }
  EXPECT_NEAR(s.ap, 218.0 / 260, kEps);
}

// E looks at the top 32 only: 40 relevant at ranks 1..40 of 50 gives 32 hits
// in the top 32: P = 1, R = 32/40 = .8, E = 2·.8/1.8 = 8/9. FT = ST = 1,
// DCG = 1 (ideal order).
TEST(Metrics, EUsesTheTop32) {
  std::vector<bool> hits(50, false);
  for (int i = 0; i < 40; ++i) hits[i] = true;
  const Scores s = ScoreRanking(hits);
  EXPECT_NEAR(s.e, 8.0 / 9, kEps);
  EXPECT_NEAR(s.ft, 1, kEps);
  EXPECT_NEAR(s.st, 1, kEps);
  EXPECT_NEAR(s.dcg, 1, kEps);
  EXPECT_NEAR(s.ap, 1, kEps);
}

// Listing only a1 a2 b1 c1 (a subset of the class file): A has 2 listed
// members, B has 1 (b1 is now skipped too). Submatrix of the example:
//   a1: 0  .5 .2 .1  -> c1 b1 a2: hit at rank 3, P 1/3: NN 0, FT 0, ST 0 (top
//   2) a2: .3 0  .3 .7  -> a1 b1 c1: hit at rank 1: NN 1, FT 1, ST 1
TEST(Metrics, ClassSizesCountListedModelsOnly) {
  const Example ex = MakeExample();
  const std::vector<int> keep = {0, 1, 3, 5};
  std::vector<std::string> models;
  DistanceMatrix d(4);
  for (int i = 0; i < 4; ++i) {
    models.push_back(ex.models[keep[i]]);
    for (int j = 0; j < 4; ++j) d.at(i, j) = ex.d.at(keep[i], keep[j]);
  }
  absl::StatusOr<Evaluation> ev = Evaluate(d, ex.cla, models);
  ASSERT_TRUE(ev.ok()) << ev.status();
  EXPECT_EQ(ev->queries, 2);
  EXPECT_EQ(ev->skipped, 2);
  EXPECT_NEAR(ev->mean.nn, 0.5, kEps);
  EXPECT_NEAR(ev->mean.ft, 0.5, kEps);
  EXPECT_NEAR(ev->mean.ap, (1.0 / 3 + 1) / 2, kEps);
}

TEST(Metrics, RejectsNaNWithItsPlace) {
  Example ex = MakeExample();
  ex.d.at(2, 4) = std::numeric_limits<float>::quiet_NaN();
  absl::StatusOr<Evaluation> ev = Evaluate(ex.d, ex.cla, ex.models);
  ASSERT_FALSE(ev.ok());
  EXPECT_EQ(ev.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(
      ev.status().message().find("'a3' (row 2) to 'b2' (column 4) is NaN"),
      absl::string_view::npos)
      << ev.status();
}

TEST(Metrics, RejectsAModelMissingFromTheClassFile) {
  Example ex = MakeExample();
  ex.models[3] = "zz";
  absl::StatusOr<Evaluation> ev = Evaluate(ex.d, ex.cla, ex.models);
  ASSERT_FALSE(ev.ok());
  EXPECT_NE(ev.status().message().find(
                "'zz' (position 4 of the list) is not in the class file"),
            absl::string_view::npos)
      << ev.status();
}

TEST(Metrics, RejectsADuplicateInTheList) {
  Example ex = MakeExample();
  ex.models[5] = "a1";
  absl::StatusOr<Evaluation> ev = Evaluate(ex.d, ex.cla, ex.models);
  ASSERT_FALSE(ev.ok());
  EXPECT_NE(ev.status().message().find("'a1' is listed twice"),
            absl::string_view::npos)
      << ev.status();
}

TEST(Metrics, RejectsASizeMismatch) {
  Example ex = MakeExample();
  ex.models.pop_back();
  absl::StatusOr<Evaluation> ev = Evaluate(ex.d, ex.cla, ex.models);
  ASSERT_FALSE(ev.ok());
  EXPECT_NE(ev.status().message().find("6 × 6 but the models list has 5"),
            absl::string_view::npos)
      << ev.status();
}

TEST(Metrics, FailsWhenEveryClassIsASingleton) {
  absl::StatusOr<Classification> cla =
      Classification::FromClasses({{"A", "0", {"a"}}, {"B", "0", {"b"}}});
  ASSERT_TRUE(cla.ok());
  absl::StatusOr<Evaluation> ev = Evaluate(DistanceMatrix(2), *cla, {"a", "b"});
  ASSERT_FALSE(ev.ok());
  EXPECT_NE(ev.status().message().find("no query left"),
            absl::string_view::npos);
}

// Per class. The class file lists an empty parent class, W = {w1, w2}, the
// singleton S = {s1} and P = {p1, p2, p3}; the models list is
// p1 p2 p3 w1 w2 s1. Rows:
//   p*: .1 to the other p's, 1 to everything else  -> P is perfect: NN = FT =
//       ST = DCG = AP = 1; E: 2 hits in the top 32, P = 2/32, R = 1: 2/17
//   w1: s1 .05, p1 .06, w2 .2, the rest 1          -> the one hit at rank 3:
//   w2: s1 .05, p2 .06, w1 .2, the rest 1             NN = FT = ST = 0 (top 1,
//       top 2), DCG = (1/l2 3)/1, E: P = 1/32, R = 1: 2/33, AP = 1/3
//   s1: skipped (C = 1)
struct PerClassExample {
  Classification cla;
  std::vector<std::string> models = {"p1", "p2", "p3", "w1", "w2", "s1"};
  DistanceMatrix d{6};
};

PerClassExample MakePerClassExample() {
  PerClassExample ex;
  ex.cla = *Classification::FromClasses({{"root", "0", {}},
                                         {"W", "root", {"w1", "w2"}},
                                         {"S", "root", {"s1"}},
                                         {"P", "root", {"p1", "p2", "p3"}}});
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      if (i == j) continue;
      ex.d.at(i, j) = i < 3 && j < 3 ? .1f : 1.0f;
    }
  }
  ex.d.at(3, 5) = .05f;  // w1: s1, p1, w2
  ex.d.at(3, 0) = .06f;
  ex.d.at(3, 4) = .2f;
  ex.d.at(4, 5) = .05f;  // w2: s1, p2, w1
  ex.d.at(4, 1) = .06f;
  ex.d.at(4, 3) = .2f;
  return ex;
}

TEST(PerClass, KnownScoresInClassFileOrderWithoutSingletons) {
  const PerClassExample ex = MakePerClassExample();
  absl::StatusOr<Evaluation> ev = Evaluate(ex.d, ex.cla, ex.models);
  ASSERT_TRUE(ev.ok()) << ev.status();
  ASSERT_EQ(ev->per_class.size(), 2u);
  const ClassResult& w = ev->per_class[0];
  const ClassResult& p = ev->per_class[1];
  EXPECT_EQ(w.name, "W");
  EXPECT_EQ(w.size, 2);
  EXPECT_EQ(w.queries, 2);
  EXPECT_NEAR(w.mean.nn, 0, kEps);
  EXPECT_NEAR(w.mean.ft, 0, kEps);
  EXPECT_NEAR(w.mean.st, 0, kEps);
  EXPECT_NEAR(w.mean.dcg, 1 / std::log2(3.0), kEps);
  EXPECT_NEAR(w.mean.e, 2.0 / 33, kEps);
  EXPECT_NEAR(w.mean.ap, 1.0 / 3, kEps);
  ExpectConstantPr(w.mean.pr, 1.0 / 3, 1.0 / 3);

  EXPECT_EQ(p.name, "P");
  EXPECT_EQ(p.size, 3);
  EXPECT_EQ(p.queries, 3);
  for (double v : {p.mean.nn, p.mean.ft, p.mean.st, p.mean.dcg, p.mean.ap}) {
    EXPECT_NEAR(v, 1, kEps);
  }
  EXPECT_NEAR(p.mean.e, 2.0 / 17, kEps);
  ExpectConstantPr(p.mean.pr, 1, 1);

  EXPECT_EQ(ev->skipped, 1);  // s1, whose class has no row
  EXPECT_EQ(ev->class_of, (std::vector<int>{3, 3, 3, 1, 1, 2}));
}

// Weighted by their query counts, the class means are the overall means.
void ExpectClassMeansGiveTheOverallMeans(const Evaluation& ev) {
  Scores sum;
  int queries = 0;
  for (const ClassResult& c : ev.per_class) {
    queries += c.queries;
    sum.nn += c.queries * c.mean.nn;
    sum.ft += c.queries * c.mean.ft;
    sum.st += c.queries * c.mean.st;
    sum.e += c.queries * c.mean.e;
    sum.dcg += c.queries * c.mean.dcg;
    sum.ap += c.queries * c.mean.ap;
    for (int l = 0; l < kRecallLevels; ++l)
      sum.pr[l] += c.queries * c.mean.pr[l];
  }
  ASSERT_EQ(queries, ev.queries);
  EXPECT_NEAR(sum.nn / queries, ev.mean.nn, kEps);
  EXPECT_NEAR(sum.ft / queries, ev.mean.ft, kEps);
  EXPECT_NEAR(sum.st / queries, ev.mean.st, kEps);
  EXPECT_NEAR(sum.e / queries, ev.mean.e, kEps);
  EXPECT_NEAR(sum.dcg / queries, ev.mean.dcg, kEps);
  EXPECT_NEAR(sum.ap / queries, ev.mean.ap, kEps);
  for (int l = 0; l < kRecallLevels; ++l) {
    EXPECT_NEAR(sum.pr[l] / queries, ev.mean.pr[l], kEps);
  }
}

TEST(PerClass, WeightedByQueriesTheyReproduceTheOverallMeans) {
  const PerClassExample pc = MakePerClassExample();
  absl::StatusOr<Evaluation> ev = Evaluate(pc.d, pc.cla, pc.models);
  ASSERT_TRUE(ev.ok()) << ev.status();
  ExpectClassMeansGiveTheOverallMeans(*ev);

  const Example ex = MakeExample();  // the hand-worked one: B, then A
  ev = Evaluate(ex.d, ex.cla, ex.models);
  ASSERT_TRUE(ev.ok()) << ev.status();
  ASSERT_EQ(ev->per_class.size(), 2u);
  EXPECT_EQ(ev->per_class[0].name, "B");
  EXPECT_EQ(ev->per_class[1].name, "A");
  EXPECT_NEAR(ev->per_class[0].mean.nn, 0.5, kEps);      // b1 0, b2 1
  EXPECT_NEAR(ev->per_class[1].mean.nn, 1.0 / 3, kEps);  // a2 only
  ExpectClassMeansGiveTheOverallMeans(*ev);
}

}  // namespace
}  // namespace radish::eval
