#include "index/ranker.h"

#include <algorithm>
#include <string>

#include "absl/strings/str_cat.h"
#include "index/search/pose_rank.h"
#include "index/search/rank.h"
#include "index/search/weighting.h"

namespace radish::index {
namespace {

// The union of every row's proposal of `count` items (duplicates kept),
// weighted by `weights` unless null, and with `plain_out`, the union of each
// weighted search's `plain_count` plain nearest; nullopt when the backend
// has no candidate source, so everything is scanned.
absl::StatusOr<std::optional<std::vector<size_t>>> ProposeForRows(
    const BackendView& view, absl::Span<const float* const> rows, size_t count,
    int checks, const ProposalWeights* weights, size_t plain_count = 0,
    std::vector<size_t>* plain_out = nullptr) {
  std::optional<std::vector<size_t>> candidates;
  auto append = [](std::vector<size_t>& to, const std::vector<size_t>& from) {
    to.insert(to.end(), from.begin(), from.end());
  };
  for (const float* q : rows) {
    std::optional<std::vector<size_t>> proposed;
    if (weights != nullptr) {
      absl::StatusOr<std::optional<WeightedProposals>> both =
          view.ProposeWeighted(q, count, checks, *weights, plain_count);
      if (!both.ok()) return both.status();
      if (!both->has_value()) return std::nullopt;
      if (plain_out != nullptr) append(*plain_out, (*both)->plain);
      proposed = std::move((*both)->weighted);
    } else {
      absl::StatusOr<std::optional<std::vector<size_t>>> plain =
          view.Propose(q, count, checks);
      if (!plain.ok()) return plain.status();
      if (!plain->has_value()) return std::nullopt;
      proposed = **std::move(plain);
    }
    if (!candidates) {
      candidates = *std::move(proposed);
    } else {
      append(*candidates, *proposed);
    }
  }
  return candidates;
}

// Candidates for `posed`: a keyed backend proposes once per query row for
// all its poses, any other once per posed row.
absl::StatusOr<std::optional<std::vector<size_t>>> ProposeFor(
    const BackendView& view, const PosedQuery& posed,
    absl::Span<const float* const> query_rows, size_t count, int checks,
    const ProposalWeights* weights = nullptr, size_t plain_count = 0,
    std::vector<size_t>* plain_out = nullptr) {
  return ProposeForRows(view, view.keyed() ? query_rows : posed.poses(), count,
                        checks, weights, plain_count, plain_out);
}

// Candidates as PosesTopK takes them: null for every row.
const std::vector<size_t>* Among(
    const std::optional<std::vector<size_t>>& candidates) {
  return candidates ? &*candidates : nullptr;
}

// Runs `rank` with the stored rows' keys under `group` (the backend's copy,
// or computed from the row), or with none when there is no group.
template <typename RankFn>
std::vector<ScoredRow> WithRowKeys(const BackendView& view,
                                   const PoseGroup* group, RankFn rank) {
  if (group == nullptr) return rank(nullptr);
  // Rows read for their keys; `scratch` holds the key. Callers may ask from
  // two threads at once (SpareThreads::Split), so each has its row buffer.
  auto key_of = [&](size_t row, float* scratch) -> const float* {
    if (view.keyed()) return view.key(row);
    thread_local std::vector<float> row_scratch;
    row_scratch.resize(group->dim());
    group->Key(view.rows().row(row, row_scratch.data()), scratch);
    return scratch;
  };
  const RowKeys keys(key_of);
  return rank(&keys);
}

// One search as every ranking sees it.
struct RankJob {
  const RankInputs& in;
  const RankQuery& query;
  const SearchOptions& options;
  // The identity's layout and metric, the component, and the global
  // normalisers weighted by `w`.
  ScoreParams params;
  size_t k;
  double w;  // the local weight, 0.5 for a one-component record
  // One row compared as it is ranks by rank.h's kernels (bit for bit what
  // PosesTopK gives it, and faster).
  bool one_row;
  // options.only_ids; null: every row.
  const absl::flat_hash_set<std::string>* only;
  // The rows `only` allows, ascending, made when first needed (a filtered
  // search through the pre-filter only tests its candidates).
  mutable std::optional<std::vector<size_t>> allowed_rows;

