// Pose-tolerant, weighted search (Index::Search over several poses,
// SearchOptions::weight_local): checked against a brute-force minimum over
// poses computed here with metric.h's RowDistances.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <thread>

#include "gtest/gtest.h"
#include "index/index.h"
#include "index/storage/memory_store.h"
#include "tests/index/test_descriptors.h"

namespace radish::index {
namespace {

using testing::DescriptorGenerator;
using testing::kG;
using testing::kL;

IndexOptions TestOptions() {
  IndexOptions o;
  o.backend.background_rebuild = false;
  o.backend.prefilter_min_items = 500;
  o.normaliser.exact_limit = 3000;  // exact global normalisers
  return o;
}

std::unique_ptr<Index> Filled(const std::vector<DescriptorRecord>& items) {
  auto index = Index::Create(NewMemoryStore(), TestOptions());
  EXPECT_TRUE(index.ok()) << index.status();
  EXPECT_TRUE((*index)->Upsert(items).ok());
  return *std::move(index);
}

// A synthetic "pose": G reversed and L's 36-value view rows in reverse
// order, a fixed permutation as a cube rotation permutes the views.
constexpr size_t kViewRow = 36;
Descriptor Permuted(Descriptor d) {
  std::reverse(d.g.begin(), d.g.end());
  std::vector<float> l(d.l.size());
  const size_t views = d.l.size() / kViewRow;
  for (size_t v = 0; v < views; ++v) {
    std::copy_n(d.l.begin() + v * kViewRow, kViewRow,
                l.begin() + (views - 1 - v) * kViewRow);
  }
  d.l = std::move(l);
  return d;
}

// The reference: per item, the minimum over poses of
// 2 ((1 - w) d_g / M_g + w d_l / M_l) (plain Score at w = 0.5), with the
// minimising pose's d_g, d_l; per_query takes M over every pose and item.
std::vector<SearchResult> BruteForce(const std::vector<DescriptorRecord>& items,
                                     const std::vector<Descriptor>& poses,
                                     Normalisers m, bool per_query, double w,
                                     size_t k) {
  std::vector<std::vector<ComponentDistances>> d(poses.size());
  for (size_t p = 0; p < poses.size(); ++p) {
    const std::vector<float> q = testing::RowOf(poses[p]);
    for (const auto& r : items) {
      const std::vector<float> row = testing::RowOf(r.descriptor);
      d[p].push_back(RowDistances(q.data(), row.data(), kG, kL));
    }
  }
  if (per_query) {
    m = {0, 0};
    for (const auto& pose : d) {
      for (const auto& x : pose) {
        m.m_g = std::max(m.m_g, x.d_g);
        m.m_l = std::max(m.m_l, x.d_l);
      }
    }
  }
  auto score = [&](const ComponentDistances& x) {
    if (w == 0.5) return Score(Component::kHybrid, x, m);
    return 2 * ((1 - w) * x.d_g / m.m_g + w * x.d_l / m.m_l);
  };
  std::vector<SearchResult> all;
  for (size_t i = 0; i < items.size(); ++i) {
    SearchResult best{items[i].id, std::numeric_limits<double>::infinity()};
    for (size_t p = 0; p < poses.size(); ++p) {
      const double s = score(d[p][i]);
      if (s < best.d) best = {items[i].id, s, d[p][i].d_g, d[p][i].d_l};
    }
    all.push_back(best);
  }
  std::sort(all.begin(), all.end(), [](const auto& a, const auto& b) {
    return a.d < b.d || (a.d == b.d && a.id < b.id);
  });
  all.resize(std::min(all.size(), k));
  return all;
}

void ExpectMatches(const std::vector<SearchResult>& got,
                   const std::vector<SearchResult>& want, bool bit_exact) {
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < got.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(got[i].id, want[i].id);
    if (bit_exact) {
      EXPECT_EQ(got[i].d, want[i].d);
    } else {
      EXPECT_NEAR(got[i].d, want[i].d, 1e-12 * std::max(1.0, want[i].d));
    }
    EXPECT_EQ(got[i].d_g, want[i].d_g);
    EXPECT_EQ(got[i].d_l, want[i].d_l);
  }
}

std::vector<Descriptor> RandomPoses(DescriptorGenerator& gen, size_t n) {
  std::vector<Descriptor> poses;
  for (size_t i = 0; i < n; ++i) poses.push_back(gen.Next());
  return poses;
}

TEST(PoseSearchTest, ExactMultiPoseEqualsBruteForceMinimum) {
  DescriptorGenerator gen(11, /*clusters=*/8);
  const std::vector<DescriptorRecord> items = gen.Records(0, 300);
  auto index = Filled(items);
  const Normalisers m = index->Stats().normalisers;
  const std::vector<Descriptor> all_poses = RandomPoses(gen, 5);
  for (size_t n : {1, 2, 5}) {
    const std::vector<Descriptor> poses(all_poses.begin(),
                                        all_poses.begin() + n);
    for (bool per_query : {false, true}) {
      for (double w : {0.5, 0.2, 0.8}) {
        SCOPED_TRACE(::testing::Message()
                     << n << " poses, per_query " << per_query << " w " << w);
        SearchOptions o;
        o.k = 40;
        o.exact = true;
        o.weight_local = w;
        o.normalisation =
            per_query ? Normalisation::kPerQuery : Normalisation::kGlobal;
        auto got = index->Search(poses, o);
        ASSERT_TRUE(got.ok()) << got.status();
        ExpectMatches(*got, BruteForce(items, poses, m, per_query, w, 40),
                      /*bit_exact=*/w == 0.5);
      }
    }
  }
}

TEST(PoseSearchTest, OnePoseIsTodaysSearchBitForBit) {
  DescriptorGenerator gen(12, /*clusters=*/10);
  const std::vector<DescriptorRecord> items = gen.Records(0, 800);
  auto index = Filled(items);
  ASSERT_GT(index->Stats().backend.prefilter_items,
            0u);  // the pre-filter path too
  const Descriptor q = gen.Next();
  for (bool exact : {false, true}) {
    for (Normalisation n : {Normalisation::kGlobal, Normalisation::kPerQuery}) {
      SearchOptions defaults;
      defaults.k = 25;
      defaults.exact = exact;
      defaults.normalisation = n;
      SearchOptions half = defaults;
      half.weight_local = 0.5;
      auto today = index->Search(q, defaults);
      auto one = index->Search(std::vector<Descriptor>{q}, half);
      // The same pose twice: the minimum of equal scores is that score.
      auto twice = index->Search(std::vector<Descriptor>{q, q}, half);
      ASSERT_TRUE(today.ok() && one.ok() && twice.ok());
      ExpectMatches(*one, *today, /*bit_exact=*/true);
      ExpectMatches(*twice, *today, /*bit_exact=*/true);
      if (n == Normalisation::kGlobal && exact) {
        // And today's d is d_g / M_g + d_l / M_l.
        ExpectMatches(
            *today,
            BruteForce(items, {q}, index->Stats().normalisers, false, 0.5, 25),
            /*bit_exact=*/true);
      }
    }
  }
}

TEST(PoseSearchTest, PermutedCopyIsFoundAtZeroOnlyWithItsPose) {
  DescriptorGenerator gen(13, /*clusters=*/10);
  const std::vector<DescriptorRecord> items = gen.Records(0, 800);
  auto index = Filled(items);
  ASSERT_GT(index->Stats().backend.prefilter_items, 0u);
  const DescriptorRecord& target = items[123];
  // The query is the target seen in another pose; undoing the permutation
  // (it is its own inverse) is one of the query's poses.
  const Descriptor query = Permuted(target.descriptor);
  const std::vector<Descriptor> poses = {query, Permuted(query)};
  for (bool exact : {false, true}) {
    SCOPED_TRACE(exact);
    SearchOptions o;
    o.k = 5;
    o.exact = exact;
    auto alone = index->Search(query, o);
    ASSERT_TRUE(alone.ok());
    for (const SearchResult& r : *alone) {
      if (r.id == target.id) {
        EXPECT_GT(r.d, 0);
      }
    }
    auto posed = index->Search(poses, o);
    ASSERT_TRUE(posed.ok()) << posed.status();
    ASSERT_FALSE(posed->empty());
    EXPECT_EQ(posed->front().id, target.id);
    EXPECT_EQ(posed->front().d, 0);
    EXPECT_EQ(posed->front().d_g, 0);
    EXPECT_EQ(posed->front().d_l, 0);
  }
}

TEST(PoseSearchTest, WeightZeroAndOneRankLikeGlobalAndLocal) {
  DescriptorGenerator gen(14);
  const std::vector<DescriptorRecord> items = gen.Records(0, 300);
  auto index = Filled(items);
  const std::vector<Descriptor> poses = RandomPoses(gen, 3);
  const std::pair<double, Component> cases[] = {{0.0, Component::kGlobal},
                                                {1.0, Component::kLocal}};
  for (const auto& [w, component] : cases) {
    SCOPED_TRACE(w);
    SearchOptions weighted;
    weighted.k = 50;
    weighted.exact = true;
    weighted.weight_local = w;
    SearchOptions plain = weighted;
    plain.weight_local = 0.5;
    plain.component = component;
    for (size_t n : {size_t{1}, poses.size()}) {
      const std::vector<Descriptor> some(poses.begin(), poses.begin() + n);
      auto a = index->Search(some, weighted);
      auto b = index->Search(some, plain);
      ASSERT_TRUE(a.ok() && b.ok());
      ASSERT_EQ(a->size(), b->size());
      for (size_t i = 0; i < a->size(); ++i) {
        EXPECT_EQ((*a)[i].id, (*b)[i].id) << i;
      }
    }
  }
}

TEST(PoseSearchTest, BadWeightsAndPosesAreRejected) {
  DescriptorGenerator gen(15);
  auto index = Filled(gen.Records(0, 50));
  const Descriptor q = gen.Next();
  for (double w : {-0.01, 1.01, std::nan("")}) {
    SearchOptions o;
    o.weight_local = w;
    auto r = index->Search(q, o);
    EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument) << w;
    EXPECT_NE(r.status().message().find("weight_local"), std::string::npos);
    auto p = index->Search(std::vector<Descriptor>{q, q}, o);
    EXPECT_EQ(p.status().code(), absl::StatusCode::kInvalidArgument) << w;
    auto id = index->SearchById(testing::IdOf(0), o);
    EXPECT_EQ(id.status().code(), absl::StatusCode::kInvalidArgument) << w;
  }
  auto empty = index->Search(std::vector<Descriptor>{}, SearchOptions{});
  EXPECT_EQ(empty.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(empty.status().message().find("no poses"), std::string::npos);

  Descriptor short_l = q;
  short_l.l.pop_back();
  auto size = index->Search(std::vector<Descriptor>{q, short_l}, {});
  EXPECT_EQ(size.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(size.status().message().find("query pose 1"), std::string::npos)
      << size.status();

  Descriptor other = q;
  other.params = "bin=30,grid=2,offset=0,width=256,align=none,views=13";
  auto ident = index->Search(std::vector<Descriptor>{q, q, other}, {});
  EXPECT_EQ(ident.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(ident.status().message().find("query pose 2"), std::string::npos)
      << ident.status();

  Descriptor nan = q;
  nan.g[3] = std::nanf("");
  auto finite = index->Search(std::vector<Descriptor>{nan, q}, {});
  EXPECT_EQ(finite.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(finite.status().message().find("query pose 0"), std::string::npos)
      << finite.status();
}

// Multi-pose searches while a writer replaces items: every answer is
// complete, sorted and finite (TSan builds check the locking).
TEST(PoseSearchTest, ConcurrentWithWrites) {
  DescriptorGenerator gen(16, /*clusters=*/6);
  auto index = Filled(gen.Records(0, 600));
  const std::vector<Descriptor> poses = RandomPoses(gen, 4);
  std::atomic<bool> stop{false};
  std::atomic<int> bad{0};
  std::vector<std::thread> readers;
  for (int t = 0; t < 3; ++t) {
    readers.emplace_back([&, t] {
      SearchOptions o;
      o.k = 20;
      o.exact = t == 0;
      o.weight_local = 0.3 + 0.2 * t;
      while (!stop.load()) {
        auto r = index->Search(poses, o);
        if (!r.ok() || r->size() != 20) {
          ++bad;
          continue;
        }
        for (size_t i = 0; i < r->size(); ++i) {
          if (!std::isfinite((*r)[i].d) ||
              (i > 0 && (*r)[i].d < (*r)[i - 1].d)) {
            ++bad;
          }
        }
      }
    });
  }
  DescriptorGenerator writer(17, 6);
  for (int round = 0; round < 20; ++round) {
    ASSERT_TRUE(index->Upsert(writer.Records(round * 30, 30)).ok());
  }
  stop = true;
  for (std::thread& t : readers) t.join();
  EXPECT_EQ(bad.load(), 0);
}

}  // namespace
}  // namespace radish::index
