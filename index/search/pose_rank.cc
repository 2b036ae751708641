#include "index/search/pose_rank.h"

#include <algorithm>

#include "index/search/spare_threads.h"

namespace radish::index {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// Partial sums and key distances are rounded differently from the exact
// kernel; bounds are loosened by this much so that rounding never prunes a
// row or pose that ranks.
constexpr double kSlack = 1e-4;
// Candidates whose rows are fetched ahead of the one a lower bound reads.
constexpr size_t kBoundsAhead = 4;

}  // namespace

PosedQuery::PosedQuery(const PoseGroup* group,
                       absl::Span<const float* const> queries,
                       const ScoreParams& params)
    : group_(group), params_(params), query_count_(queries.size()) {
  auto per_value = [](double scale, size_t size) {
    return size == 0 ? 0.0 : scale / static_cast<double>(size);
  };
  switch (params.component) {
    case Component::kHybrid:
      w_g_ = per_value(InverseOrZero(params.m.m_g), params.g_size);
      w_l_ = per_value(InverseOrZero(params.m.m_l), params.l_size);
      break;
    case Component::kGlobal:
      w_g_ = per_value(1, params.g_size);
      break;
    case Component::kLocal:
      w_l_ = per_value(1, params.l_size);
      break;
  }
  if (group_ == nullptr) {
    poses_.assign(queries.begin(), queries.end());
    return;
  }
  group_->Expand(queries, posed_storage_, poses_);
  key_storage_.resize(queries.size() * dim());
  for (size_t i = 0; i < queries.size(); ++i) {
    group_->Key(queries[i], key_storage_.data() + i * dim());
  }
}

double PosedQuery::Score(const float* row, double bound) const {
  if (group_ == nullptr || params_.metric != DistanceMetric::kMeanL1) {
    double best = kInfinity;
    for (const float* pose : poses_) {
      best = std::min(best, ScoreRow(params_, pose, row));
    }
    return best;
  }
  // Mean L1 is a weighted sum of |differences|: the coordinates no pose
  // moves are summed once per query row, then each pose adds its moving
  // runs until the sum passes the best pose so far or `bound`. A pose that
  // gets through is scored by the exact kernel, so the result is bit for
  // bit the plain minimum.
  const size_t per_query = group_->size();
  double best = kInfinity;
  for (size_t qi = 0; qi < query_count_; ++qi) {
    const float* any_pose = poses_[qi * per_query];
    double fixed = 0;
    for (const PoseGroup::Run& run : group_->fixed()) {
      const double w = run.local ? w_l_ : w_g_;
      if (w != 0) {
        fixed += w * L1Sum(any_pose + run.begin, row + run.begin, run.size);
      }
    }
    for (size_t p = 0; p < per_query; ++p) {
      const size_t pose = qi * per_query + p;
      const double limit = std::min(best, bound) * (1 + kSlack);
      if (limit < kInfinity) {
        double partial = fixed;
        bool over = partial > limit;
        for (const PoseGroup::Run& run : group_->moving()) {
          if (over) break;
          const double w = run.local ? w_l_ : w_g_;
          if (w == 0) continue;
          partial +=
              w * L1Sum(poses_[pose] + run.begin, row + run.begin, run.size);
          over = partial > limit;
        }
        if (over) continue;
      }
      best = std::min(best, ScoreRow(params_, poses_[pose], row));
    }
  }
  return best;
}

size_t PosedQuery::BestPose(const float* row) const {
  size_t best_pose = 0;
  double best = kInfinity;
  for (size_t p = 0; p < poses_.size(); ++p) {
    const double score = ScoreRow(params_, poses_[p], row);
    if (p == 0 || score < best) {
      best = score;
      best_pose = p;
    }
  }
  return best_pose;
}

double PosedQuery::LowerBound(const float* key) const {
  double bound = kInfinity;
  for (size_t qi = 0; qi < query_count_; ++qi) {
    bound = std::min(bound,
                     ScoreRow(params_, key_storage_.data() + qi * dim(), key));
  }
  return bound;
}

