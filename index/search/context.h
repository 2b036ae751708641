// Contextual ranking (docs/retrieval.md "Contextual ranking"): the contextual
// dissimilarity measure of Jégou, Harzallah and Schmid (CVPR 2007) over the
// hybrid distance. Each item x has a neighbourhood radius r(x), the mean of
// its k smallest distances to the other stored items; a query q gets r(q)
// the same way from its own results; and items rank by
//
//   d'(q, x) = d(q, x) / sqrt(r(q) r(x)).
//
// Items in dense regions (many near neighbours of any class) are pushed
// back and items in sparse regions pulled forward, which evens out the
// "hub" items that appear near everything. On the dev set it lifts DCG by
// about 0.02 at k between 10 and 30 (docs/retrieval.md).
#ifndef RADISH_INDEX_SEARCH_CONTEXT_H_
#define RADISH_INDEX_SEARCH_CONTEXT_H_

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "absl/container/flat_hash_map.h"
#include "absl/functional/function_ref.h"
#include "absl/status/statusor.h"
#include "absl/types/span.h"
#include "index/distance/row_set.h"
#include "index/search/rank.h"

namespace radish::index {

// Radii below this count as it: identical copies would otherwise divide by 0.
inline constexpr double kMinContextRadius = 1e-12;

// What a set of radii was computed for: the neighbourhood size and the local
// weight of the hybrid distance they measure.
struct ContextKey {
  size_t k = 0;
  double weight_local = 0.5;
  bool operator==(const ContextKey&) const = default;
};

// Every stored item's radius, by id, and what they were computed for.
struct ContextRadii {
  ContextKey key;
  uint64_t generation = 0;  // the Index's write generation they describe
  absl::flat_hash_map<std::string, double> by_id;
};

// The mean of the k smallest scores of `ascending` (sorted), leaving out row
// `skip` (the item itself); at least kMinContextRadius. With no other row
// the radius is 1, which leaves distances as they are.
double NeighbourhoodRadius(absl::Span<const ScoredRow> ascending, size_t k,
                           std::optional<size_t> skip);

// The radius of every row of `rows`, by id: `radius_of(row)`.
absl::StatusOr<ContextRadii> ComputeContextRadii(
    const RowSet& rows, ContextKey key,
    absl::FunctionRef<absl::StatusOr<double>(size_t)> radius_of);

// sqrt(r(q) r(x)), each radius at least kMinContextRadius: items rank by
// d(q, x) divided by this.
double ContextDivisor(double query_radius, double item_radius);

}  // namespace radish::index

#endif  // RADISH_INDEX_SEARCH_CONTEXT_H_