  bool filtered() const { return only != nullptr; }
  const std::vector<size_t>& Allowed() const {
    if (!allowed_rows) {
      // Marked, then gathered in order: no sort.
      std::vector<uint8_t> marked(rows().size(), 0);
      size_t count = 0;
      for (const std::string& id : *only) {
        if (std::optional<size_t> row = in.view.FindId(id)) {
          count += marked[*row] == 0;
          marked[*row] = 1;
        }
      }
      std::vector<size_t> rows_of;
      rows_of.reserve(count);
      for (size_t r = 0; r < marked.size(); ++r) {
        if (marked[r]) rows_of.push_back(r);
      }
      allowed_rows = std::move(rows_of);
    }
    return *allowed_rows;
  }
  // Whether an exact scan of one row's query is cheaper tested row by row
  // than through Allowed(): turning an id into a row costs about what
  // scoring a row does, so past half of the set, score every row and test
  // only those that would enter the top k (ExhaustiveTopKWhere).
  bool MostRowsAllowed() const { return 2 * only->size() >= rows().size(); }
  // The proposals a filtered search asks for (Candidates).
  size_t FilteredCount() const {
    const size_t n = rows().size();
    const size_t m = std::max<size_t>(1, only->size());  // matching, at most
    return std::min(n, CandidateCount() * n / m);
  }
  // Whether the filtered set is ranked whole rather than proposed for
  // (Candidates).
  bool RankedWhole() const {
    const size_t m = std::max<size_t>(1, only->size());
    return options.exact || options.component != Component::kHybrid ||
           m <= 4 * CandidateCount() || m <= FilteredCount();
  }
  // Every row, or the allowed ones.
  const std::vector<size_t>* AllOrAllowed() const {
    return filtered() ? &Allowed() : nullptr;
  }

