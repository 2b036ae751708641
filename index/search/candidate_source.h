// CandidateSource: a pre-filter that proposes items near a query for exact
// re-ranking (style F2: the shape of faiss's IndexRefine). It indexes points
// numbered 0..size()-1 in the scaled L1 space [G / (n_G M_g), L / (n_L M_l)],
// where plain L1 is the hybrid distance under fixed normalisers; the index's
// sources hold raw rows [G | L] and weigh the components instead of scaling
// the rows (factory.h), so queries are raw rows too.
//
// A source is immutable once built and keeps its points alive (FLANN keeps
// pointers into them; they may be shared, read-only, with a RowTable), so
// Propose() may run on many threads at once. The index never adds points to
// a built source: it builds a new one and swaps it in.
#ifndef RADISH_INDEX_SEARCH_CANDIDATE_SOURCE_H_
#define RADISH_INDEX_SEARCH_CANDIDATE_SOURCE_H_

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/types/span.h"

namespace radish::index {

class CandidateSource {
 public:
  virtual ~CandidateSource() = default;
  // The factory string that builds this source ("flann-kdtree:trees=4,...").
  virtual std::string Spec() const = 0;
  virtual size_t size() const = 0;
  virtual size_t memory_bytes() const = 0;
  // Replaces *out with up to `count` point numbers near `query` (dim floats,
  // in the source's space). `checks` > 0 overrides the built-in effort.
  virtual absl::Status Propose(const float* query, size_t count, int checks,
                               std::vector<uint32_t>* out) const = 0;
  // Propose() with each point's distance multiplied by weights[p] (one a
  // point, all positive), so points with small weights come from further
  // out: contextual ranking divides distances by a per-item scale. With
  // `plain_out`, also the `plain_count` points nearest by the plain distance
  // among those the same search checks (the contextual ranking's query
  // radius needs them; one search serves both). A source that cannot weigh
  // its search gives one plain proposal of the larger count for both.
  virtual absl::Status ProposeWeighted(const float* query, size_t count,
                                       int checks,
                                       absl::Span<const float> /*weights*/,
                                       size_t plain_count,
                                       std::vector<uint32_t>* out,
                                       std::vector<uint32_t>* plain_out) const {
    const size_t n =
        plain_out != nullptr ? std::max(count, plain_count) : count;
    absl::Status s = Propose(query, n, checks, out);
    if (s.ok() && plain_out != nullptr) *plain_out = *out;
    return s;
  }
};

}  // namespace radish::index

#endif  // RADISH_INDEX_SEARCH_CANDIDATE_SOURCE_H_
