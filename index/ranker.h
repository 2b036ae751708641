// Ranker: how one search ranks a backend view's rows (docs/retrieval.md),
// chosen once from the search's options: per-query normalisation, the
// contextual ranking, or the plain exact hybrid distance, each over the
// pre-filter's candidates where there are any (hybrid, global
// normalisation, not `exact`) and over every row otherwise. A query is a
// list of rows, one per pose the caller gives; with the identity's pose
// group, every row in every pose of it (pose_rank.h).
//
// The Index (index.h) validates the query and owns the caches (pose group,
// context radii); this file only ranks. Thread-compatible: a search reads.
#ifndef RADISH_INDEX_RANKER_H_
#define RADISH_INDEX_RANKER_H_

#include <cstddef>
#include <memory>
#include <optional>
#include <vector>

#include "absl/functional/function_ref.h"
#include "absl/status/statusor.h"
#include "absl/types/span.h"
#include "index/backend/vector_backend.h"
#include "index/search/context.h"
#include "index/search/pose_group.h"
#include "index/search/search_options.h"

namespace radish::index {

// What one search ranks.
struct RankQuery {
  // [G | L] rows of the locked identity's sizes; at least one.
  absl::Span<const float* const> rows;
  // The stored row the query is (search by id): left out of the query's own
  // context radius.
  std::optional<size_t> self_row;
};

// How hard a context radius looks for its item's neighbours: the
// pre-filter proposes (k + 1) * candidate_factor items with `checks` (0: the
// pre-filter's own), each scored exactly. The index takes both from
// IndexOptions::context_checks and context_candidate_factor.
struct NeighbourSearch {
  int checks = 0;
  int candidate_factor = 1;
};

// What ranking reads beyond the view: the identity's pose group (or null),
// the index's context radii for a key under weighted normalisers, handed to
// a callback that ranks with them, the weights contextual ranking proposes
// with under those radii (search/context_weights.h; null: plain proposals),
// and how hard a radius searches.
struct RankInputs {
  const BackendView& view;
  const PoseGroup* group;
  absl::FunctionRef<absl::Status(ContextKey, const Normalisers&,
                                 absl::FunctionRef<void(const ContextTable&)>)>
      with_context;
  absl::FunctionRef<std::shared_ptr<const ProposalWeights>(const ContextTable&)>
      context_weights;
  NeighbourSearch context_search;
};

// The k best of the view's rows for `query` under `options` (validated by
// the caller); InvalidArgument for the local component of a one-component
// record.
absl::StatusOr<std::vector<SearchResult>> Rank(const RankInputs& inputs,
                                               const RankQuery& query,
                                               const SearchOptions& options);

// Stored row `row`'s neighbourhood (context.h): its k nearest other rows
// under the weighted normalisers `m`, in every pose of `group`; the
// neighbours are proposed by the backend when it can, scanned otherwise.
// With `nearest_rows`, also those rows, nearest first.
absl::StatusOr<Neighbourhood> StoredNeighbourhood(
    const BackendView& view, const PoseGroup* group, size_t row, size_t k,
    const Normalisers& m, NeighbourSearch effort,
    std::vector<size_t>* nearest_rows = nullptr);

// Calls found(r, score) for every stored row r near `row` (any row of the
// identity's layout, stored or not) whose score, the minimum over the poses
// of `group` under `m`, is at most bound(r): the rows the backend proposes
// for a search of `row`'s k nearest (every row when it cannot propose).
absl::Status ForEachNearRow(const BackendView& view, const PoseGroup* group,
                            const float* row, size_t k, const Normalisers& m,
                            NeighbourSearch effort,
                            absl::FunctionRef<double(size_t)> bound,
                            absl::FunctionRef<void(size_t, double)> found);

}  // namespace radish::index

#endif  // RADISH_INDEX_RANKER_H_
