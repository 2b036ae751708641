// The queries an evaluation scored worst, with the top of their ranked lists:
// what `radish eval --html` shows so that a reader sees why a class fails.
//
// Pure functions of their inputs; safe to call from any thread.
#ifndef RADISH_CLIENTS_RADISH_EVAL_WORST_QUERIES_H_
#define RADISH_CLIENTS_RADISH_EVAL_WORST_QUERIES_H_

#include <string>
#include <vector>

#include "clients/radish/eval/cla.h"
#include "clients/radish/eval/distance_matrix.h"
#include "clients/radish/eval/metrics.h"

namespace radish::eval {

struct RankedHit {
  std::string id;
  std::string class_name;
  bool same_class = false;  // a hit: of the query's class
};

struct WorstQuery {
  std::string id;
  std::string class_name;
  int class_size = 0;
  Scores scores;
  std::vector<RankedHit> top;  // ranks 1..top_k, as RankOthers orders them
};

// The `n` queries of `ev` with the lowest DCG (fewer when there are fewer
// queries), lowest first; equal DCGs in list order. `ev` must come from
// Evaluate(d, cla, models).
std::vector<WorstQuery> WorstQueries(const Evaluation& ev,
                                     const DistanceMatrix& d,
                                     const Classification& cla,
                                     const std::vector<std::string>& models,
                                     int n, int top_k = 5);

}  // namespace radish::eval

#endif  // RADISH_CLIENTS_RADISH_EVAL_WORST_QUERIES_H_
