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
//
// Each item keeps its k smallest distances, not only their mean, so that a
// write updates the radii it changes without searching for every item again
// (search/context_cache.h): a new item x enters the neighbourhood of y
// exactly when d(x, y) is below y's k-th distance (the distance is
// symmetric: the pose minimum over a group of poses).
#ifndef RADISH_INDEX_SEARCH_CONTEXT_H_
#define RADISH_INDEX_SEARCH_CONTEXT_H_

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/types/span.h"
#include "index/distance/metric.h"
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

// One item's neighbourhood: its (at most k) smallest distances to other
// stored items, ascending, and the radius they give.
struct Neighbourhood {
  std::vector<double> nearest;
  double radius = 1;
};

// Every stored item's neighbourhood, by id, for one key under the weighted
// normalisers `m` its distances were measured with.
struct ContextTable {
  ContextKey key;
  Normalisers m;
  uint64_t generation = 0;  // the Index's last write it reflects
  // Which whole computation made it, counted from 1 by the ContextCache that
  // published it (0: never published); single writes applied since keep it.
  uint64_t serial = 0;
  absl::flat_hash_map<std::string, Neighbourhood> by_id;
};

// The mean of the k smallest scores of `ascending` (sorted), leaving out row
// `skip` (the item itself); at least kMinContextRadius. With no other row
// the radius is 1, which leaves distances as they are.
double NeighbourhoodRadius(absl::Span<const ScoredRow> ascending, size_t k,
                           std::optional<size_t> skip);

// The neighbourhood of `ascending` (sorted) as NeighbourhoodRadius sees it.
Neighbourhood NeighbourhoodOf(absl::Span<const ScoredRow> ascending, size_t k,
                              std::optional<size_t> skip);

// Offers a new neighbour at distance `d` to `n` (of size k): it enters when
// `n` has fewer than k distances or `d` is below the k-th. A distance equal
// to one already held (within rounding) is the same neighbour offered
// again and is ignored. Returns whether `n` changed.
bool OfferNeighbour(Neighbourhood& n, double d, size_t k);

// The distance below which a new item enters `n` (infinity while `n` has
// fewer than k).
double EntryBound(const Neighbourhood& n, size_t k);

// sqrt(r(q) r(x)), each radius at least kMinContextRadius: items rank by
// d(q, x) divided by this.
double ContextDivisor(double query_radius, double item_radius);

}  // namespace radish::index

#endif  // RADISH_INDEX_SEARCH_CONTEXT_H_
