// Pose ranking (index/search/pose_rank.h): the pruned ranking (keys' lower
// bounds, abandoned poses) returns exactly what scoring every candidate in
// every pose returns, bit for bit, for every component, with candidates
// (duplicates included), divisors and exact ties; Score with a bound keeps
// its contract; rank.h's one-row kernels give what a PosedQuery gives; and
// rankings on several threads at once give what one alone gives.
#include "index/search/pose_rank.h"

#include <chrono>
#include <cmath>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gtest/gtest.h"
#include "index/search/pose_group.h"
#include "index/search/rank.h"
#include "index/search/spare_threads.h"

namespace radish::index {
namespace {

constexpr size_t kG = 6;
constexpr size_t kL = 40;  // 4 views of 10 values, as L's Zernike rows
constexpr size_t kDim = kG + kL;

// G: 3 blocks of 2 cyclically shifted; L: 4 views of 10 values shifted;
// the 12 combinations.
std::vector<Permutation> Poses() {
  std::vector<Permutation> out;
  for (uint32_t a = 0; a < 3; ++a) {
    for (uint32_t b = 0; b < 4; ++b) {
      Permutation p(kDim);
      for (uint32_t i = 0; i < kG; ++i) p[i] = ((i / 2 + a) % 3) * 2 + i % 2;
      for (uint32_t i = 0; i < kL; ++i) {
        p[kG + i] = kG + ((i / 10 + b) % 4) * 10 + i % 10;
      }
      out.push_back(std::move(p));
    }
  }
  return out;
}

class Rows final : public RowSet {
 public:
  Rows(uint64_t seed, size_t n) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> u(0, 1);
    for (size_t i = 0; i < n; ++i) {
      std::vector<float> row(kDim);
      for (float& v : row) v = u(rng);
      // Every 9th a copy of an earlier row: exact ties, broken by id.
      if (i >= 9 && i % 9 == 0) row = rows_[i - 5];
      rows_.push_back(std::move(row));
      ids_.push_back(absl::StrCat("item-", 1000 - i));  // ids not in row order
    }
  }
  size_t size() const override { return rows_.size(); }
  const float* row(size_t i) const { return rows_[i].data(); }
  const float* row(size_t i, float* /*scratch*/) const override {
    return row(i);
  }
  absl::string_view id(size_t i) const override { return ids_[i]; }

 private:
  std::vector<std::vector<float>> rows_;
  std::vector<std::string> ids_;
};

ScoreParams Params(Component c, const Normalisers& m,
                   DistanceMetric metric = DistanceMetric::kMeanL1) {
  return {kG, kL, metric, c, m};
}

void ExpectSame(const std::vector<ScoredRow>& got,
                const std::vector<ScoredRow>& want, const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].row, want[i].row) << what << " rank " << i;
    EXPECT_EQ(got[i].score, want[i].score) << what << " rank " << i;
  }
}

// Each row's key under `group`, as a keyed backend stores them.
std::vector<std::vector<float>> KeysOf(const PoseGroup& group,
                                       const Rows& rows) {
  std::vector<std::vector<float>> keys(rows.size(), std::vector<float>(kDim));
  for (size_t r = 0; r < rows.size(); ++r) {
    group.Key(rows.row(r), keys[r].data());
  }
  return keys;
}