namespace {

// The distinct rows of `candidates`, ascending; every row when null.
std::vector<size_t> DistinctRows(const std::vector<size_t>* candidates,
                                 const RowSet& rows) {
  std::vector<size_t> out;
  if (candidates == nullptr) {
    out.resize(rows.size());
    for (size_t r = 0; r < out.size(); ++r) out[r] = r;
    return out;
  }
  out = *candidates;
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace

std::vector<ScoredRow> PoseLowerBounds(const PosedQuery& q, const RowSet& rows,
                                       const std::vector<size_t>* candidates,
                                       const RowKeys& keys) {
  const std::vector<size_t> distinct = DistinctRows(candidates, rows);
  std::vector<ScoredRow> out(distinct.size());
  // A bound reads one key and computes little: fetch well ahead. Candidates
  // go in two halves when a spare thread is lent (SpareThreads::Split).
  const size_t ahead = candidates != nullptr ? kBoundsAhead : 0;
  auto part = [&](size_t begin, size_t end) {
    std::vector<float> scratch(q.dim());
    size_t i = begin;
    VisitPrefetched(rows,
                    absl::MakeConstSpan(distinct).subspan(begin, end - begin),
                    ahead, [&](size_t r) {
                      out[i++] = {q.LowerBound(keys(r, scratch.data())), r};
                    });
  };
  if (candidates == nullptr) {
    part(0, distinct.size());  // every row, in order: one core's stream
  } else {
    SpareThreads::Split(distinct.size(), part);
  }
  return out;
}

std::vector<ScoredRow> PrunedPosesTopK(
    const PosedQuery& q, const RowSet& rows, std::vector<ScoredRow> bounds,
    size_t k, absl::FunctionRef<double(size_t)> divisor, KnownScores* scores) {
  if (k == 0) return {};
  struct Bound {
    double bound;
    size_t row;
    double divisor;
  };
  TopK top(k, rows);
  // The divisors (a lookup each, scattered) in two halves when a spare
  // thread is lent.
  std::vector<double> divisors(bounds.size());
  SpareThreads::Split(bounds.size(), [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) divisors[i] = divisor(bounds[i].row);
  });
  std::vector<Bound> order;
  order.reserve(bounds.size());
  for (size_t i = 0; i < bounds.size(); ++i) {
    const ScoredRow& b = bounds[i];
    const double d = divisors[i];
    double bound = b.score;
    if (scores != nullptr) {
      if (auto it = scores->find(b.row); it != scores->end()) {
        if (it->second.exact) {
          top.Push(it->second.value / d, b.row);
          continue;
        }
        bound = std::max(bound, it->second.value);
      }
    }
    order.push_back({bound / d, b.row, d});
  }
  std::sort(order.begin(), order.end(), [](const Bound& a, const Bound& b) {
    return a.bound < b.bound || (a.bound == b.bound && a.row < b.row);
  });
  std::vector<float> scratch(q.dim());
  for (size_t i = 0; i < order.size(); ++i) {
    const Bound& b = order[i];
    // Scoring a row over the poses takes a while: one row ahead suffices.
    if (i + 1 < order.size()) rows.Prefetch(order[i + 1].row);
    double bound = kInfinity;
    if (top.full()) {
      const double worst = top.worst_score();
      if (b.bound > worst * (1 + kSlack)) break;  // so are all after it
      bound = worst * b.divisor * (1 + kSlack);
    }
    const double score = q.Score(rows.row(b.row, scratch.data()), bound);
    // Score is exact up to `bound`; above it, only "above bound" is known.
    if (scores != nullptr) {
      (*scores)[b.row] =
          score <= bound ? KnownScore{score, true} : KnownScore{bound, false};
    }
    top.Push(score / b.divisor, b.row);
  }
  return top.Take();
}

std::vector<ScoredRow> PosesTopK(const PosedQuery& q, const RowSet& rows,
                                 const std::vector<size_t>* candidates,
                                 size_t k, const RowKeys* keys,
                                 absl::FunctionRef<double(size_t)> divisor) {
  if (k == 0) return {};
  if (keys != nullptr && q.bounded()) {
    return PrunedPosesTopK(q, rows, PoseLowerBounds(q, rows, candidates, *keys),
                           k, divisor);
  }
  TopK top(k, rows);
  std::vector<float> scratch(q.dim());
  VisitPrefetched(rows, DistinctRows(candidates, rows),
                  candidates != nullptr ? 1 : 0, [&](size_t r) {
                    top.Push(q.Score(rows.row(r, scratch.data())) / divisor(r),
                             r);
                  });
  return top.Take();
}

Normalisers PosesMaxima(const PosedQuery& q, const RowSet& rows) {
  // Two passes (maxima, then scores) keep memory O(1) per row whatever the
  // number of poses. Rows outside, so that each is read once.
  Normalisers maxima{0, 0};
  const ScoreParams& p = q.params();
  std::vector<float> scratch(q.dim());
  for (size_t r = 0; r < rows.size(); ++r) {
    const float* row = rows.row(r, scratch.data());
    for (const float* pose : q.poses()) {
      const ComponentDistances d =
          RowDistances(pose, row, p.g_size, p.l_size, p.metric);
      maxima.m_g = std::max(maxima.m_g, d.d_g);
      maxima.m_l = std::max(maxima.m_l, d.d_l);
    }
  }
  return maxima;
}

std::vector<SearchResult> PosesToResults(const PosedQuery& q,
                                         const RowSet& rows,
                                         absl::Span<const ScoredRow> ranked) {
  std::vector<SearchResult> out;
  out.reserve(ranked.size());
  const ScoreParams& p = q.params();
  std::vector<float> scratch(q.dim());
  for (const ScoredRow& s : ranked) {
    const float* row = rows.row(s.row, scratch.data());
    const ComponentDistances d = RowDistances(q.poses()[q.BestPose(row)], row,
                                              p.g_size, p.l_size, p.metric);
    out.push_back({std::string(rows.id(s.row)), s.score, d.d_g, d.d_l});
  }
  return out;
}

}  // namespace radish::index
