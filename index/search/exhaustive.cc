// The exact scan: every row scored, the k best kept.
#include <algorithm>

#include "index/distance/normaliser.h"
#include "index/search/rank.h"

namespace radish::index {
namespace {

// Rows fetched ahead of the one a candidate scan scores.
constexpr size_t kScanAhead = 8;

}  // namespace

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

double ScoreRow(const ScoreParams& p, const float* q, const float* row) {
  double score;
  ScoreRowsDispatch(p.component, q, row, 1, p.dim(), p.g_size, p.l_size, p.m,
                    &score, p.metric);
  return score;
}

namespace {

// Runs body.template operator()<C, M>() for p's component and metric.
template <typename Body>
std::vector<ScoredRow> Dispatched(const ScoreParams& p, const Body& body) {
  auto of_metric = [&]<DistanceMetric M>() {
    switch (p.component) {
      case Component::kGlobal:
        return body.template operator()<Component::kGlobal, M>();
      case Component::kLocal:
        return body.template operator()<Component::kLocal, M>();
      case Component::kHybrid:
        break;
    }
    return body.template operator()<Component::kHybrid, M>();
  };
  return p.metric == DistanceMetric::kL2
             ? of_metric.template operator()<DistanceMetric::kL2>()
             : of_metric.template operator()<DistanceMetric::kMeanL1>();
}

}  // namespace

std::vector<ScoredRow> ExhaustiveTopK(const float* q, const RowSet& rows,
                                      const ScoreParams& p, size_t k) {
  return ExhaustiveTopKWhere(q, rows, p, k, [](size_t) { return true; });
}

std::vector<ScoredRow> ScanRowsTopK(const float* q, const RowSet& rows,
                                    absl::Span<const size_t> sorted_rows,
                                    const ScoreParams& p, size_t k) {
  return Dispatched(p, [&]<Component C, DistanceMetric M>() {
    TopK top(k, rows);
    std::vector<float> scratch(p.dim());
    double score;
    // Scattered rows, each scored quickly: fetch several ahead.
    VisitPrefetched(rows, sorted_rows, kScanAhead, [&](size_t r) {
      ScoreRows<C, M>(q, rows.row(r, scratch.data()), 1, p.dim(), p.g_size,
                      p.l_size, p.m, &score);
      top.Push(score, r);
    });
    return top.Take();
  });
}

std::vector<ScoredRow> ExhaustiveTopKWhere(
    const float* q, const RowSet& rows, const ScoreParams& p, size_t k,
    absl::FunctionRef<bool(size_t)> admit) {
  return Dispatched(p, [&]<Component C, DistanceMetric M>() {
    TopK top(k, rows);
    std::vector<float> scratch(p.dim());
    double score;
    for (size_t i = 0; i < rows.size(); ++i) {
      ScoreRows<C, M>(q, rows.row(i, scratch.data()), 1, p.dim(), p.g_size,
                      p.l_size, p.m, &score);
      if (top.Keeps(score, i) && admit(i)) top.Push(score, i);
    }
    return top.Take();
  });
}

std::vector<ScoredRow> ExhaustivePerQueryTopK(const float* q,
                                              const RowSet& rows,
                                              const ScoreParams& p, size_t k) {
  PerQueryResult pq = PerQueryScan(q, rows, p.g_size, p.l_size, p.metric);
  TopK top(k, rows);
  for (size_t i = 0; i < rows.size(); ++i) {
    top.Push(Score(p.component, pq.distances[i], pq.normalisers), i);
  }
  return top.Take();
}

std::vector<SearchResult> ToResults(const float* q, const RowSet& rows,
                                    const ScoreParams& p,
                                    absl::Span<const ScoredRow> ranked) {
  std::vector<SearchResult> out;
  out.reserve(ranked.size());
  std::vector<float> scratch(p.dim());
  for (const ScoredRow& s : ranked) {
    ComponentDistances d = RowDistances(q, rows.row(s.row, scratch.data()),
                                        p.g_size, p.l_size, p.metric);
    out.push_back({std::string(rows.id(s.row)), s.score, d.d_g, d.d_l});
  }
  return out;
}

}  // namespace radish::index