TEST(PoseRankTest, PrunedRankingIsTheFullRankingBitForBit) {
  const auto group = PoseGroup::Create(Poses(), kG, kL);
  ASSERT_TRUE(group.ok()) << group.status();
  const Rows rows(11, 600);
  const std::vector<std::vector<float>> keys = KeysOf(**group, rows);
  auto stored_key = [&](size_t r, float*) -> const float* {
    return keys[r].data();
  };
  auto computed_key = [&](size_t r, float* scratch) -> const float* {
    (*group)->Key(rows.row(r), scratch);
    return scratch;
  };
  const RowKeys stored(stored_key), computed(computed_key);
  std::mt19937_64 rng(13);
  std::vector<size_t> candidates;
  for (int i = 0; i < 300; ++i) candidates.push_back(rng() % rows.size());
  auto divisor = [](size_t r) { return 0.5 + 0.01 * (r % 37); };
  for (Component c :
       {Component::kHybrid, Component::kGlobal, Component::kLocal}) {
    for (size_t qi : {0, 1, 18, 250}) {
      const float* q = rows.row(qi);  // stored rows: ties and zeros too
      const PosedQuery posed(group->get(), absl::MakeConstSpan(&q, 1),
                             Params(c, {0.4, 0.17}));
      ASSERT_EQ(posed.poses().size(), 12u);
      for (size_t k : {1, 10, 45}) {
        const std::string what =
            absl::StrCat(ComponentName(c), " q ", qi, " k ", k);
        ExpectSame(PosesTopK(posed, rows, nullptr, k, &stored),
                   PosesTopK(posed, rows, nullptr, k, nullptr), what);
        ExpectSame(PosesTopK(posed, rows, &candidates, k, &computed),
                   PosesTopK(posed, rows, &candidates, k, nullptr),
                   what + " candidates");
        ExpectSame(PosesTopK(posed, rows, &candidates, k, &stored, divisor),
                   PosesTopK(posed, rows, &candidates, k, nullptr, divisor),
                   what + " divisor");
        // Bounds computed once serve several rankings.
        const std::vector<ScoredRow> bounds =
            PoseLowerBounds(posed, rows, &candidates, stored);
        ExpectSame(PrunedPosesTopK(posed, rows, bounds, k),
                   PosesTopK(posed, rows, &candidates, k, nullptr),
                   what + " bounds once");
        ExpectSame(PrunedPosesTopK(posed, rows, bounds, k, divisor),
                   PosesTopK(posed, rows, &candidates, k, nullptr, divisor),
                   what + " bounds once, divisor");
        // Scores learnt by one ranking serve the next (the radius, then the
        // contextual order), in either order of the two, and are the
        // exact scores or true bounds.
        for (bool plain_first : {true, false}) {
          KnownScores known;
          auto one = [](size_t) { return 1.0; };
          auto first = [&](size_t r) {
            return plain_first ? one(r) : divisor(r);
          };
          auto second = [&](size_t r) {
            return plain_first ? divisor(r) : one(r);
          };
          ExpectSame(PrunedPosesTopK(posed, rows, bounds, 21, first, &known),
                     PosesTopK(posed, rows, &candidates, 21, nullptr, first),
                     what + " known, first");
          ASSERT_FALSE(known.empty()) << what;
          for (const auto& [r, ks] : known) {
            const double exact = posed.Score(rows.row(r));
            if (ks.exact) {
              EXPECT_EQ(ks.value, exact) << what << " row " << r;
            } else {
              EXPECT_GT(exact, ks.value) << what << " row " << r;
            }
          }
          ExpectSame(PrunedPosesTopK(posed, rows, bounds, k, second, &known),
                     PosesTopK(posed, rows, &candidates, k, nullptr, second),
                     what + " known, second");
        }
      }
    }
  }
}

