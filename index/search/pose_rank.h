// Exact ranking of a query given in several poses (docs/retrieval.md
// "Pose-tolerant matching"): a row's score is the minimum over the poses of
// Score(component, pose, row), the same pose for both components. Ties go
// by id as in rank.h; with one pose these agree bit for bit with rank.h's.
// `metric` is the index identity's, as in rank.h.
#ifndef RADISH_INDEX_SEARCH_POSE_RANK_H_
#define RADISH_INDEX_SEARCH_POSE_RANK_H_

#include <cstddef>
#include <vector>

#include "absl/types/span.h"
#include "index/distance/metric.h"
#include "index/distance/row_set.h"
#include "index/search/rank.h"
#include "index/search/search_options.h"

namespace radish::index {

// The k best of `candidates` (row numbers, duplicates allowed), or of every
// row when `candidates` is null, scored with normalisers `m`.
std::vector<ScoredRow> PosesTopK(
    absl::Span<const float* const> poses, const RowSet& rows, size_t g_size,
    size_t l_size, const std::vector<size_t>* candidates, Component component,
    const Normalisers& m, size_t k,
    DistanceMetric metric = DistanceMetric::kMeanL1);

// Per-query normalisation over several poses: M_c is the maximum of d_c over
// every pose and every row; `weight_local` then weighs the hybrid distance
// (weighting.h). *used gets the unweighted maxima.
std::vector<ScoredRow> PosesPerQueryTopK(
    absl::Span<const float* const> poses, const RowSet& rows, size_t g_size,
    size_t l_size, Component component, double weight_local, size_t k,
    Normalisers* used, DistanceMetric metric = DistanceMetric::kMeanL1);

// Results whose d_g, d_l are those of the pose that gives each row its score
// under `m` (the first such pose).
std::vector<SearchResult> PosesToResults(
    absl::Span<const float* const> poses, const RowSet& rows, size_t g_size,
    size_t l_size, Component component, const Normalisers& m,
    absl::Span<const ScoredRow> ranked,
    DistanceMetric metric = DistanceMetric::kMeanL1);

}  // namespace radish::index

#endif  // RADISH_INDEX_SEARCH_POSE_RANK_H_
