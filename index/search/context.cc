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

std::vector<ScoredRow> ContextualTopK(
    std::vector<ScoredRow> scored, const RowSet& rows, double query_radius,
    const ContextRadii& radii, absl::FunctionRef<double(size_t)> radius_of,
    size_t k) {
  const double rq = std::max(query_radius, kMinContextRadius);
  for (ScoredRow& s : scored) {
    auto it = radii.by_id.find(rows.id(s.row));
    const double rx = it != radii.by_id.end() ? it->second : radius_of(s.row);
    s.score = s.score / std::sqrt(rq * std::max(rx, kMinContextRadius));
  }
  TopK top(k, rows);
  for (const ScoredRow& s : scored) top.Push(s.score, s.row);
  return top.Take();
}

}  // namespace radish::index
