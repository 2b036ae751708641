#include "clients/radish/eval/worst_queries.h"

#include <algorithm>
#include <utility>

namespace radish::eval {

std::vector<WorstQuery> WorstQueries(const Evaluation& ev,
                                     const DistanceMatrix& d,
                                     const Classification& cla,
                                     const std::vector<std::string>& models,
                                     int n, int top_k) {
  std::vector<const QueryResult*> order;
  order.reserve(ev.per_query.size());
  for (const QueryResult& qr : ev.per_query) order.push_back(&qr);
  std::stable_sort(order.begin(), order.end(),
                   [](const QueryResult* a, const QueryResult* b) {
                     return a->scores.dcg < b->scores.dcg;
                   });
  order.resize(std::min(order.size(), static_cast<size_t>(std::max(n, 0))));

  const auto class_name = [&](int model) -> const std::string& {
    return cla.classes()[ev.class_of[model]].name;
  };
  std::vector<WorstQuery> worst;
  for (const QueryResult* qr : order) {
    WorstQuery w{models[qr->model],
                 class_name(qr->model),
                 qr->class_size,
                 qr->scores,
                 {}};
    const std::vector<int> ranked = RankOthers(d, qr->model);
    const size_t shown = std::min(ranked.size(), static_cast<size_t>(top_k));
    for (size_t r = 0; r < shown; ++r) {
      const int m = ranked[r];
      w.top.push_back(
          {models[m], class_name(m), ev.class_of[m] == ev.class_of[qr->model]});
    }
    worst.push_back(std::move(w));
  }
  return worst;
}

}  // namespace radish::eval
