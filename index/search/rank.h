// Exact ranking: the exhaustive scan (exhaustive.cc) and re-ranking of
// pre-filter candidates (rerank.cc). Both score with metric.h's ScoreRows /
// Score, so for the same rows they agree bit for bit, and both order by
// ascending score, ties by id (spec §1.7). What they score with is one
// ScoreParams, the index identity's layout and metric among it.
#ifndef RADISH_INDEX_SEARCH_RANK_H_
#define RADISH_INDEX_SEARCH_RANK_H_

#include <cstddef>
#include <vector>

#include "absl/functional/function_ref.h"
#include "absl/types/span.h"
#include "index/distance/metric.h"
#include "index/distance/row_set.h"
#include "index/search/search_options.h"

namespace radish::index {

struct ScoredRow {
  double score;
  size_t row;
};

// How a kernel scores rows [G | L] against a query: the record layout and
// metric (the index identity's), the component that ranks and, for the
// hybrid one, the normalisers it divides by.
struct ScoreParams {
  size_t g_size = 0;
  size_t l_size = 0;
  DistanceMetric metric = DistanceMetric::kMeanL1;
  Component component = Component::kHybrid;
  Normalisers m;

  size_t dim() const { return g_size + l_size; }
};

// Score(p.component, ., p.m) of one row against `q`.
double ScoreRow(const ScoreParams& p, const float* q, const float* row);

// The k best rows of `rows` by ScoreRow, sorted.
std::vector<ScoredRow> ExhaustiveTopK(const float* q, const RowSet& rows,
                                      const ScoreParams& p, size_t k);

// The same under per-query normalisation (spec §1.7): one pass gives each
// row's d_g, d_l and their maxima, which replace p.m, a second ranks.
std::vector<ScoredRow> ExhaustivePerQueryTopK(const float* q,
                                              const RowSet& rows,
                                              const ScoreParams& p, size_t k);

// The k best among `candidates` (row numbers, duplicates allowed).
std::vector<ScoredRow> RerankTopK(const float* q, const RowSet& rows,
                                  std::vector<size_t> candidates,
                                  const ScoreParams& p, size_t k);

// Filtered exact scans (a filter of SearchOptions::only_ids), both as
// ExhaustiveTopK scores. The k best of `sorted_rows` (ascending, no
// duplicates): for a filter that admits few rows, turned into row numbers.
std::vector<ScoredRow> ScanRowsTopK(const float* q, const RowSet& rows,
                                    absl::Span<const size_t> sorted_rows,
                                    const ScoreParams& p, size_t k);
// The k best rows `admit` admits: every row is scored and `admit` asked only
// of one that would enter the top k, so a filter that admits most rows costs
// about the unfiltered scan plus a few tests.
std::vector<ScoredRow> ExhaustiveTopKWhere(
    const float* q, const RowSet& rows, const ScoreParams& p, size_t k,
    absl::FunctionRef<bool(size_t)> admit);

// Results with ids and both raw distances (p's layout and metric).
std::vector<SearchResult> ToResults(const float* q, const RowSet& rows,
                                    const ScoreParams& p,
                                    absl::Span<const ScoredRow> ranked);

// Keeps the k best (score, id) seen so far.
class TopK {
 public:
  TopK(size_t k, const RowSet& rows) : k_(k), rows_(rows) {}
  // Whether (score, row) ranks before `b`.
  bool Before(double score, size_t row, const ScoredRow& b) const {
    return score < b.score ||
           (score == b.score && rows_.id(row) < rows_.id(b.row));
  }
  void Push(double score, size_t row);
  // Whether Push(score, row) would keep it.
  bool Keeps(double score, size_t row) const {
    return k_ > 0 && (heap_.size() < k_ || (score <= heap_.front().score &&
                                            Before(score, row, heap_.front())));
  }
  // Whether k rows are held; then worst_score() is the k-th best score.
  bool full() const { return k_ > 0 && heap_.size() == k_; }
  double worst_score() const { return heap_.front().score; }
  // Sorted best first; the TopK is empty afterwards.
  std::vector<ScoredRow> Take();

 private:
  size_t k_;
  const RowSet& rows_;
  std::vector<ScoredRow> heap_;  // worst on top
};

}  // namespace radish::index

#endif  // RADISH_INDEX_SEARCH_RANK_H_
