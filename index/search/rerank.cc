// Exact re-ranking of pre-filter candidates (style F2).
#include <algorithm>

#include "index/search/rank.h"

namespace radish::index {

std::vector<ScoredRow> RerankTopK(const float* q, const RowSet& rows,
                                  std::vector<size_t> candidates,
                                  const ScoreParams& p, size_t k) {
  std::sort(candidates.begin(), candidates.end());
  candidates.erase(std::unique(candidates.begin(), candidates.end()),
                   candidates.end());
  return ScanRowsTopK(q, rows, candidates, p, k);
}

}  // namespace radish::index
