// Exact ranking of a query given in several poses (docs/retrieval.md
// "Pose-tolerant matching"): a row's score is the minimum over the poses of
// Score(component, pose, row), the same pose for both components. Ties go
// by id as in rank.h; with one pose these agree bit for bit with rank.h's.
//
// With a pose group (pose_group.h) and the rows' keys, rows are visited in
// ascending order of their lower bound (the key distance) and scoring stops
// once k exact scores beat every remaining bound; within a row, a pose is
// abandoned once its partial sum exceeds what could still rank. Both skip
// only work: the results are those of scoring every candidate in every
// pose, bit for bit.
#ifndef RADISH_INDEX_SEARCH_POSE_RANK_H_
#define RADISH_INDEX_SEARCH_POSE_RANK_H_

#include <cstddef>
#include <functional>
#include <limits>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/functional/function_ref.h"
#include "absl/types/span.h"
#include "index/distance/metric.h"
#include "index/distance/row_set.h"
#include "index/search/pose_group.h"
#include "index/search/rank.h"
#include "index/search/search_options.h"

namespace radish::index {

// A query in every pose, scored under one ScoreParams (rank.h). Without a
// group the poses are the query rows as given (the caller's own poses);
// with one, every query row in every pose of the group (query-major), and
// each query row's key. Built once per search; the const methods only read,
// so threads may share one.
class PosedQuery {
 public:
  PosedQuery(const PoseGroup* group, absl::Span<const float* const> queries,
             const ScoreParams& params);

  absl::Span<const float* const> poses() const { return poses_; }
  // Whether LowerBound() is available (a group: keys exist).
  bool bounded() const { return group_ != nullptr; }
  const ScoreParams& params() const { return params_; }
  size_t dim() const { return params_.dim(); }

  // The minimum over the poses of the row's score. When that minimum
  // exceeds `bound`, any value above `bound` may be returned instead (the
  // work past it is skipped).
  double Score(const float* row,
               double bound = std::numeric_limits<double>::infinity()) const;
  // The first pose giving Score(row).
  size_t BestPose(const float* row) const;
  // A lower bound of Score(row) from the row's key (bounded() only).
  double LowerBound(const float* key) const;

 private:
  const PoseGroup* group_;
  ScoreParams params_;
  size_t query_count_;
  // Weights of one coordinate's |difference| in the score, per component.
  double w_g_ = 0, w_l_ = 0;
  std::vector<float> posed_storage_;
  std::vector<const float*> poses_;
  std::vector<float> key_storage_;  // one key per query row
};

// The key of stored row `row` (PoseGroup::Key): a copy the backend keeps, or
// computed into `scratch` (dim floats). Called from two threads at once
// when a ranking splits its work (SpareThreads::Split), each with its own
// scratch.
using RowKeys = absl::FunctionRef<const float*(size_t row, float* scratch)>;

// The k best of `candidates` (row numbers, duplicates allowed), or of every
// row when `candidates` is null, by q.Score(row) / divisor(row) (a positive
// divisor: 1 for the plain ranking, the context scale for contextual
// ranking). `keys` (for a bounded query) enables pruning; null scores every
// candidate. With a spare thread lent to this thread (SpareThreads::Lease)
// the rankings here split their work in two, so `divisor` and `keys` must
// bear calls from two threads at once.
std::vector<ScoredRow> PosesTopK(
    const PosedQuery& q, const RowSet& rows,
    const std::vector<size_t>* candidates, size_t k, const RowKeys* keys,
    absl::FunctionRef<double(size_t)> divisor = [](size_t) { return 1.0; });

// The pruned ranking in two steps, for a caller that ranks one set of
// candidates more than once (the contextual ranking: the query's radius,
// then the order): every distinct row of `candidates` (every row when null)
// with the lower bound of its score (q.bounded() only), and the k best of
// those rows as PosesTopK ranks them.
std::vector<ScoredRow> PoseLowerBounds(const PosedQuery& q, const RowSet& rows,
                                       const std::vector<size_t>* candidates,
                                       const RowKeys& keys);
//
// `scores`, when given, carries what one ranking learnt to the next: each
// row scored records its score, or the bound it was found to exceed, and a
// row already there is not scored again (its known score is used, or its
// known bound prunes it). The results are those without it, bit for bit.
struct KnownScore {
  double value;
  bool exact;  // else the score is above value
};
using KnownScores = absl::flat_hash_map<size_t, KnownScore>;

std::vector<ScoredRow> PrunedPosesTopK(
    const PosedQuery& q, const RowSet& rows, std::vector<ScoredRow> bounds,
    size_t k,
    absl::FunctionRef<double(size_t)> divisor = [](size_t) { return 1.0; },
    KnownScores* scores = nullptr);

// Per-query normalisation over several poses (spec §1.7): M_c is the
// maximum of d_c over every pose of `q` and every row (q's own normalisers
// are not used).
Normalisers PosesMaxima(const PosedQuery& q, const RowSet& rows);

// Results whose d_g, d_l are those of the pose that gives each row its score
// (the first such pose).
std::vector<SearchResult> PosesToResults(const PosedQuery& q,
                                         const RowSet& rows,
                                         absl::Span<const ScoredRow> ranked);

}  // namespace radish::index

#endif  // RADISH_INDEX_SEARCH_POSE_RANK_H_
