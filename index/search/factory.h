// The one place a pre-filter string is parsed and printed (style F3):
//   "exact"                                   no pre-filter: scan everything
//   "flann-kdtree:trees=4,checks=128"         FLANN randomized kd-trees
//   "flann-kmeans:branching=32,iterations=5,checks=128"
//                                             FLANN hierarchical k-means
//   "flann-hc:branching=32,trees=4,leaf=100,checks=128,walks=1,pivot_bits=auto"
//                                             FLANN hierarchical clustering,
//                                             its trees searched in `walks`
//                                             (1 or 2) independent walks,
//                                             steered by pivots in 8-bit
//                                             codes or 32-bit floats (auto:
//                                             as PivotBitsFor says)
// Omitted keys take the defaults shown; ToString prints every key, so a
// printed spec parses back to itself.
#ifndef RADISH_INDEX_SEARCH_FACTORY_H_
#define RADISH_INDEX_SEARCH_FACTORY_H_

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "index/search/candidate_source.h"
#include "index/search/row_table.h"

namespace radish::index {

struct PrefilterSpec {
  enum class Kind { kExact, kFlannKdtree, kFlannKmeans, kFlannHc };
  Kind kind = Kind::kFlannKdtree;
  int trees = 4;       // kdtree, hc
  int checks = 128;    // leaves / points visited per search (FLANN checks)
  int branching = 32;  // kmeans, hc
  int iterations = 5;  // kmeans
  int leaf = 100;      // hc: leaf size
  // hc: 1, FLANN's one walk over every tree; 2, two walks over half the
  // trees each, with half the checks each, the second on a spare core when
  // one is idle: lower latency, lower recall at 1M (flann_prefilter.h).
  int walks = 1;
  // hc: 8, the walk steers by byte codes of each node's pivots, kept
  // together (pivot_blocks.h): faster, the same recall, about 11 % more
  // memory than the rows; 32, by their float rows, FLANN's. kAutoPivotBits
  // ("auto"): 8 over plain rows, 32 over a keyed table's keys, whose ranks
  // already take the index near its memory budget (docs/performance.md).
  static constexpr int kAutoPivotBits = 0;
  int pivot_bits = kAutoPivotBits;
  // pivot_bits as a build over rows (keyed or not) takes it: 8 or 32.
  int PivotBitsFor(bool keyed) const {
    if (pivot_bits != kAutoPivotBits) return pivot_bits;
    return keyed ? 32 : 8;
  }
  // FLANN's random choices are seeded with this, so a flann-hc or
  // flann-kmeans build is repeatable (the kd-tree shuffles unseeded).
  int seed = 1;

  std::string ToString() const;
};

absl::StatusOr<PrefilterSpec> ParsePrefilterSpec(absl::string_view s);

// Builds a source over `points` (n rows of `dim` floats, copied into chunks
// the source keeps) in plain L1.
// InvalidArgument for kExact (it has no source), Internal if FLANN throws.
absl::StatusOr<std::unique_ptr<CandidateSource>> BuildCandidateSource(
    const PrefilterSpec& spec, std::vector<float> points, size_t dim);

// Builds a source over raw rows [G | L] shared with a RowTable (no copy), in
// the weighted L1 space w_g * L1(G) + w_l * L1(L): with w_c = 1 / (n_c M_c)
// the hybrid distance under normalisers M. Queries are raw rows too.
absl::StatusOr<std::unique_ptr<CandidateSource>> BuildCandidateSource(
    const PrefilterSpec& spec, RowTable::Frozen rows, size_t g_size, float w_g,
    float w_l);

}  // namespace radish::index

#endif  // RADISH_INDEX_SEARCH_FACTORY_H_
