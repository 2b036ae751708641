#include "clients/radish/eval/metrics.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>
#include <utility>

#include "absl/container/flat_hash_map.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"

namespace radish::eval {
namespace {

void AddScores(const Scores& s, Scores& sum) {
  sum.nn += s.nn;
  sum.ft += s.ft;
  sum.st += s.st;
  sum.e += s.e;
  sum.dcg += s.dcg;
  sum.ap += s.ap;
  for (int l = 0; l < kRecallLevels; ++l) sum.pr[l] += s.pr[l];
}

void DivideScores(int n, Scores& s) {
  for (double* v : {&s.nn, &s.ft, &s.st, &s.e, &s.dcg, &s.ap}) *v /= n;
  for (double& p : s.pr) p /= n;
}

}  // namespace

Scores ScoreRanking(const std::vector<bool>& hits) {
  const int n = static_cast<int>(hits.size());
  const int relevant =
      static_cast<int>(std::count(hits.begin(), hits.end(), true));
  Scores s;
  if (relevant == 0) return s;

  // hits_at[k] = hits among the top k (k = 0..n).
  std::vector<int> hits_at(n + 1, 0);
  for (int i = 0; i < n; ++i) hits_at[i + 1] = hits_at[i] + (hits[i] ? 1 : 0);
  const auto top = [&](int k) { return hits_at[std::min(k, n)]; };

  s.nn = hits[0] ? 1.0 : 0.0;
  s.ft = static_cast<double>(top(relevant)) / relevant;
  s.st = static_cast<double>(top(2 * relevant)) / relevant;

  const int h32 = top(kETopK);
  if (h32 > 0) {
    const double p = static_cast<double>(h32) / kETopK;
    const double r = static_cast<double>(h32) / relevant;
    s.e = 2 * p * r / (p + r);
  }

  double dcg = 0;
  for (int i = 0; i < n; ++i) {
    if (hits[i]) dcg += i == 0 ? 1.0 : 1.0 / std::log2(i + 1.0);
  }
  double ideal = 1;
  for (int j = 2; j <= relevant; ++j)
    ideal += 1.0 / std::log2(static_cast<double>(j));
  s.dcg = dcg / ideal;

  // Precision at each rank with a hit is the only candidate for a maximum
  // (precision falls between hits), and recall there is exact in integers:
  // recall(k) >= level_l  <=>  hits_at[k] · 20 >= (l + 1) · relevant.
  for (int l = 0; l < kRecallLevels; ++l) {
    double best = 0;
    for (int k = 1; k <= n; ++k) {
      if (!hits[k - 1]) continue;
      if (static_cast<long>(hits_at[k]) * kRecallLevels <
          static_cast<long>(l + 1) * relevant) {
        continue;
      }
      best = std::max(best, static_cast<double>(hits_at[k]) / k);
    }
    s.pr[l] = best;
  }
  s.ap = std::accumulate(s.pr.begin(), s.pr.end(), 0.0) / kRecallLevels;
  return s;
}

std::vector<int> RankOthers(const DistanceMatrix& d, int query) {
  std::vector<int> order;
  order.reserve(d.size() - 1);
  for (int j = 0; j < static_cast<int>(d.size()); ++j) {
    if (j != query) order.push_back(j);
  }
  const float* row = d.row(query);
  std::stable_sort(order.begin(), order.end(),
                   [row](int a, int b) { return row[a] < row[b]; });
  return order;
}

absl::StatusOr<Evaluation> Evaluate(const DistanceMatrix& d,
                                    const Classification& cla,
                                    const std::vector<std::string>& models) {
  const int n = static_cast<int>(models.size());
  if (d.size() != models.size()) {
    return absl::InvalidArgumentError(
        absl::StrCat("the matrix is ", d.size(), " × ", d.size(),
                     " but the models list has ", n, " ids"));
  }
  std::vector<int> class_of(n);
  absl::flat_hash_map<int, int> class_size;
  absl::flat_hash_map<absl::string_view, int> seen;
  for (int i = 0; i < n; ++i) {
    if (auto [it, inserted] = seen.emplace(models[i], i); !inserted) {
      return absl::InvalidArgumentError(
          absl::StrCat("model '", models[i], "' is listed twice (positions ",
                       it->second + 1, " and ", i + 1, ")"));
    }
    std::optional<int> c = cla.ClassOf(models[i]);
    if (!c) {
      return absl::InvalidArgumentError(
          absl::StrCat("model '", models[i], "' (position ", i + 1,
                       " of the list) is not in the class file"));
    }
    class_of[i] = *c;
    ++class_size[*c];
  }
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      if (std::isnan(d.at(i, j))) {
        return absl::InvalidArgumentError(
            absl::StrCat("the distance from '", models[i], "' (row ", i,
                         ") to '", models[j], "' (column ", j, ") is NaN"));
      }
    }
  }

  Evaluation ev;
  ev.models = n;
  std::vector<bool> hits(n > 0 ? n - 1 : 0);
  for (int q = 0; q < n; ++q) {
    const int c = class_size[class_of[q]];
    if (c < 2) {
      ++ev.skipped;
      continue;
    }
    const std::vector<int> order = RankOthers(d, q);
    for (size_t r = 0; r < order.size(); ++r)
      hits[r] = class_of[order[r]] == class_of[q];
    QueryResult qr{q, c, ScoreRanking(hits)};
    AddScores(qr.scores, ev.mean);
    ev.per_query.push_back(qr);
  }
  ev.queries = static_cast<int>(ev.per_query.size());
  if (ev.queries == 0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "no query left: every one of the ", n,
        " listed models is alone in its class among the listed models"));
  }
  DivideScores(ev.queries, ev.mean);

  // Per class: sums in class-file order, then means.
  std::vector<ClassResult> by_class(cla.classes().size());
  for (const QueryResult& qr : ev.per_query) {
    ClassResult& c = by_class[class_of[qr.model]];
    c.size = qr.class_size;
    ++c.queries;
    AddScores(qr.scores, c.mean);
  }
  for (size_t k = 0; k < by_class.size(); ++k) {
    ClassResult& c = by_class[k];
    if (c.queries == 0) continue;
    c.name = cla.classes()[k].name;
    DivideScores(c.queries, c.mean);
    ev.per_class.push_back(std::move(c));
  }
  ev.class_of = std::move(class_of);
  return ev;
}

}  // namespace radish::eval
