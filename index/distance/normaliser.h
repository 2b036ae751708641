// spec §1.7 normalisers M_g, M_l.
//
// `global`: GlobalNormaliser keeps M_c (c = g, l) for the stored set.
// - Exact mode (n <= exact_limit, default 2048): M_c is the exact largest
//   pairwise d_c. An insert can only raise it; Add() compares each new row
//   with every stored row and with the rest of its batch: O(n) per row.
// - Approximate mode (n > exact_limit): per component, a chain of up to K
//   anchors [default 4] found by iterated farthest points: a_0 = the row with
//   the smallest id, a_{i+1} = the row farthest from a_i (ties: smallest id),
//   stopping early when the chain returns to an earlier anchor. M_c is the
//   largest distance seen from any anchor to any row (and any exact value
//   from before the switch). Bound: d_c is a metric, so for the diameter D_c
//   and any point a, D_c = d(p, q) <= d(p, a) + d(a, q) <= 2 max_j d(a, j);
//   hence D_c / 2 <= M_c <= D_c, and on real and clustered data the chain
//   makes it much tighter (tests/index/distance/normaliser_test.cc measures
//   it). Add() compares each new row with the K anchors: O(K) per row, and
//   rebuilds the chains over the whole set whenever it has doubled since
//   they were built (amortised O(2K) per row), so anchors chosen early do
//   not go stale as the set grows; maxima only ever rise.
// - Deterministic: Recompute() depends only on the content (ids and rows);
//   Add() only on the content and the order of batches. The state is
//   persisted by the index (Encode/Decode) so a reopen continues it exactly.
// - Deletes and replacements: the maxima stay as they were (stale() is set),
//   an upper bound of the new set's diameter that may overestimate it until
//   Recompute(); anchors that left the set remain valid anchors for the lower
//   bound D_c / 2 <= M_c.
//
// `per-query`: PerQueryScan gives M_c = max_j d_c(q, j) over the stored set,
// with each row's distances from the same pass.
//
// Not thread-safe: the index serialises writers and copies value() out.
#ifndef RADISH_INDEX_DISTANCE_NORMALISER_H_
#define RADISH_INDEX_DISTANCE_NORMALISER_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "index/distance/metric.h"
#include "index/distance/row_set.h"

namespace radish::index {

struct GlobalNormaliserOptions {
  // Largest set size kept exact (all-pairs maxima).
  size_t exact_limit = 2048;
  // Anchors per component in approximate mode.
  int anchors = 4;
};

class GlobalNormaliser {
 public:
  // `metric` is the index identity's: M_c is the largest d_c under it.
  GlobalNormaliser(const GlobalNormaliserOptions& options, size_t g_size,
                   size_t l_size,
                   DistanceMetric metric = DistanceMetric::kMeanL1);

  // From scratch over `rows`; clears stale().
  void Recompute(const RowSet& rows);
  // `added` rows join `existing` (which must not contain them yet).
  void Add(const RowSet& existing, const RowSet& added);
  // Rows left the set; the maxima become an upper bound (file comment).
  void NoteRemoval() { stale_ = true; }

  // M_g, M_l; 0 while fewer than two rows were seen.
  Normalisers value() const { return {m_g_, m_l_}; }
  bool approximate() const { return approximate_; }
  bool stale() const { return stale_; }
  size_t anchor_count() const { return anchors_g_.size() + anchors_l_.size(); }
  // Bumped whenever the anchors change, so the owner persists them only then.
  uint64_t anchors_generation() const { return anchors_generation_; }

  // The small part (mode, maxima) and the anchors, persisted separately.
  std::string EncodeMaxima() const;
  std::string EncodeAnchors() const;
  absl::Status Decode(absl::string_view maxima, absl::string_view anchors);

 private:
  struct Anchor {
    std::string id;
    std::vector<float> row;
  };
  // Builds one component's chain; returns its largest distance.
  double BuildChain(const RowSet& rows, size_t offset, size_t len,
                    std::vector<Anchor>* chain) const;

  GlobalNormaliserOptions options_;
  size_t g_size_, l_size_;
  DistanceMetric metric_;
  bool approximate_ = false;
  bool stale_ = false;
  double m_g_ = 0, m_l_ = 0;
  std::vector<Anchor> anchors_g_, anchors_l_;
  uint64_t anchors_generation_ = 0;
  // Set size when the chains were last built (approximate mode).
  uint64_t chains_built_at_ = 0;
};

// Every row's (d_g, d_l) from q, and their maxima as the per-query
// normalisers.
struct PerQueryResult {
  std::vector<ComponentDistances> distances;  // by row index
  Normalisers normalisers;
};
PerQueryResult PerQueryScan(const float* q, const RowSet& rows, size_t g_size,
                            size_t l_size,
                            DistanceMetric metric = DistanceMetric::kMeanL1);

}  // namespace radish::index

#endif  // RADISH_INDEX_DISTANCE_NORMALISER_H_