// Rankings share nothing but the rows: many at once rank exactly as one
// alone, and as the unpruned scan.
TEST(PoseRankTest, ManyRankingsAtOnceAreEachTheSameAsAlone) {
  const auto group = PoseGroup::Create(Poses(), kG, kL);
  ASSERT_TRUE(group.ok()) << group.status();
  const Rows rows(23, 2000);
  const std::vector<std::vector<float>> keys = KeysOf(**group, rows);
  auto key_of = [&](size_t r, float*) -> const float* {
    return keys[r].data();
  };
  const RowKeys stored(key_of);
  std::vector<size_t> candidates(800);
  for (size_t i = 0; i < candidates.size(); ++i) candidates[i] = (i * 7) % 2000;
  auto divisor = [](size_t r) { return 0.5 + 0.01 * (r % 37); };
  auto posed_row = [&](size_t qi) {
    const float* q = rows.row(qi);
    return PosedQuery(group->get(), absl::MakeConstSpan(&q, 1),
                      Params(Component::kHybrid, {0.4, 0.17}));
  };
  auto rank = [&](size_t qi) {
    const PosedQuery posed = posed_row(qi);
    return PrunedPosesTopK(posed, rows,
                           PoseLowerBounds(posed, rows, &candidates, stored),
                           10, divisor);
  };
  std::vector<std::vector<ScoredRow>> alone;
  for (size_t qi = 0; qi < 8; ++qi) {
    alone.push_back(rank(qi));
    ExpectSame(
        alone.back(),
        PosesTopK(posed_row(qi), rows, &candidates, 10, nullptr, divisor),
        absl::StrCat("alone, query ", qi));
  }
  std::vector<std::thread> pool;
  std::vector<std::vector<std::vector<ScoredRow>>> loaded(4);
  for (size_t t = 0; t < loaded.size(); ++t) {
    pool.emplace_back([&, t] {
      for (int round = 0; round < 3; ++round) {
        for (size_t qi = 0; qi < alone.size(); ++qi) {
          loaded[t].push_back(rank(qi));
        }
      }
    });
  }
  for (std::thread& t : pool) t.join();
  for (size_t t = 0; t < loaded.size(); ++t) {
    ASSERT_EQ(loaded[t].size(), 3 * alone.size());
    for (size_t i = 0; i < loaded[t].size(); ++i) {
      ExpectSame(loaded[t][i], alone[i % alone.size()],
                 absl::StrCat("searcher ", t, ", query ", i % alone.size()));
    }
  }
}

