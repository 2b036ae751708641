#include "index/search/context.h"

#include <algorithm>
#include <cmath>

namespace radish::index {

double NeighbourhoodRadius(absl::Span<const ScoredRow> ascending, size_t k,
                           std::optional<size_t> skip) {
  double sum = 0;
  size_t used = 0;
  for (const ScoredRow& s : ascending) {
    if (used == k) break;
    if (skip && s.row == *skip) continue;
    sum += s.score;
    ++used;
  }
  if (used == 0) return 1;
  return std::max(sum / static_cast<double>(used), kMinContextRadius);
}

absl::StatusOr<ContextRadii> ComputeContextRadii(
    const RowSet& rows, ContextKey key,
    absl::FunctionRef<absl::StatusOr<double>(size_t)> radius_of) {
  ContextRadii out;
  out.key = key;
  out.by_id.reserve(rows.size());
  for (size_t r = 0; r < rows.size(); ++r) {
    absl::StatusOr<double> radius = radius_of(r);
    if (!radius.ok()) return radius.status();
    out.by_id[rows.id(r)] = *radius;
  }
  return out;
}

double ContextDivisor(double query_radius, double item_radius) {
  return std::sqrt(std::max(query_radius, kMinContextRadius) *
                   std::max(item_radius, kMinContextRadius));
}

}  // namespace radish::index
