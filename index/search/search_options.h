// Per-call search knobs (style F5) and the result type.
#ifndef RADISH_INDEX_SEARCH_SEARCH_OPTIONS_H_
#define RADISH_INDEX_SEARCH_SEARCH_OPTIONS_H_

#include <memory>
#include <optional>
#include <string>

#include "absl/container/flat_hash_set.h"
#include "absl/strings/string_view.h"
#include "index/distance/metric.h"

namespace radish::index {

// spec §1.7: which normalisers the hybrid distance divides by.
enum class Normalisation { kGlobal, kPerQuery };

struct SearchOptions {
  // Results wanted; 1..IndexOptions::max_k.
  int k = 10;
  // The pre-filter proposes k * candidate_factor items for exact re-ranking
  // ((k + context_k) * candidate_factor for contextual ranking); larger
  // raises recall and cost. 0: the index's for the ranking
  // (IndexOptions::candidate_factor, 8, or contextual_candidate_factor, 16);
  // else 1..IndexOptions::max_candidate_factor.
  int candidate_factor = 0;
  Component component = Component::kHybrid;
  // w, the local component's share of the hybrid distance, in [0, 1]:
  // d = 2 ((1 - w) d_g / M_g + w d_l / M_l). The factor 2 keeps the default
  // 0.5 equal, bit for bit, to the unweighted d_g / M_g + d_l / M_l
  // (search/weighting.h). Only the hybrid component reads it; the
  // pre-filter still proposes in the unweighted space, so far from 0.5 a
  // small candidate_factor loses recall (exact = true does not). An index of
  // one-component records (L empty) ignores it: d = d_g / M_g, and the local
  // component is InvalidArgument there.
  double weight_local = 0.5;
  Normalisation normalisation = Normalisation::kGlobal;
  // Scan every item exactly, whatever the pre-filter.
  bool exact = false;
  // Pre-filter effort override (FLANN `checks`); 0 keeps the index's for
  // the ranking (the pre-filter's own, or IndexOptions::contextual_checks
  // for contextual ranking).
  int checks = 0;
  // Contextual ranking (search/context.h) over neighbourhoods of this many
  // items; 0: off (spec's plain distance). Hybrid component and global
  // normalisation only. 1..IndexOptions::max_context_k.
  int context_k = 0;
  // Only these stored ids may be results (a filter the caller evaluated, on
  // tags say); ids not stored are ignored; null: every item. Ranking stays
  // exact among them: the pre-filter proposes more candidates the fewer
  // match, and a set it cannot serve (small, or too few of its proposals
  // match) is scanned exactly. Normalisers, per-query maxima and context
  // radii are still those of the whole stored set.
  std::shared_ptr<const absl::flat_hash_set<std::string>> only_ids;
};

// One ranked result: d ranks (the chosen component, normalised for hybrid);
// d_g and d_l are always the raw spec distances.
struct SearchResult {
  std::string id;
  double d = 0;
  double d_g = 0;
  double d_l = 0;
};

}  // namespace radish::index

#endif  // RADISH_INDEX_SEARCH_SEARCH_OPTIONS_H_