  const RowSet& rows() const { return in.view.rows(); }
  PosedQuery Posed(const ScoreParams& p) const {
    return PosedQuery(in.group, query.rows, p);
  }
  // The k best of `among` (every row when null) by the posed query.
  std::vector<ScoredRow> PosesTop(const PosedQuery& posed,
                                  const std::vector<size_t>* among) const {
    return WithRowKeys(in.view, in.group, [&](const RowKeys* keys) {
      return PosesTopK(posed, rows(), among, k, keys);
    });
  }
  // The pre-filter's candidates for the hybrid component unless `exact`,
  // with `checks` (0: the source's own), weighted by `weights` unless null;
  // nullopt: every row. Not restricted to `allowed`.
  // With weights and `plain_out`, the same searches' `plain_count` plain
  // nearest too.
  absl::StatusOr<std::optional<std::vector<size_t>>> AllCandidates(
      const PosedQuery& posed, size_t count, int checks,
      const ProposalWeights* weights = nullptr, size_t plain_count = 0,
      std::vector<size_t>* plain_out = nullptr) const {
    if (options.exact || options.component != Component::kHybrid) {
      return std::nullopt;
    }
    return ProposeFor(in.view, posed, query.rows, count, checks, weights,
                      plain_count, plain_out);
  }
  // k * candidate_factor; contextual ranking proposes for k + context_k
  // instead: the query's own radius needs its context_k nearest, and
  // dividing by the items' radii lifts some from beyond the plain top k.
  size_t CandidateCount() const {
    const size_t wanted =
        k +
        (options.context_k > 0 ? static_cast<size_t>(options.context_k) : 0);
    return wanted * static_cast<size_t>(options.candidate_factor);
  }
  // The rows to rank: AllCandidates, within the filter when there is one.
  // The rarer the matching items, the more are proposed (k * factor times
  // the set's rarity), so that about as many of them come back as without a
  // filter; a set no larger than that many proposals (so cheaper to scan
  // than to propose for), or a proposal with fewer than k matches, is
  // ranked whole.
  // Unfiltered, with weights and `plain_out`: also the same searches'
  // `plain_count` plain nearest (AllCandidates).
  absl::StatusOr<std::optional<std::vector<size_t>>> Candidates(
      const PosedQuery& posed, const ProposalWeights* weights = nullptr,
      size_t plain_count = 0, std::vector<size_t>* plain_out = nullptr) const {
    if (!filtered()) {
      return AllCandidates(posed, CandidateCount(), options.checks, weights,
                           plain_count, plain_out);
    }
    if (RankedWhole()) return Allowed();
    absl::StatusOr<std::optional<std::vector<size_t>>> proposed =
        AllCandidates(posed, FilteredCount(), options.checks, weights);
    if (!proposed.ok()) return proposed.status();
    if (!proposed->has_value()) return Allowed();
    std::vector<size_t> matching;
    for (size_t row : **proposed) {
      if (only->contains(rows().id(row))) matching.push_back(row);
    }
    if (matching.size() < k) return Allowed();
    return matching;
  }
};

using Ranker = absl::StatusOr<std::vector<SearchResult>> (*)(const RankJob&);

// Per-query normalisation: M_c is the maximum of d_c over every pose and
// row, so every row is scored.
absl::StatusOr<std::vector<SearchResult>> RankPerQuery(const RankJob& job) {
  if (job.one_row && job.w == 0.5 && !job.filtered()) {
    const float* q = job.query.rows[0];
    return ToResults(q, job.rows(), job.params,
                     ExhaustivePerQueryTopK(q, job.rows(), job.params, job.k));
  }
  ScoreParams p = job.params;
  p.m = WeightedNormalisers(PosesMaxima(job.Posed(p), job.rows()), job.w);
  const PosedQuery posed = job.Posed(p);
  return PosesToResults(posed, job.rows(),
                        job.PosesTop(posed, job.AllOrAllowed()));
}

// The plain exact hybrid (or one-component) distance over the candidates.
absl::StatusOr<std::vector<SearchResult>> RankPlain(const RankJob& job) {
  const PosedQuery posed = job.Posed(job.params);
  if (job.one_row && job.filtered() && job.RankedWhole()) {
    // The filtered exact scan, never slower than the unfiltered one: over
    // the allowed rows, or over every row testing the filter late.
    const float* q = job.query.rows[0];
    const RowSet& rows = job.rows();
    std::vector<ScoredRow> ranked =
        job.MostRowsAllowed()
            ? ExhaustiveTopKWhere(
                  q, rows, job.params, job.k,
                  [&](size_t row) { return job.only->contains(rows.id(row)); })
            : ScanRowsTopK(q, rows, job.Allowed(), job.params, job.k);
    return ToResults(q, rows, job.params, ranked);
  }
  absl::StatusOr<std::optional<std::vector<size_t>>> candidates =
      job.Candidates(posed);
  if (!candidates.ok()) return candidates.status();
  if (job.one_row) {
    const float* q = job.query.rows[0];
    std::vector<ScoredRow> ranked =
        candidates->has_value()
            ? RerankTopK(q, job.rows(), **std::move(candidates), job.params,
                         job.k)
            : ExhaustiveTopK(q, job.rows(), job.params, job.k);
    return ToResults(q, job.rows(), job.params, ranked);
  }
  return PosesToResults(posed, job.rows(),
                        job.PosesTop(posed, Among(*candidates)));
}

// Contextual ranking (search/context.h): the query's radius is the mean of
// its k nearest distances (one more: search by id leaves the query itself
// out); then every candidate's distance is divided by the context scale.
// The candidates are proposed with each item's distance divided by the
// square root of its radius (RankInputs::context_weights): the order sought,
// up to the query's radius, a constant of the query.
absl::StatusOr<std::vector<SearchResult>> RankContextual(const RankJob& job) {
  const BackendView& view = job.in.view;
  const RowSet& rows = job.rows();
  const PosedQuery posed = job.Posed(job.params);
  const ContextKey key{static_cast<size_t>(job.options.context_k), job.w};
  const NeighbourSearch& near_search = job.in.context_search;
  std::vector<ScoredRow> ranked;
  absl::Status failed;
  absl::Status used =
      job.in.with_context(key, job.params.m, [&](const ContextTable& radii) {
        // An exact ranking proposes nothing, so it needs no weights.
        const std::shared_ptr<const ProposalWeights> weights =
            job.options.exact ? nullptr : job.in.context_weights(radii);
        // Without a filter, the weighted search's plain nearest give the
        // query's radius; with one, or without weights, a search as a
        // stored item's radius has (the query's neighbourhood is the whole
        // set's, filter or not).
        const size_t near_count =
            (key.k + 1) * static_cast<size_t>(near_search.candidate_factor);
        const bool near_from_candidates = weights != nullptr && !job.filtered();
        std::vector<size_t> near_rows;
        absl::StatusOr<std::optional<std::vector<size_t>>> candidates =
            job.Candidates(posed, weights.get(),
                           near_from_candidates ? near_count : 0,
                           near_from_candidates ? &near_rows : nullptr);
        if (!candidates.ok()) {
          failed = candidates.status();
          return;
        }
        absl::StatusOr<std::optional<std::vector<size_t>>> neighbours =
            std::optional<std::vector<size_t>>();
        if (near_from_candidates) {
          if (candidates->has_value()) neighbours = std::move(near_rows);
        } else {
          neighbours = job.AllCandidates(posed, near_count, near_search.checks);
        }
        if (!neighbours.ok()) {
          failed = neighbours.status();
          return;
        }
        const std::vector<size_t>* among = Among(*candidates);
        const std::vector<size_t>* near_among = Among(*neighbours);
        // Both every row (an exact ranking, or no source): one set of bounds.
        const bool every_row = among == nullptr && near_among == nullptr;
        ranked = WithRowKeys(view, job.in.group, [&](const RowKeys* keys) {
          std::optional<std::vector<ScoredRow>> bounds, near_bounds;
          if (keys != nullptr) {
            bounds = PoseLowerBounds(posed, rows, among, *keys);
            if (!every_row) {
              near_bounds = PoseLowerBounds(posed, rows, near_among, *keys);
            }
          }
          // Rows both rankings score are scored once.
          KnownScores scores;
          auto top = [&](const std::vector<size_t>* set,
                         const std::optional<std::vector<ScoredRow>>& b,
                         size_t n, absl::FunctionRef<double(size_t)> divisor) {
            return b ? PrunedPosesTopK(posed, rows, *b, n, divisor, &scores)
                     : PosesTopK(posed, rows, set, n, nullptr, divisor);
          };
          const double query_radius = NeighbourhoodRadius(
              top(near_among, every_row ? bounds : near_bounds, key.k + 1,
                  [](size_t) { return 1.0; }),
              key.k, job.query.self_row);
          return top(among, bounds, job.k, [&](size_t row) {
            auto it = radii.by_id.find(rows.id(row));
            // Written since the radii were computed: its own, or 1 (no
            // rescaling) if the backend cannot propose for it now.
            const double radius =
                it != radii.by_id.end()
                    ? it->second.radius
                    : StoredNeighbourhood(view, job.in.group, row, key.k,
                                          job.params.m, near_search)
                          .value_or(Neighbourhood{})
                          .radius;
            return ContextDivisor(query_radius, radius);
          });
        });
      });
  if (!used.ok()) return used;
  if (!failed.ok()) return failed;
  return PosesToResults(posed, rows, ranked);
}

Ranker RankerFor(const SearchOptions& o) {
  if (o.normalisation == Normalisation::kPerQuery) return RankPerQuery;
  return o.context_k > 0 ? RankContextual : RankPlain;
}

}  // namespace

absl::StatusOr<std::vector<SearchResult>> Rank(const RankInputs& in,
                                               const RankQuery& query,
                                               const SearchOptions& options) {
  const DescriptorIdentity& identity = *in.view.identity();
  if (identity.l_size == 0 && options.component == Component::kLocal) {
    return absl::InvalidArgumentError(absl::StrCat(
        "the index holds one-component descriptors (", identity.ToString(),
        "): there is no local component; use the hybrid or global one"));
  }
  // A one-component record has no local share to weigh: its hybrid distance
  // is d_g / M_g whatever weight_local says.
  const double w = identity.l_size == 0 ? 0.5 : options.weight_local;
  const RankJob job{in,
                    query,
                    options,
                    ScoreParams{identity.g_size, identity.l_size,
                                identity.metric, options.component,
                                WeightedNormalisers(in.view.normalisers(), w)},
                    static_cast<size_t>(options.k),
                    w,
                    in.group == nullptr && query.rows.size() == 1,
                    options.only_ids.get(),
                    std::nullopt};
  return RankerFor(options)(job);
}

namespace {

// The posed query of stored-layout row `row` under `m` (hybrid component).
PosedQuery PosedRow(const BackendView& view, const PoseGroup* group,
                    const float* const* row, const Normalisers& m) {
  const DescriptorIdentity& identity = *view.identity();
  return PosedQuery(group, absl::MakeConstSpan(row, 1),
                    ScoreParams{identity.g_size, identity.l_size,
                                identity.metric, Component::kHybrid, m});
}

}  // namespace

absl::StatusOr<Neighbourhood> StoredNeighbourhood(
    const BackendView& view, const PoseGroup* group, size_t row, size_t k,
    const Normalisers& m, NeighbourSearch effort,
    std::vector<size_t>* nearest_rows) {
  const RowSet& rows = view.rows();
  const std::vector<float> query =
      RowCopy(rows, row, view.identity()->g_size + view.identity()->l_size);
  const float* q = query.data();
  const PosedQuery posed = PosedRow(view, group, &q, m);
  const size_t count = k + 1;  // the row itself is among its nearest
  absl::StatusOr<std::optional<std::vector<size_t>>> candidates = ProposeFor(
      view, posed, absl::MakeConstSpan(&q, 1),
      count * static_cast<size_t>(effort.candidate_factor), effort.checks);
  if (!candidates.ok()) return candidates.status();
  const std::vector<ScoredRow> near =
      WithRowKeys(view, group, [&](const RowKeys* keys) {
        return PosesTopK(posed, rows, Among(*candidates), count, keys);
      });
  if (nearest_rows != nullptr) {
    nearest_rows->clear();
    for (const ScoredRow& s : near) {
      if (s.row != row) nearest_rows->push_back(s.row);
    }
  }
  return NeighbourhoodOf(near, k, row);
}

absl::Status ForEachNearRow(const BackendView& view, const PoseGroup* group,
                            const float* row, size_t k, const Normalisers& m,
                            NeighbourSearch effort,
                            absl::FunctionRef<double(size_t)> bound,
                            absl::FunctionRef<void(size_t, double)> found) {
  const RowSet& rows = view.rows();
  const PosedQuery posed = PosedRow(view, group, &row, m);
  absl::StatusOr<std::optional<std::vector<size_t>>> candidates = ProposeFor(
      view, posed, absl::MakeConstSpan(&row, 1),
      (k + 1) * static_cast<size_t>(effort.candidate_factor), effort.checks);
  if (!candidates.ok()) return candidates.status();
  std::vector<float> scratch(posed.dim());
  auto visit = [&](size_t r) {
    const double b = bound(r);
    const double score = posed.Score(rows.row(r, scratch.data()), b);
    if (score <= b) found(r, score);
  };
  if (!candidates->has_value()) {
    for (size_t r = 0; r < rows.size(); ++r) visit(r);
    return absl::OkStatus();
  }
  std::vector<size_t>& among = **candidates;
  std::sort(among.begin(), among.end());
  among.erase(std::unique(among.begin(), among.end()), among.end());
  for (size_t r : among) visit(r);
  return absl::OkStatus();
}

}  // namespace radish::index
