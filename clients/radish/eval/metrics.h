// Retrieval metrics under the Princeton Shape Benchmark conventions (spec §4).
//
// Every model of the models list is a query. Its ranked list is every OTHER
// model of the list by ascending distance (row `query` of the matrix), ties
// broken by list order. With C = the size of the query's class among the
// listed models, a query with C = 1 is skipped; otherwise, for the ranked list
// with hits at some ranks (1-based):
//   NN   1 if rank 1 is a hit
//   FT   hits in the top C − 1, / (C − 1)
//   ST   hits in the top 2(C − 1), / (C − 1)
//   E    over the top 32: P = hits/32, R = hits/(C − 1),
//        2PR/(P + R); 0 without a hit
//   DCG  (G_1 + Σ_{i≥2} G_i / log2 i) over the whole list,
//        / (1 + Σ_{j=2}^{C−1} 1/log2 j)
//   PR   at recall levels 0.05, 0.10, …, 1.00: the largest precision at
//        any rank whose recall is at least the level; AP = the mean of the 20
// and each reported metric is the mean over the queries (micro average).
// Per class, the same means over the class's queries (ClassResult): weighted
// by their query counts they give the overall means back.
//
// Pure functions of their inputs; safe to call from any thread.
#ifndef RADISH_CLIENTS_RADISH_EVAL_METRICS_H_
#define RADISH_CLIENTS_RADISH_EVAL_METRICS_H_

#include <array>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "clients/radish/eval/cla.h"
#include "clients/radish/eval/distance_matrix.h"

namespace radish::eval {

inline constexpr int kRecallLevels = 20;
inline constexpr int kETopK = 32;

// Interpolated precision at recall RecallLevel(0) .. RecallLevel(19).
using PrCurve = std::array<double, kRecallLevels>;
// (k + 1) / 20: 0.05, 0.10, …, 1.00.
constexpr double RecallLevel(int k) {
  return (k + 1) / static_cast<double>(kRecallLevels);
}

// The scores of one query, or (in Metrics) their means.
struct Scores {
  double nn = 0;
  double ft = 0;
  double st = 0;
  double e = 0;
  double dcg = 0;
  double ap = 0;
  PrCurve pr{};
};

// Scores one ranked list: hits[i] says whether the result at rank i + 1 is of
// the query's class. The list must be the whole ranked list (every other
// model), so its number of hits is C − 1; at least one hit is required.
Scores ScoreRanking(const std::vector<bool>& hits);

// The other models for `query` (indices into the matrix) in rank order:
// ascending distance, equal distances in index (list) order.
std::vector<int> RankOthers(const DistanceMatrix& d, int query);

struct QueryResult {
  int model = 0;       // index into the models list
  int class_size = 0;  // C among the listed models
  Scores scores;
};

// One class's means over its queries.
struct ClassResult {
  std::string name;  // as in the class file
  int size = 0;      // listed models of the class (C)
  int queries = 0;   // its models evaluated as queries: C (C >= 2)
  Scores mean;
};

struct Evaluation {
  Scores mean;                         // the metrics: means over queries
  int queries = 0;                     // models evaluated as queries
  int models = 0;                      // models in the list (matrix size)
  int skipped = 0;                     // queries skipped (class of one)
  std::vector<QueryResult> per_query;  // in list order
  // Every class with a query, in class-file order; classes with fewer than
  // two listed models are left out, as their models are as queries.
  std::vector<ClassResult> per_class;
  // Per listed model (list order): its class, an index into cla.classes().
  std::vector<int> class_of;
};

// Evaluates `d`, whose rows and columns follow `models`, against `cla`.
// Fails (InvalidArgument) when the sizes disagree, a model is missing from
// the class file or listed twice, a distance is NaN, or no query is left.
// Models of the class file that are not in the list are ignored (class sizes
// count listed models only).
absl::StatusOr<Evaluation> Evaluate(const DistanceMatrix& d,
                                    const Classification& cla,
                                    const std::vector<std::string>& models);

}  // namespace radish::eval

#endif  // RADISH_CLIENTS_RADISH_EVAL_METRICS_H_
