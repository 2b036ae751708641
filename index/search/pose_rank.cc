#include "index/search/pose_rank.h"

#include <algorithm>

#include "index/search/weighting.h"

namespace radish::index {
namespace {

// Scores row `r` against every pose; the minimum and the first pose giving
// it.
struct PoseScore {
  double score;
  size_t pose;
};

PoseScore MinOverPoses(absl::Span<const float* const> poses, const float* row,
                       size_t g_size, size_t l_size, Component component,
                       const Normalisers& m, DistanceMetric metric) {
  const size_t dim = g_size + l_size;
  PoseScore best{0, 0};
  for (size_t p = 0; p < poses.size(); ++p) {
    double score;
    ScoreRowsDispatch(component, poses[p], row, 1, dim, g_size, l_size, m,
                      &score, metric);
    if (p == 0 || score < best.score) best = {score, p};
  }
  return best;
}

}  // namespace

std::vector<ScoredRow> PosesTopK(absl::Span<const float* const> poses,
                                 const RowSet& rows, size_t g_size,
                                 size_t l_size,
                                 const std::vector<size_t>* candidates,
                                 Component component, const Normalisers& m,
                                 size_t k, DistanceMetric metric) {
  TopK top(k, rows);
  if (candidates == nullptr) {
    for (size_t r = 0; r < rows.size(); ++r) {
      top.Push(
          MinOverPoses(poses, rows.row(r), g_size, l_size, component, m, metric)
              .score,
          r);
    }
    return top.Take();
  }
  std::vector<size_t> unique = *candidates;
  std::sort(unique.begin(), unique.end());
  unique.erase(std::unique(unique.begin(), unique.end()), unique.end());
  for (size_t r : unique) {
    top.Push(
        MinOverPoses(poses, rows.row(r), g_size, l_size, component, m, metric)
            .score,
        r);
  }
  return top.Take();
}

std::vector<ScoredRow> PosesPerQueryTopK(absl::Span<const float* const> poses,
                                         const RowSet& rows, size_t g_size,
                                         size_t l_size, Component component,
                                         double weight_local, size_t k,
                                         Normalisers* used,
                                         DistanceMetric metric) {
  // Two passes (maxima, then scores) keep memory O(1) per row whatever the
  // number of poses.
  Normalisers maxima{0, 0};
  for (const float* q : poses) {
    for (size_t r = 0; r < rows.size(); ++r) {
      const ComponentDistances d =
          RowDistances(q, rows.row(r), g_size, l_size, metric);
      maxima.m_g = std::max(maxima.m_g, d.d_g);
      maxima.m_l = std::max(maxima.m_l, d.d_l);
    }
  }
  *used = maxima;
  return PosesTopK(poses, rows, g_size, l_size, nullptr, component,
                   WeightedNormalisers(maxima, weight_local), k, metric);
}

std::vector<SearchResult> PosesToResults(absl::Span<const float* const> poses,
                                         const RowSet& rows, size_t g_size,
                                         size_t l_size, Component component,
                                         const Normalisers& m,
                                         absl::Span<const ScoredRow> ranked,
                                         DistanceMetric metric) {
  std::vector<SearchResult> out;
  out.reserve(ranked.size());
  for (const ScoredRow& s : ranked) {
    const float* row = rows.row(s.row);
    const size_t pose =
        MinOverPoses(poses, row, g_size, l_size, component, m, metric).pose;
    const ComponentDistances d =
        RowDistances(poses[pose], row, g_size, l_size, metric);
    out.push_back({std::string(rows.id(s.row)), s.score, d.d_g, d.d_l});
  }
  return out;
}

}  // namespace radish::index
