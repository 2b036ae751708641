// Exact re-ranking of pre-filter candidates (STYLE F2).
#include <algorithm>

#include "index/search/rank.h"

namespace radish::index {

std::vector<ScoredRow> RerankTopK(const float* q, const RowSet& rows,
                                  size_t g_size, size_t l_size,
                                  std::vector<size_t> candidates,
                                  Component component, const Normalisers& m,
                                  size_t k, DistanceMetric metric) {
  std::sort(candidates.begin(), candidates.end());
  candidates.erase(std::unique(candidates.begin(), candidates.end()),
                   candidates.end());
  TopK top(k, rows);
  const size_t dim = g_size + l_size;
  for (size_t r : candidates) {
    double score;
    ScoreRowsDispatch(component, q, rows.row(r), 1, dim, g_size, l_size, m,
                      &score, metric);
    top.Push(score, r);
  }
  return top.Take();
}

}  // namespace radish::index
