// ContextWeights: the weights contextual ranking proposes with
// (BackendView::ProposeWeighted). Item x weighs 1 / sqrt(r(x)), so the
// pre-filter's walk and the order of its proposals follow
// d(q, x) / sqrt(r(x)): the contextual order (search/context.h) up to the
// query's radius, a constant of each query. Plain proposals hold the items
// nearest the query, and miss those that sparse neighbourhoods lift from
// deep in the plain order (docs/performance.md, "Proposing in the
// contextual order").
//
// Weights are made for one build of the candidate source and one whole
// computation of the radii (a pass over the set), and shared by the searches
// until either changes. Radii that single writes update meanwhile do not
// move them: they only guide proposals, and the ranking divides by the
// radii as they are. An item without a radius weighs as the median radius
// does.
//
// Thread-safe.
#ifndef RADISH_INDEX_CONTEXT_WEIGHTS_H_
#define RADISH_INDEX_CONTEXT_WEIGHTS_H_

#include <cstdint>
#include <memory>

#include "absl/base/thread_annotations.h"
#include "index/backend/vector_backend.h"
#include "index/search/context.h"
#include "index/sync.h"

namespace radish::index {

class ContextWeights {
 public:
  // The weights for `view`'s candidate source under `radii`; null when the
  // view has no source, `radii` is empty, or another call is making them
  // (its searches propose plainly meanwhile rather than wait). The first
  // call after either changes makes them: a pass over the set.
  std::shared_ptr<const ProposalWeights> For(const BackendView& view,
                                             const ContextTable& radii) const
      ABSL_LOCKS_EXCLUDED(mu_);

 private:
  mutable Mutex mu_;
  mutable std::shared_ptr<const ProposalWeights> current_ ABSL_GUARDED_BY(mu_);
  mutable uint64_t radii_serial_ ABSL_GUARDED_BY(mu_) = 0;
  mutable bool making_ ABSL_GUARDED_BY(mu_) = false;
};

}  // namespace radish::index

#endif  // RADISH_INDEX_CONTEXT_WEIGHTS_H_
