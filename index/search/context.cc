#include "index/search/context.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace radish::index {
namespace {

// Relative rounding under which two distances count as one neighbour's:
// the same pair measured from either end sums in another order.
constexpr double kSameDistance = 1e-9;

double MeanOf(const std::vector<double>& nearest) {
  if (nearest.empty()) return 1;
  double sum = 0;
  for (double d : nearest) sum += d;
  return std::max(sum / static_cast<double>(nearest.size()), kMinContextRadius);
}

}  // namespace

double NeighbourhoodRadius(absl::Span<const ScoredRow> ascending, size_t k,
                           std::optional<size_t> skip) {
  return NeighbourhoodOf(ascending, k, skip).radius;
}

Neighbourhood NeighbourhoodOf(absl::Span<const ScoredRow> ascending, size_t k,
                              std::optional<size_t> skip) {
  Neighbourhood n;
  n.nearest.reserve(std::min(k, ascending.size()));
  for (const ScoredRow& s : ascending) {
    if (n.nearest.size() == k) break;
    if (skip && s.row == *skip) continue;
    n.nearest.push_back(s.score);
  }
  n.radius = MeanOf(n.nearest);
  return n;
}

double EntryBound(const Neighbourhood& n, size_t k) {
  return n.nearest.size() < k ? std::numeric_limits<double>::infinity()
                              : n.nearest.back();
}

bool OfferNeighbour(Neighbourhood& n, double d, size_t k) {
  if (k == 0 || !(d < EntryBound(n, k))) return false;
  auto at = std::lower_bound(n.nearest.begin(), n.nearest.end(), d);
  const double tolerance = kSameDistance * std::max(d, kMinContextRadius);
  if ((at != n.nearest.end() && *at - d <= tolerance) ||
      (at != n.nearest.begin() && d - *(at - 1) <= tolerance)) {
    return false;
  }
  n.nearest.insert(at, d);
  if (n.nearest.size() > k) n.nearest.pop_back();
  n.radius = MeanOf(n.nearest);
  return true;
}

double ContextDivisor(double query_radius, double item_radius) {
  return std::sqrt(std::max(query_radius, kMinContextRadius) *
                   std::max(item_radius, kMinContextRadius));
}

}  // namespace radish::index