// With a spare thread lent (SpareThreads::Lease), the bounds and the
// divisors are computed in two halves: the same rankings bit for bit as on
// one thread.
TEST(PoseRankTest, RankingsSplitOverALentThreadAreTheSameBitForBit) {
  const auto group = PoseGroup::Create(Poses(), kG, kL);
  ASSERT_TRUE(group.ok()) << group.status();
  const Rows rows(29, 1500);
  const std::vector<std::vector<float>> keys = KeysOf(**group, rows);
  auto key_of = [&](size_t r, float*) -> const float* {
    return keys[r].data();
  };
  const RowKeys stored(key_of);
  std::vector<size_t> candidates(600);
  for (size_t i = 0; i < candidates.size(); ++i)
    candidates[i] = (i * 11) % 1500;
  auto divisor = [](size_t r) { return 0.7 + 0.02 * (r % 29); };
  struct Ranked {
    std::vector<ScoredRow> bounds, top, top_divided;
  };
  auto rank = [&](size_t qi) {
    const float* q = rows.row(qi);
    const PosedQuery posed(group->get(), absl::MakeConstSpan(&q, 1),
                           Params(Component::kHybrid, {0.3, 0.2}));
    Ranked r;
    r.bounds = PoseLowerBounds(posed, rows, &candidates, stored);
    r.top = PrunedPosesTopK(posed, rows, r.bounds, 12);
    r.top_divided = PrunedPosesTopK(posed, rows, r.bounds, 7, divisor);
    return r;
  };
  std::vector<Ranked> whole;
  {
    SpareThreads::KeepHalvesHere keep;
    for (size_t qi = 0; qi < 6; ++qi) whole.push_back(rank(qi));
  }
  SpareThreads spare(1);
  std::optional<SpareThreads::Lease> lease;
  for (int i = 0; i < 2000; ++i) {
    lease.emplace(spare);
    if (lease->lent()) break;
    lease.reset();
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_TRUE(lease && lease->lent());
  const size_t before = SpareThreads::split_handed();
  for (int pass = 0; pass < 500 && SpareThreads::split_handed() == before;
       ++pass) {
    for (size_t qi = 0; qi < whole.size(); ++qi) {
      const Ranked r = rank(qi);
      const std::string where = absl::StrCat("pass ", pass, ", query ", qi);
      ExpectSame(r.bounds, whole[qi].bounds, where + ", bounds");
      ExpectSame(r.top, whole[qi].top, where + ", top");
      ExpectSame(r.top_divided, whole[qi].top_divided, where + ", divided");
    }
  }
  EXPECT_GT(SpareThreads::split_handed(), before);
}

TEST(PoseRankTest, ScoreIsTheMinimumOverPosesAndKeepsItsBound) {
  const auto group = PoseGroup::Create(Poses(), kG, kL);
  ASSERT_TRUE(group.ok()) << group.status();
  const Rows rows(17, 50);
  const float* queries[] = {rows.row(3), rows.row(4)};  // two query rows
  const PosedQuery posed(group->get(), queries,
                         Params(Component::kHybrid, {0.3, 0.2}));
  ASSERT_EQ(posed.poses().size(), 24u);
  std::vector<float> key(kDim);
  for (size_t r = 0; r < rows.size(); ++r) {
    double want = INFINITY;
    for (const float* p : posed.poses()) {
      want = std::min(
          want, Score(Component::kHybrid, RowDistances(p, rows.row(r), kG, kL),
                      {0.3, 0.2}));
    }
    EXPECT_EQ(posed.Score(rows.row(r)), want) << r;
    EXPECT_EQ(posed.Score(rows.row(r), want), want) << r;
    if (want > 0) {
      EXPECT_GT(posed.Score(rows.row(r), want * 0.9), want * 0.9) << r;
    }
    (*group)->Key(rows.row(r), key.data());
    EXPECT_LE(posed.LowerBound(key.data()), want * (1 + 1e-6)) << r;
    const size_t best = posed.BestPose(rows.row(r));
    EXPECT_EQ(Score(Component::kHybrid,
                    RowDistances(posed.poses()[best], rows.row(r), kG, kL),
                    {0.3, 0.2}),
              want);
  }
}

TEST(PoseRankTest, WithoutAGroupThePosesAreTheQueryRows) {
  const Rows rows(19, 30);
  const float* queries[] = {rows.row(1), rows.row(2), rows.row(3)};
  const PosedQuery posed(nullptr, queries, Params(Component::kHybrid, {1, 1}));
  EXPECT_FALSE(posed.bounded());
  ASSERT_EQ(posed.poses().size(), 3u);
  const std::vector<ScoredRow> top =
      PosesTopK(posed, rows, nullptr, 3, nullptr);
  ASSERT_EQ(top.size(), 3u);
  for (const ScoredRow& s : top) EXPECT_EQ(s.score, 0);  // each query itself
}

// The ranker scores one query row compared as it is with rank.h's kernels
// rather than a PosedQuery (ranker.cc): they must agree bit for bit.
TEST(PoseRankTest, OneRowKernelsAreThePosedRankingBitForBit) {
  const Rows rows(23, 400);
  std::mt19937_64 rng(29);
  std::vector<size_t> candidates;
  for (int i = 0; i < 150; ++i) candidates.push_back(rng() % rows.size());
  for (DistanceMetric metric : {DistanceMetric::kMeanL1, DistanceMetric::kL2}) {
    for (Component c :
         {Component::kHybrid, Component::kGlobal, Component::kLocal}) {
      const ScoreParams p = Params(c, {0.4, 0.17}, metric);
      for (size_t qi : {0, 9, 77}) {
        const float* q = rows.row(qi);
        const PosedQuery posed(nullptr, absl::MakeConstSpan(&q, 1), p);
        const std::string what = absl::StrCat(DistanceMetricName(metric), " ",
                                              ComponentName(c), " q ", qi);
        const std::vector<ScoredRow> all = ExhaustiveTopK(q, rows, p, 25);
        ExpectSame(all, PosesTopK(posed, rows, nullptr, 25, nullptr), what);
        ExpectSame(RerankTopK(q, rows, candidates, p, 25),
                   PosesTopK(posed, rows, &candidates, 25, nullptr),
                   what + " candidates");
        const std::vector<SearchResult> got = ToResults(q, rows, p, all);
        const std::vector<SearchResult> want = PosesToResults(posed, rows, all);
        ASSERT_EQ(got.size(), want.size()) << what;
        for (size_t i = 0; i < got.size(); ++i) {
          EXPECT_EQ(got[i].id, want[i].id) << what << " rank " << i;
          EXPECT_EQ(got[i].d, want[i].d) << what << " rank " << i;
          EXPECT_EQ(got[i].d_g, want[i].d_g) << what << " rank " << i;
          EXPECT_EQ(got[i].d_l, want[i].d_l) << what << " rank " << i;
        }
      }
    }
  }
}

}  // namespace
}  // namespace radish::index
