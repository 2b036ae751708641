// The exact scan: every row scored, the k best kept.
#include <algorithm>

#include "index/distance/normaliser.h"
#include "index/search/rank.h"

namespace radish::index {

void TopK::Push(double score, size_t row) {
  auto worse = [this](const ScoredRow& a, const ScoredRow& b) {
    return Before(a.score, a.row, b);  // max-heap on rank: worst on top
  };
  if (k_ == 0) return;
  if (heap_.size() < k_) {
    heap_.push_back({score, row});
    std::push_heap(heap_.begin(), heap_.end(), worse);
    return;
  }
  // Most rows lose on the score alone; only ties look at ids.
  if (score > heap_.front().score || !Before(score, row, heap_.front())) {
    return;
  }
  std::pop_heap(heap_.begin(), heap_.end(), worse);
  heap_.back() = {score, row};
  std::push_heap(heap_.begin(), heap_.end(), worse);
}

std::vector<ScoredRow> TopK::Take() {
  std::vector<ScoredRow> out = std::move(heap_);
  heap_.clear();
  std::sort(out.begin(), out.end(),
            [this](const ScoredRow& a, const ScoredRow& b) {
              return Before(a.score, a.row, b);
            });
  return out;
}

namespace {

template <Component C, DistanceMetric M>
std::vector<ScoredRow> Scan(const float* q, const RowSet& rows, size_t g_size,
                            size_t l_size, const Normalisers& m, size_t k) {
  TopK top(k, rows);
  const size_t dim = g_size + l_size;
  double score;
  for (size_t i = 0; i < rows.size(); ++i) {
    ScoreRows<C, M>(q, rows.row(i), 1, dim, g_size, l_size, m, &score);
    top.Push(score, i);
  }
  return top.Take();
}

template <DistanceMetric M>
std::vector<ScoredRow> ScanFor(const float* q, const RowSet& rows,
                               size_t g_size, size_t l_size,
                               Component component, const Normalisers& m,
                               size_t k) {
  switch (component) {
    case Component::kGlobal:
      return Scan<Component::kGlobal, M>(q, rows, g_size, l_size, m, k);
    case Component::kLocal:
      return Scan<Component::kLocal, M>(q, rows, g_size, l_size, m, k);
    case Component::kHybrid:
      break;
  }
  return Scan<Component::kHybrid, M>(q, rows, g_size, l_size, m, k);
}

}  // namespace

std::vector<ScoredRow> ExhaustiveTopK(const float* q, const RowSet& rows,
                                      size_t g_size, size_t l_size,
                                      Component component, const Normalisers& m,
                                      size_t k, DistanceMetric metric) {
  if (metric == DistanceMetric::kL2) {
    return ScanFor<DistanceMetric::kL2>(q, rows, g_size, l_size, component, m,
                                        k);
  }
  return ScanFor<DistanceMetric::kMeanL1>(q, rows, g_size, l_size, component, m,
                                          k);
}

std::vector<ScoredRow> ExhaustivePerQueryTopK(
    const float* q, const RowSet& rows, size_t g_size, size_t l_size,
    Component component, size_t k, Normalisers* used, DistanceMetric metric) {
  PerQueryResult pq = PerQueryScan(q, rows, g_size, l_size, metric);
  *used = pq.normalisers;
  TopK top(k, rows);
  for (size_t i = 0; i < rows.size(); ++i) {
    top.Push(Score(component, pq.distances[i], pq.normalisers), i);
  }
  return top.Take();
}

std::vector<SearchResult> ToResults(const float* q, const RowSet& rows,
                                    size_t g_size, size_t l_size,
                                    absl::Span<const ScoredRow> ranked,
                                    DistanceMetric metric) {
  std::vector<SearchResult> out;
  out.reserve(ranked.size());
  for (const ScoredRow& s : ranked) {
    ComponentDistances d =
        RowDistances(q, rows.row(s.row), g_size, l_size, metric);
    out.push_back({std::string(rows.id(s.row)), s.score, d.d_g, d.d_l});
  }
  return out;
}

}  // namespace radish::index
