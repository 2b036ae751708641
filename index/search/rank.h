// Exact ranking: the exhaustive scan (exhaustive.cc) and re-ranking of
// pre-filter candidates (rerank.cc). Both score with metric.h's ScoreRows /
// Score, so for the same rows they agree bit for bit, and both order by
// ascending score, ties by id (SPEC §1.7). `metric` is the index identity's
// (mean L1 unless the records say L2).
#ifndef RADISH_INDEX_SEARCH_RANK_H_
#define RADISH_INDEX_SEARCH_RANK_H_

#include <cstddef>
#include <vector>

#include "absl/types/span.h"
#include "index/distance/metric.h"
#include "index/distance/row_set.h"
#include "index/search/search_options.h"

namespace radish::index {

struct ScoredRow {
  double score;
  size_t row;
};

// The k best rows of `rows` by Score(component, ., m), sorted.
std::vector<ScoredRow> ExhaustiveTopK(
    const float* q, const RowSet& rows, size_t g_size, size_t l_size,
    Component component, const Normalisers& m, size_t k,
    DistanceMetric metric = DistanceMetric::kMeanL1);

// The same under per-query normalisation (SPEC §1.7): one pass gives each
// row's d_g, d_l and their maxima, a second ranks.
std::vector<ScoredRow> ExhaustivePerQueryTopK(
    const float* q, const RowSet& rows, size_t g_size, size_t l_size,
    Component component, size_t k, Normalisers* used,
    DistanceMetric metric = DistanceMetric::kMeanL1);

// The k best among `candidates` (row numbers, duplicates allowed).
std::vector<ScoredRow> RerankTopK(
    const float* q, const RowSet& rows, size_t g_size, size_t l_size,
    std::vector<size_t> candidates, Component component, const Normalisers& m,
    size_t k, DistanceMetric metric = DistanceMetric::kMeanL1);

// Results with ids and both raw distances.
std::vector<SearchResult> ToResults(
    const float* q, const RowSet& rows, size_t g_size, size_t l_size,
    absl::Span<const ScoredRow> ranked,
    DistanceMetric metric = DistanceMetric::kMeanL1);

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
