// FlannPrefilter: a CandidateSource over a FLANN index (kd-trees, k-means or
// hierarchical clustering) with a weighted L1 distance (WeightedL1 below).
//
// Rows: FLANN keeps one pointer per point. The source keeps the rows it was
// built over alive (a RowTable::Frozen view, shared with the index's table,
// or chunks it copied itself) and never calls addPoints, so concurrent
// Propose() calls only read (see candidate_source.h). FLANN's exceptions are
// caught here and returned as statuses.
//
// Hierarchical clustering searches its trees in the spec's `walks`: with 2,
// two independent searches over half the trees each, with half the checks
// each, their proposals merged. The second runs on a spare core when one is
// idle (spare_threads.h) and after the first otherwise, so the proposals
// are the same under any load. Two walks lower the latency on an idle
// machine, but at 1M they proposed fewer of the right items than one walk
// with as many checks (docs/performance.md, "Two walks"), so one is the
// default; one walk computes each node's distances in two halves when the
// search has a spare thread lent (SpareThreads::Lease), with the same
// results. Each searching thread keeps its branch queue and a bit per point
// between searches.
#ifndef RADISH_INDEX_SEARCH_FLANN_PREFILTER_H_
#define RADISH_INDEX_SEARCH_FLANN_PREFILTER_H_

#include <cmath>
#include <memory>
#include <type_traits>
#include <vector>

#include "absl/status/statusor.h"
#include "index/distance/metric.h"
#include "index/search/candidate_source.h"
#include "index/search/factory.h"
#include "index/search/row_table.h"

namespace radish::index {

// FLANN distance functor: w_g * L1 over the first g_size entries plus
// w_l * L1 over the rest. With w_c = 1 / (n_c M_c) it is the hybrid distance
// on raw rows [G | L], i.e. plain L1 in the scaled space, without a scaled
// copy of the rows. accum_dist weighs one coordinate the same way, which is
// what FLANN's kd-tree needs for its lower bounds.
struct WeightedL1 {
  typedef bool is_kdtree_distance;
  typedef float ElementType;
  typedef float ResultType;

  size_t g_size = 0;
  float w_g = 1;
  float w_l = 1;

  template <typename It1, typename It2>
  ResultType operator()(It1 a, It2 b, size_t size,
                        ResultType /*worst_dist*/ = -1) const {
    const size_t g = std::min(g_size, size);
    if constexpr (std::is_convertible_v<It1, const float*> &&
                  std::is_convertible_v<It2, const float*>) {
      return w_g * L1Sum(a, b, g) + w_l * L1Sum(a + g, b + g, size - g);
    } else {
      ResultType sg = 0, sl = 0;
      for (size_t i = 0; i < g; ++i) sg += std::abs(a[i] - b[i]);
      for (size_t i = g; i < size; ++i) sl += std::abs(a[i] - b[i]);
      return w_g * sg + w_l * sl;
    }
  }
  template <typename U, typename V>
  ResultType accum_dist(const U& a, const V& b, int dim) const {
    return weight(static_cast<size_t>(dim)) * std::abs(a - b);
  }
  // The weight of coordinate d: w_g in G, w_l in L.
  float weight(size_t d) const { return d < g_size ? w_g : w_l; }
};

class FlannPrefilter final : public CandidateSource {
 public:
  // Over `rows` (kept alive by the source) in the space of `distance`.
  static absl::StatusOr<std::unique_ptr<CandidateSource>> Build(
      const PrefilterSpec& spec, RowTable::Frozen rows, WeightedL1 distance);
  ~FlannPrefilter() override;

  std::string Spec() const override { return spec_.ToString(); }
  size_t size() const override { return rows_.n; }
  size_t memory_bytes() const override;
  absl::Status Propose(const float* query, size_t count, int checks,
                       std::vector<uint32_t>* out) const override;
  // Hierarchical clustering walks its trees as Propose() does and keeps the
  // points it checks by weighted distance (and by plain distance for
  // plain_out); other kinds propose as CandidateSource's default does.
  absl::Status ProposeWeighted(const float* query, size_t count, int checks,
                               absl::Span<const float> weights,
                               size_t plain_count, std::vector<uint32_t>* out,
                               std::vector<uint32_t>* plain_out) const override;

 private:
  struct Impl;
  FlannPrefilter(const PrefilterSpec& spec, RowTable::Frozen rows);

  PrefilterSpec spec_;
  RowTable::Frozen rows_;  // FLANN points into these chunks
  std::unique_ptr<Impl> impl_;
};

}  // namespace radish::index

#endif  // RADISH_INDEX_SEARCH_FLANN_PREFILTER_H_
