// The FLANN pre-filter over shared raw rows in the weighted L1 space.
#include "index/search/flann_prefilter.h"

#include <algorithm>
#include <atomic>
#include <random>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gtest/gtest.h"
#include "index/search/factory.h"
#include "index/search/spare_threads.h"
#include "tests/index/test_descriptors.h"

namespace radish::index {
namespace {

using testing::kG;
using testing::kL;

TEST(WeightedL1, IsTheHybridDistanceUnderItsNormalisers) {
  testing::DescriptorGenerator gen(5);
  const Normalisers m{0.3, 0.07};
  WeightedL1 w;
  w.g_size = kG;
  w.w_g = static_cast<float>(1 / (m.m_g * kG));
  w.w_l = static_cast<float>(1 / (m.m_l * kL));
  for (int i = 0; i < 20; ++i) {
    const std::vector<float> a = testing::RowOf(gen.Next());
    const std::vector<float> b = testing::RowOf(gen.Next());
    const double want =
        Score(Component::kHybrid, RowDistances(a.data(), b.data(), kG, kL), m);
    EXPECT_NEAR(w(a.data(), b.data(), kG + kL), want, 1e-5 * want);
    // accum_dist weighs each coordinate like the full distance.
    double sum = 0;
    for (size_t d = 0; d < kG + kL; ++d) {
      sum += w.accum_dist(a[d], b[d], static_cast<int>(d));
    }
    EXPECT_NEAR(sum, want, 1e-5 * want);
  }
}

TEST(FlannPrefilter, FindsStoredRowsInTheSharedTable) {
  testing::DescriptorGenerator gen(9, 20, 0.05f);
  RowTable table(kG + kL);
  for (size_t i = 0; i < 3000; ++i) {
    table.Append(absl::StrCat(i), i, testing::RowOf(gen.Next()).data());
  }
  for (const char* spec :
       {"flann-kdtree:trees=4,checks=256",
        "flann-hc:branching=16,trees=2,leaf=50,checks=256",
        "flann-kmeans:branching=16,iterations=3,checks=256"}) {
    auto source = BuildCandidateSource(
        *ParsePrefilterSpec(spec), table.Freeze(), kG, 1.0f / kG, 4.0f / kL);
    ASSERT_TRUE(source.ok()) << source.status();
    EXPECT_EQ((*source)->size(), 3000u);
    // The rows are shared, not copied: the source's own part is less than
    // one copy of them (k-means keeps a double centre per node, so at this
    // small n it comes closest).
    EXPECT_LT((*source)->memory_bytes(), 3000 * (kG + kL) * sizeof(float))
        << spec;
    int found = 0;
    std::vector<float> scratch(kG + kL);
    for (size_t i = 0; i < 3000; i += 100) {
      std::vector<uint32_t> points;
      ASSERT_TRUE(
          (*source)->Propose(table.row(i, scratch.data()), 5, 0, &points).ok());
      for (uint32_t p : points) found += p == i;
    }
    EXPECT_EQ(found, 30) << spec;
  }
}

// A build is a function of its content and seed: FLANN's own centre chooser
// seeded itself from std::random_device, so two builds proposed differently.
TEST(FlannPrefilter, HierarchicalBuildsAreRepeatableForASeed) {
  testing::DescriptorGenerator gen(11, 20, 0.05f);
  RowTable table(kG + kL);
  for (size_t i = 0; i < 4000; ++i) {
    table.Append(absl::StrCat(i), i, testing::RowOf(gen.Next()).data());
  }
  std::vector<std::vector<float>> queries;
  for (int i = 0; i < 40; ++i) queries.push_back(testing::RowOf(gen.Next()));
  // Few checks, so that the proposals depend on the tree.
  auto proposals = [&](const std::string& spec) {
    auto source = BuildCandidateSource(
        *ParsePrefilterSpec(spec), table.Freeze(), kG, 1.0f / kG, 4.0f / kL);
    EXPECT_TRUE(source.ok()) << source.status();
    std::vector<std::vector<uint32_t>> out(queries.size());
    for (size_t q = 0; q < queries.size() && source.ok(); ++q) {
      EXPECT_TRUE((*source)->Propose(queries[q].data(), 10, 0, &out[q]).ok());
    }
    return out;
  };
  for (const char* kind : {"flann-hc:branching=8,trees=2,leaf=16,checks=24",
                           "flann-kmeans:branching=8,iterations=2,checks=24"}) {
    const std::string spec(kind);
    const auto first = proposals(spec + ",seed=3");
    EXPECT_EQ(proposals(spec + ",seed=3"), first) << spec;
    EXPECT_EQ(proposals(spec + ",seed=3"), first) << spec;
    // And the seed is what chooses the tree.
    EXPECT_NE(proposals(spec + ",seed=4"), first) << spec;
  }
}

// A table of n generated rows and queries near them.
struct WeightedFixture {
  explicit WeightedFixture(size_t n) : table(kG + kL) {
    testing::DescriptorGenerator gen(13, 20, 0.05f);
    for (size_t i = 0; i < n; ++i) {
      table.Append(absl::StrCat(i), i, testing::RowOf(gen.Next()).data());
    }
    for (int i = 0; i < 20; ++i) queries.push_back(testing::RowOf(gen.Next()));
    distance.g_size = kG;
    distance.w_g = 1.0f / kG;
    distance.w_l = 4.0f / kL;
  }
  std::unique_ptr<CandidateSource> Build(const std::string& spec) {
    auto source =
        BuildCandidateSource(*ParsePrefilterSpec(spec), table.Freeze(), kG,
                             distance.w_g, distance.w_l);
    EXPECT_TRUE(source.ok()) << source.status();
    return source.ok() ? *std::move(source) : nullptr;
  }
  RowTable table;
  std::vector<std::vector<float>> queries;
  WeightedL1 distance;
};

// Byte-coded pivots (pivot_blocks.h) only steer the walk: with few checks,
// so that the steering matters, it finds the nearest as often as FLANN's
// float pivots do, for about dim bytes a pivot more.
TEST(FlannPrefilter, BytePivotsSteerTheWalkAsWellAsFloatPivots) {
  constexpr size_t kN = 8000;
  testing::DescriptorGenerator gen(17, 40, 0.08f);
  RowTable table(kG + kL);
  for (size_t i = 0; i < kN; ++i) {
    table.Append(absl::StrCat(i), i, testing::RowOf(gen.Next()).data());
  }
  WeightedL1 distance;
  distance.g_size = kG;
  distance.w_g = 1.0f / kG;
  distance.w_l = 4.0f / kL;
  std::vector<std::vector<uint32_t>> nearest;
  std::vector<std::vector<float>> queries;
  std::vector<float> scratch(kG + kL);
  for (int q = 0; q < 150; ++q) {
    queries.push_back(testing::RowOf(gen.Next()));
    std::vector<std::pair<float, uint32_t>> all;
    for (size_t i = 0; i < kN; ++i) {
      all.emplace_back(distance(queries.back().data(),
                                table.row(i, scratch.data()), kG + kL),
                       static_cast<uint32_t>(i));
    }
    std::partial_sort(all.begin(), all.begin() + 10, all.end());
    nearest.emplace_back();
    for (int j = 0; j < 10; ++j) nearest.back().push_back(all[j].second);
  }
  auto recall = [&](const std::unique_ptr<CandidateSource>& source) {
    double hits = 0;
    for (size_t q = 0; q < queries.size(); ++q) {
      std::vector<uint32_t> got;
      EXPECT_TRUE(source->Propose(queries[q].data(), 10, 0, &got).ok());
      for (uint32_t id : got) {
        hits += std::count(nearest[q].begin(), nearest[q].end(), id);
      }
    }
    return hits / (10.0 * queries.size());
  };
  std::unique_ptr<CandidateSource> sources[2];
  double recalls[2];
  for (int bits : {8, 32}) {
    auto source = BuildCandidateSource(
        *ParsePrefilterSpec(absl::StrCat(
            "flann-hc:branching=16,trees=4,leaf=40,checks=60,pivot_bits=",
            bits)),
        table.Freeze(), kG, distance.w_g, distance.w_l);
    ASSERT_TRUE(source.ok()) << source.status();
    recalls[bits == 32] = recall(*source);
    sources[bits == 32] = *std::move(source);
  }
  std::printf("recall@10 of the proposals: byte pivots %.4f, float %.4f\n",
              recalls[0], recalls[1]);
  // Few enough checks that the walk misses some (else nothing is tested).
  EXPECT_LT(recalls[1], 0.97);
  EXPECT_GT(recalls[1], 0.3);
  EXPECT_GE(recalls[0], recalls[1] - 0.03);
  // Each tree's root alone has 16 pivots of kG + kL bytes.
  EXPECT_GE(sources[0]->memory_bytes(),
            sources[1]->memory_bytes() + 4 * 16 * (kG + kL));
}

TEST(FlannPrefilter, UnitWeightsProposeThePlainCandidates) {
  WeightedFixture f(3000);
  const std::vector<float> ones(3000, 1.0f);
  for (const char* spec :
       {"flann-hc:branching=16,trees=2,leaf=50,checks=64",
        "flann-kdtree:trees=2,checks=64",
        "flann-kmeans:branching=16,iterations=3,checks=64"}) {
    std::unique_ptr<CandidateSource> source = f.Build(spec);
    ASSERT_NE(source, nullptr);
    for (const std::vector<float>& q : f.queries) {
      std::vector<uint32_t> plain, weighted;
      ASSERT_TRUE(source->Propose(q.data(), 20, 0, &plain).ok());
      ASSERT_TRUE(
          source->ProposeWeighted(q.data(), 20, 0, ones, 0, &weighted, nullptr)
              .ok());
      EXPECT_EQ(weighted, plain) << spec;
    }
  }
}

// n weights drawn from [0.2, 5].
std::vector<float> RandomWeights(size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.2f, 5.0f);
  std::vector<float> weights(n);
  for (float& w : weights) w = u(rng);
  return weights;
}

// With checks past the set's size every point is scored, so the proposals
// are the exact weighted nearest.
TEST(FlannPrefilter, WeightedProposalsAreTheWeightedNearest) {
  constexpr size_t kN = 2500;
  WeightedFixture f(kN);
  const std::vector<float> weights = RandomWeights(kN, 5);
  // One walk and two (each over one tree with half the checks).
  for (const char* spec : {"flann-hc:branching=16,trees=2,leaf=50,checks=64",
                           "flann-hc:branching=16,trees=2,leaf=50,checks=64,"
                           "walks=2"}) {
    SCOPED_TRACE(spec);
    std::unique_ptr<CandidateSource> source = f.Build(spec);
    ASSERT_NE(source, nullptr);
    std::vector<float> scratch(kG + kL);
    size_t differ_from_plain = 0;
    for (const std::vector<float>& q : f.queries) {
      std::vector<std::pair<float, uint32_t>> all;
      for (uint32_t p = 0; p < kN; ++p) {
        all.emplace_back(weights[p] * f.distance(f.table.row(p, scratch.data()),
                                                 q.data(), kG + kL),
                         p);
      }
      std::partial_sort(all.begin(), all.begin() + 10, all.end());
      std::vector<uint32_t> want;
      for (size_t i = 0; i < 10; ++i) want.push_back(all[i].second);
      std::vector<uint32_t> got, plain;
      ASSERT_TRUE(
          source
              ->ProposeWeighted(q.data(), 10, 4 * kN, weights, 0, &got, nullptr)
              .ok());
      ASSERT_TRUE(source->Propose(q.data(), 10, 4 * kN, &plain).ok());
      EXPECT_EQ(got, want);
      differ_from_plain += got != plain;
    }
    // The weights matter: most weighted proposals are not the plain ones.
    EXPECT_GT(differ_from_plain, f.queries.size() / 2);
    // And a search of few checks follows them: its proposals are nearer by
    // the weighted distance than the plain search's.
    double weighted_sum = 0, plain_sum = 0;
    for (const std::vector<float>& q : f.queries) {
      std::vector<uint32_t> got, plain;
      ASSERT_TRUE(
          source->ProposeWeighted(q.data(), 10, 64, weights, 0, &got, nullptr)
              .ok());
      ASSERT_TRUE(source->Propose(q.data(), 10, 64, &plain).ok());
      for (uint32_t p : got) {
        weighted_sum += weights[p] * f.distance(f.table.row(p, scratch.data()),
                                                q.data(), kG + kL);
      }
      for (uint32_t p : plain) {
        plain_sum += weights[p] * f.distance(f.table.row(p, scratch.data()),
                                             q.data(), kG + kL);
      }
    }
    EXPECT_LT(weighted_sum, plain_sum);
  }
}

// One search serves both lists: the plain ones are the plain search's own
// (the same walk checks the same points), whatever the weights.
TEST(FlannPrefilter, AWeightedSearchAlsoGivesThePlainNearest) {
  constexpr size_t kN = 3000;
  WeightedFixture f(kN);
  const std::vector<float> weights = RandomWeights(kN, 8);
  for (const char* spec : {"flann-hc:branching=16,trees=2,leaf=50,checks=64",
                           "flann-kdtree:trees=2,checks=64"}) {
    std::unique_ptr<CandidateSource> source = f.Build(spec);
    ASSERT_NE(source, nullptr);
    for (const std::vector<float>& q : f.queries) {
      std::vector<uint32_t> plain, weighted, side;
      ASSERT_TRUE(source->Propose(q.data(), 12, 0, &plain).ok());
      ASSERT_TRUE(
          source
              ->ProposeWeighted(q.data(), 30, 0, weights, 12, &weighted, &side)
              .ok());
      if (std::string(spec).rfind("flann-hc", 0) == 0) {
        EXPECT_EQ(side, plain) << spec;
        EXPECT_EQ(weighted.size(), 30u);
      } else {
        // A kind that cannot weigh: one plain search of the larger count.
        std::vector<uint32_t> plain30;
        ASSERT_TRUE(source->Propose(q.data(), 30, 0, &plain30).ok());
        EXPECT_EQ(weighted, plain30) << spec;
        EXPECT_EQ(side, plain30) << spec;
      }
    }
  }
}

// What one query gets from a source: plain proposals (12), weighted ones
// (30) and the weighted search's plain side list (12).
struct Proposal {
  std::vector<uint32_t> plain, weighted, side;
  bool operator==(const Proposal&) const = default;
};
Proposal ProposalOf(const CandidateSource& s, const std::vector<float>& q,
                    const std::vector<float>& weights) {
  Proposal p;
  EXPECT_TRUE(s.Propose(q.data(), 12, 0, &p.plain).ok());
  EXPECT_TRUE(
      s.ProposeWeighted(q.data(), 30, 0, weights, 12, &p.weighted, &p.side)
          .ok());
  return p;
}

// Two walks run the second on a spare thread when one is idle and on the
// caller otherwise: the proposals are the same either way, so many
// searchers at once (spare threads busy) get what one alone gets. They are
// not one walk's (each walk is a search of its own) except when every point
// is checked, where both are the exact nearest.
TEST(FlannPrefilter, TwoWalksProposeTheSameUnderAnyLoad) {
  constexpr size_t kN = 4000;
  WeightedFixture f(kN);
  const std::vector<float> weights = RandomWeights(kN, 9);
  std::unique_ptr<CandidateSource> two =
      f.Build("flann-hc:branching=8,trees=4,leaf=16,checks=48,walks=2");
  std::unique_ptr<CandidateSource> one =
      f.Build("flann-hc:branching=8,trees=4,leaf=16,checks=48,walks=1");
  ASSERT_NE(two, nullptr);
  ASSERT_NE(one, nullptr);
  auto propose = [&](const CandidateSource& s, const std::vector<float>& q) {
    return ProposalOf(s, q, weights);
  };
  std::vector<Proposal> alone, alone_one;
  for (const std::vector<float>& q : f.queries) {
    alone.push_back(propose(*two, q));
    alone_one.push_back(propose(*one, q));
  }
  EXPECT_NE(alone, alone_one);
  for (const std::vector<float>& q : f.queries) {
    std::vector<uint32_t> all_two, all_one;
    ASSERT_TRUE(two->Propose(q.data(), 10, 4 * kN, &all_two).ok());
    ASSERT_TRUE(one->Propose(q.data(), 10, 4 * kN, &all_one).ok());
    EXPECT_EQ(all_two, all_one);
  }
  constexpr int kSearchers = 4;
  std::vector<std::vector<Proposal>> loaded(kSearchers);
  std::vector<std::thread> pool;
  for (int t = 0; t < kSearchers; ++t) {
    pool.emplace_back([&, t] {
      for (int round = 0; round < 5; ++round) {
        for (const std::vector<float>& q : f.queries) {
          loaded[t].push_back(propose(*two, q));
        }
      }
    });
  }
  for (std::thread& t : pool) t.join();
  for (int t = 0; t < kSearchers; ++t) {
    ASSERT_EQ(loaded[t].size(), 5 * alone.size());
    for (size_t i = 0; i < loaded[t].size(); ++i) {
      EXPECT_EQ(loaded[t][i], alone[i % alone.size()])
          << "searcher " << t << " query " << i % alone.size();
    }
  }
}

// One walk computes each node's distances in two halves when a spare
// thread is lent to it (an idle machine), and all of them itself otherwise
// (KeepHalvesHere, or searchers crowding the cores): the same proposals.
TEST(FlannPrefilter, OneWalkProposesTheSameWithItsNodesSplitOrNot) {
  constexpr size_t kN = 6000;
  WeightedFixture f(kN);
  const std::vector<float> weights = RandomWeights(kN, 11);
  std::unique_ptr<CandidateSource> one =
      f.Build("flann-hc:branching=16,trees=4,leaf=40,checks=400,walks=1");
  ASSERT_NE(one, nullptr);
  auto propose = [&](const std::vector<float>& q) {
    return ProposalOf(*one, q, weights);
  };
  std::vector<Proposal> whole;
  {
    SpareThreads::KeepHalvesHere keep;
    for (const std::vector<float>& q : f.queries) whole.push_back(propose(q));
  }
  // Alone: repeat until the lent thread has taken halves (it starts idle).
  const size_t before = SpareThreads::split_handed();
  for (int pass = 0; pass < 200 && SpareThreads::split_handed() == before;
       ++pass) {
    for (size_t i = 0; i < f.queries.size(); ++i) {
      ASSERT_EQ(propose(f.queries[i]), whole[i]) << "query " << i;
    }
  }
  EXPECT_GT(SpareThreads::split_handed(), before);
  constexpr int kSearchers = 4;
  std::vector<std::thread> pool;
  std::atomic<int> differ{0};
  for (int t = 0; t < kSearchers; ++t) {
    pool.emplace_back([&] {
      for (int round = 0; round < 3; ++round) {
        for (size_t i = 0; i < f.queries.size(); ++i) {
          if (propose(f.queries[i]) != whole[i]) differ.fetch_add(1);
        }
      }
    });
  }
  for (std::thread& t : pool) t.join();
  EXPECT_EQ(differ.load(), 0);
}

TEST(FlannPrefilter, WeightsOfTheWrongCountAreRefused) {
  WeightedFixture f(2100);
  std::unique_ptr<CandidateSource> source =
      f.Build("flann-hc:branching=16,trees=2,leaf=50,checks=64");
  ASSERT_NE(source, nullptr);
  std::vector<uint32_t> out{7};
  const absl::Status s =
      source->ProposeWeighted(f.queries[0].data(), 10, 0,
                              std::vector<float>(2099, 1.0f), 0, &out, nullptr);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("2100"), std::string::npos) << s;
}

}  // namespace
}  // namespace radish::index
