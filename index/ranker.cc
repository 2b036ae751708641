#include "index/ranker.h"

#include <string>

#include "absl/strings/str_cat.h"
#include "index/search/pose_rank.h"
#include "index/search/rank.h"
#include "index/search/weighting.h"

namespace radish::index {
namespace {

// The three rankings; Rank() picks one from the options.
enum class Ranking { kPerQuery, kContextual, kPlain };

Ranking RankingOf(const SearchOptions& o) {
  if (o.normalisation == Normalisation::kPerQuery) return Ranking::kPerQuery;
  return o.context_k > 0 ? Ranking::kContextual : Ranking::kPlain;
}

// The union of every row's proposal of `count` items (duplicates kept);
// nullopt when the backend has no candidate source, so everything is
// scanned.
absl::StatusOr<std::optional<std::vector<size_t>>> ProposeForRows(
    const BackendView& view, absl::Span<const float* const> rows, size_t count,
    int checks) {
  std::optional<std::vector<size_t>> candidates;
  for (const float* q : rows) {
    absl::StatusOr<std::optional<std::vector<size_t>>> proposed =
        view.Propose(q, count, checks);
    if (!proposed.ok()) return proposed.status();
    if (!proposed->has_value()) return std::nullopt;
    if (!candidates) {
      candidates = **std::move(proposed);
    } else {
      candidates->insert(candidates->end(), (*proposed)->begin(),
                         (*proposed)->end());
    }
  }
  return candidates;
}

// Candidates for `posed`: a keyed backend proposes once per query row for
// all its poses, any other once per posed row.
absl::StatusOr<std::optional<std::vector<size_t>>> ProposeFor(
    const BackendView& view, const PosedQuery& posed,
    absl::Span<const float* const> query_rows, size_t count, int checks) {
  return ProposeForRows(view, view.keyed() ? query_rows : posed.poses(), count,
                        checks);
}

// Runs `rank` with the stored rows' keys under `group` (the backend's copy,
// or computed from the row), or with none when there is no group.
template <typename RankFn>
std::vector<ScoredRow> WithRowKeys(const BackendView& view,
                                   const PoseGroup* group, RankFn rank) {
  if (group == nullptr) return rank(nullptr);
  auto key_of = [&](size_t row, float* scratch) -> const float* {
    if (view.keyed()) return view.key(row);
    group->Key(view.rows().row(row), scratch);
    return scratch;
  };
  const RowKeys keys(key_of);
  return rank(&keys);
}

}  // namespace

absl::StatusOr<std::vector<SearchResult>> Rank(const RankInputs& in,
                                               const RankQuery& query,
                                               const SearchOptions& options) {
  const BackendView& view = in.view;
  const DescriptorIdentity& identity = *view.identity();
  const size_t g = identity.g_size, l = identity.l_size;
  const DistanceMetric metric = identity.metric;
  const size_t k = static_cast<size_t>(options.k);
  const RowSet& rows = view.rows();
  if (l == 0 && options.component == Component::kLocal) {
    return absl::InvalidArgumentError(absl::StrCat(
        "the index holds one-component descriptors (", identity.ToString(),
        "): there is no local component; use the hybrid or global one"));
  }
  // A one-component record has no local share to weigh: its hybrid distance
  // is d_g / M_g whatever weight_local says.
  const double w = l == 0 ? 0.5 : options.weight_local;
  // One row compared as it is ranks by rank.h's kernels (bit for bit what
  // PosesTopK gives it, and faster).
  const bool one_row = in.group == nullptr && query.rows.size() == 1;
  const Ranking ranking = RankingOf(options);

  if (ranking == Ranking::kPerQuery) {
    const ScoreParams p{g, l, metric, options.component, {}};
    if (one_row && w == 0.5) {
      const std::vector<ScoredRow> ranked =
          ExhaustivePerQueryTopK(query.rows[0], rows, p, k);
      return ToResults(query.rows[0], rows, p, ranked);
    }
    const Normalisers used =
        PosesMaxima(PosedQuery(in.group, query.rows, p), rows);
    const PosedQuery posed(
        in.group, query.rows,
        {g, l, metric, options.component, WeightedNormalisers(used, w)});
    return PosesToResults(posed, rows,
                          WithRowKeys(view, in.group, [&](const RowKeys* keys) {
                            return PosesTopK(posed, rows, nullptr, k, keys);
                          }));
  }

  const Normalisers m = WeightedNormalisers(view.normalisers(), w);
  const ScoreParams params{g, l, metric, options.component, m};
  const PosedQuery posed(in.group, query.rows, params);
  std::optional<std::vector<size_t>> candidates;
  if (!options.exact && options.component == Component::kHybrid) {
    absl::StatusOr<std::optional<std::vector<size_t>>> proposed = ProposeFor(
        view, posed, query.rows,
        k * static_cast<size_t>(options.candidate_factor), options.checks);
    if (!proposed.ok()) return proposed.status();
    candidates = *std::move(proposed);
  }
  const std::vector<size_t>* among = candidates ? &*candidates : nullptr;

  if (ranking == Ranking::kContextual) {
    // The query's radius is the mean of its nearest candidates' distances
    // (one more: search by id leaves the query itself out); then every
    // candidate's distance is divided by the context scale.
    const ContextKey key{static_cast<size_t>(options.context_k), w};
    absl::StatusOr<std::shared_ptr<const ContextRadii>> radii =
        in.context_radii(key, m);
    if (!radii.ok()) return radii.status();
    return PosesToResults(
        posed, rows, WithRowKeys(view, in.group, [&](const RowKeys* keys) {
          // The candidates' bounds serve both rankings below.
          std::optional<std::vector<ScoredRow>> bounds;
          if (keys != nullptr) {
            bounds = PoseLowerBounds(posed, rows, among, *keys);
          }
          auto top = [&](size_t n, absl::FunctionRef<double(size_t)> divisor) {
            return bounds ? PrunedPosesTopK(posed, rows, *bounds, n, divisor)
                          : PosesTopK(posed, rows, among, n, nullptr, divisor);
          };
          const double query_radius =
              NeighbourhoodRadius(top(key.k + 1, [](size_t) { return 1.0; }),
                                  key.k, query.self_row);
          return top(k, [&](size_t row) {
            auto it = (*radii)->by_id.find(rows.id(row));
            // Written since the radii were computed: its own, or 1 (no
            // rescaling) if the backend cannot propose for it now.
            const double radius =
                it != (*radii)->by_id.end()
                    ? it->second
                    : ContextRadiusOf(view, in.group, row, key.k, m)
                          .value_or(1.0);
            return ContextDivisor(query_radius, radius);
          });
        }));
  }

  if (one_row) {
    const float* q = query.rows[0];
    std::vector<ScoredRow> ranked =
        candidates ? RerankTopK(q, rows, *std::move(candidates), params, k)
                   : ExhaustiveTopK(q, rows, params, k);
    return ToResults(q, rows, params, ranked);
  }
  return PosesToResults(posed, rows,
                        WithRowKeys(view, in.group, [&](const RowKeys* keys) {
                          return PosesTopK(posed, rows, among, k, keys);
                        }));
}

absl::StatusOr<double> ContextRadiusOf(const BackendView& view,
                                       const PoseGroup* group, size_t row,
                                       size_t k, const Normalisers& m) {
  const RowSet& rows = view.rows();
  const DescriptorIdentity& identity = *view.identity();
  const float* q = rows.row(row);
  const absl::Span<const float* const> query_rows = absl::MakeConstSpan(&q, 1);
  const PosedQuery posed(group, query_rows,
                         {identity.g_size, identity.l_size, identity.metric,
                          Component::kHybrid, m});
  const size_t count = k + 1;  // the row itself is among its nearest
  absl::StatusOr<std::optional<std::vector<size_t>>> candidates = ProposeFor(
      view, posed, query_rows,
      count * static_cast<size_t>(SearchOptions{}.candidate_factor), 0);
  if (!candidates.ok()) return candidates.status();
  const std::vector<ScoredRow> near =
      WithRowKeys(view, group, [&](const RowKeys* keys) {
        return PosesTopK(posed, rows,
                         candidates->has_value() ? &**candidates : nullptr,
                         count, keys);
      });
  return NeighbourhoodRadius(near, k, row);
}

}  // namespace radish::index
