// An index whose identity carries the metric L2 (the shape histograms'
// Cholesky-transformed records, docs/baselines.md): d_g = ‖Δ‖₂, normalisers
// are the largest such distance, searches are exact (the L1 pre-filter does
// not propose), the metric is part of the identity lock and survives a
// reopen.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "index/distance/metric.h"
#include "index/index.h"
#include "index/index_testing.h"
#include "index/storage/memory_store.h"
#include "tests/index/test_descriptors.h"

namespace radish::index {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr size_t kSize = 120;
constexpr char kVersion[] = "radish-spider/2";
constexpr char kKey[] = "shells=6,sectors=20,samples=2^20,qf-sigma=10";

// Clustered vectors of mixed sign, as z = Lᵀx of real histograms are.
std::vector<DescriptorRecord> Records(uint64_t seed, size_t n,
                                      DistanceMetric metric) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-1, 1);
  std::normal_distribution<float> noise(0, 0.05f);
  std::vector<std::vector<float>> centres(8, std::vector<float>(kSize));
  for (auto& c : centres) {
    for (float& v : c) v = u(rng);
  }
  std::vector<DescriptorRecord> out;
  for (size_t i = 0; i < n; ++i) {
    DescriptorRecord r;
    r.id = testing::IdOf(i);
    r.descriptor = {kVersion, kKey, centres[i % centres.size()], {}, metric};
    for (float& v : r.descriptor.g) v += noise(rng);
    out.push_back(std::move(r));
  }
  return out;
}

double L2Of(const std::vector<float>& a, const std::vector<float>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const double d = double{a[i]} - double{b[i]};
    s += d * d;
  }
  return std::sqrt(s);
}

double BruteMax(const std::vector<DescriptorRecord>& items) {
  double m = 0;
  for (size_t i = 0; i < items.size(); ++i) {
    for (size_t j = i + 1; j < items.size(); ++j) {
      m = std::max(m, L2Of(items[i].descriptor.g, items[j].descriptor.g));
    }
  }
  return m;
}

IndexOptions Options() {
  IndexOptions o;
  o.backend.background_rebuild = false;
  o.backend.prefilter_min_items = 500;
  return o;
}

std::unique_ptr<Index> MemoryIndex(IndexOptions o = Options()) {
  auto index = Index::Create(NewMemoryStore(), o);
  EXPECT_TRUE(index.ok()) << index.status();
  return *std::move(index);
}

TEST(L2Kernels, MatchADoubleReferenceAndScoreRowsAgreesWithRowDistances) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<float> u(-2, 2);
  for (size_t n : {0u, 1u, 7u, 120u, 1001u}) {
    std::vector<float> a(n), b(n);
    for (size_t i = 0; i < n; ++i) a[i] = u(rng), b[i] = u(rng);
    const double ref = L2Of(a, b);
    EXPECT_NEAR(L2Norm(a.data(), b.data(), n), ref, 1e-12 * (1 + ref)) << n;
  }
  // A row [G | L]: each component is the norm of its own difference.
  const std::vector<float> a = {3, 0, 1, 1}, b = {0, 4, 0, 0};
  const ComponentDistances d =
      RowDistances(a.data(), b.data(), 2, 2, DistanceMetric::kL2);
  EXPECT_DOUBLE_EQ(d.d_g, 5);
  EXPECT_DOUBLE_EQ(d.d_l, std::sqrt(2.0));
  // The L1 default is untouched: the same rows by mean L1.
  const ComponentDistances l1 = RowDistances(a.data(), b.data(), 2, 2);
  EXPECT_DOUBLE_EQ(l1.d_g, 3.5);
  EXPECT_DOUBLE_EQ(l1.d_l, 1);
  const size_t g = 5, l = 9, dim = g + l, rows = 11;
  std::vector<float> q(dim), table(rows * dim);
  for (float& v : q) v = u(rng);
  for (float& v : table) v = u(rng);
  const Normalisers m{1.7, 0.6};
  for (Component c :
       {Component::kHybrid, Component::kGlobal, Component::kLocal}) {
    std::vector<double> out(rows);
    ScoreRowsDispatch(c, q.data(), table.data(), rows, dim, g, l, m, out.data(),
                      DistanceMetric::kL2);
    for (size_t r = 0; r < rows; ++r) {
      const ComponentDistances rd = RowDistances(
          q.data(), table.data() + r * dim, g, l, DistanceMetric::kL2);
      EXPECT_EQ(out[r], Score(c, rd, m)) << ComponentName(c) << " " << r;
    }
  }
}

TEST(L2Index, NormalisersAndExactSearchEqualBruteForce) {
  auto index = MemoryIndex();
  const std::vector<DescriptorRecord> items =
      Records(1, 200, DistanceMetric::kL2);
  ASSERT_TRUE(index->Upsert(items).ok());
  const double m_g = BruteMax(items);
  const IndexStats stats = index->Stats();
  ASSERT_TRUE(stats.identity.has_value());
  EXPECT_EQ(stats.identity->metric, DistanceMetric::kL2);
  EXPECT_THAT(stats.identity->ToString(), HasSubstr("metric=l2"));
  EXPECT_NEAR(stats.normalisers.m_g, m_g, 1e-9 * m_g);

  const Descriptor& q = items[7].descriptor;
  for (bool exact : {true, false}) {
    SearchOptions so;
    so.k = static_cast<int>(items.size());
    so.exact = exact;
    absl::StatusOr<std::vector<SearchResult>> got = index->Search(q, so);
    ASSERT_TRUE(got.ok()) << got.status();
    std::vector<std::pair<double, std::string>> want;
    for (const auto& r : items) {
      want.push_back({L2Of(q.g, r.descriptor.g) / m_g, r.id});
    }
    std::sort(want.begin(), want.end());
    ASSERT_EQ(got->size(), want.size());
    for (size_t i = 0; i < want.size(); ++i) {
      EXPECT_EQ((*got)[i].id, want[i].second) << i;
      EXPECT_NEAR((*got)[i].d, want[i].first, 1e-9) << i;
      EXPECT_NEAR((*got)[i].d_g, want[i].first * m_g, 1e-9 * m_g) << i;
      EXPECT_EQ((*got)[i].d_l, 0) << i;
    }
  }
  // Per-query normalisation divides by the largest distance from the query.
  SearchOptions pq{.k = 3, .normalisation = Normalisation::kPerQuery};
  absl::StatusOr<std::vector<SearchResult>> got = index->Search(q, pq);
  ASSERT_TRUE(got.ok()) << got.status();
  double m_q = 0;
  for (const auto& r : items) m_q = std::max(m_q, L2Of(q.g, r.descriptor.g));
  ASSERT_EQ(got->size(), 3u);
  EXPECT_NEAR((*got)[1].d, (*got)[1].d_g / m_q, 1e-12);
  for (const auto& r : items) {
    if (r.id == (*got)[1].id) {
      EXPECT_NEAR((*got)[1].d_g, L2Of(q.g, r.descriptor.g), 1e-9);
    }
  }
}

TEST(L2Index, ApproximateNormalisersBoundTheDiameter) {
  IndexOptions o = Options();
  o.normaliser.exact_limit = 40;
  auto index = MemoryIndex(o);
  const std::vector<DescriptorRecord> items =
      Records(2, 300, DistanceMetric::kL2);
  for (size_t i = 0; i < items.size(); i += 50) {
    ASSERT_TRUE(
        index->Upsert({items.begin() + i, items.begin() + i + 50}).ok());
  }
  const IndexStats stats = index->Stats();
  ASSERT_TRUE(stats.normaliser_approximate);
  const double d = BruteMax(items);
  EXPECT_LE(stats.normalisers.m_g, d * (1 + 1e-9));
  EXPECT_GE(stats.normalisers.m_g, d / 2);
}

TEST(L2Index, MixedMetricsAreRefusedNamingBoth) {
  for (DistanceMetric locked : {DistanceMetric::kL2, DistanceMetric::kMeanL1}) {
    const DistanceMetric other = locked == DistanceMetric::kL2
                                     ? DistanceMetric::kMeanL1
                                     : DistanceMetric::kL2;
    auto index = MemoryIndex();
    ASSERT_TRUE(index->Upsert(Records(3, 10, locked)).ok());
    std::vector<DescriptorRecord> more = Records(4, 2, other);
    more[0].id = "other-0";
    more[1].id = "other-1";
    absl::Status s = index->Upsert(more);
    EXPECT_EQ(s.code(), absl::StatusCode::kFailedPrecondition) << s;
    EXPECT_THAT(s.message(), HasSubstr("l2"));
    EXPECT_THAT(s.message(), HasSubstr("mean-l1"));
    EXPECT_EQ(index->Stats().count, 10u);
    absl::StatusOr<std::vector<SearchResult>> q =
        index->Search(more[0].descriptor, {.k = 1});
    EXPECT_EQ(q.status().code(), absl::StatusCode::kFailedPrecondition);
  }
  // Within one batch into an empty index, too.
  auto index = MemoryIndex();
  std::vector<DescriptorRecord> batch = Records(5, 4, DistanceMetric::kL2);
  batch[3].descriptor.metric = DistanceMetric::kMeanL1;
  absl::Status s = index->Upsert(batch);
  EXPECT_EQ(s.code(), absl::StatusCode::kFailedPrecondition) << s;
  EXPECT_THAT(s.message(), HasSubstr(batch[3].id));
  EXPECT_EQ(index->Stats().count, 0u);
}

TEST(L2Index, ThePrefilterDoesNotProposeSoSearchesAreExact) {
  auto index = MemoryIndex();
  const std::vector<DescriptorRecord> items =
      Records(6, 1000, DistanceMetric::kL2);
  ASSERT_TRUE(index->Upsert(items).ok());
  IndexTesting::WaitForPrefilter(*index);
  EXPECT_EQ(index->Stats().backend.prefilter_items, 0u);
  for (int i = 0; i < 20; ++i) {
    const std::string& id = items[i * 37].id;
    auto fast = index->SearchById(id, {.k = 10});
    auto exact = index->SearchById(id, {.k = 10, .exact = true});
    ASSERT_TRUE(fast.ok() && exact.ok()) << fast.status() << exact.status();
    ASSERT_EQ(fast->size(), exact->size());
    for (size_t r = 0; r < fast->size(); ++r) {
      EXPECT_EQ((*fast)[r].id, (*exact)[r].id);
      EXPECT_EQ((*fast)[r].d, (*exact)[r].d);
    }
  }
}

TEST(L2Index, TheMetricSurvivesAReopenWithContextualRanking) {
  const std::string dir =
      (fs::temp_directory_path() / absl::StrCat("radish-l2-", ::getpid()))
          .string();
  fs::remove_all(dir);
  const std::vector<DescriptorRecord> items =
      Records(7, 120, DistanceMetric::kL2);
  std::vector<SearchResult> before;
  SearchOptions so{.k = 5, .context_k = 8};
  {
    auto index = Index::Open(dir, Options());
    ASSERT_TRUE(index.ok()) << index.status();
    ASSERT_TRUE((*index)->Upsert(items).ok());
    auto r = (*index)->SearchById(items[3].id, so);
    ASSERT_TRUE(r.ok()) << r.status();
    ASSERT_EQ(r->size(), 5u);
    EXPECT_EQ((*r)[0].id, items[3].id);
    before = *r;
  }
  auto index = Index::Open(dir, Options());
  ASSERT_TRUE(index.ok()) << index.status();
  const IndexStats stats = (*index)->Stats();
  ASSERT_TRUE(stats.identity.has_value());
  EXPECT_EQ(stats.identity->metric, DistanceMetric::kL2);
  EXPECT_NEAR(stats.normalisers.m_g, BruteMax(items), 1e-9);
  auto r = (*index)->SearchById(items[3].id, so);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->size(), before.size());
  for (size_t i = 0; i < before.size(); ++i) {
    EXPECT_EQ((*r)[i].id, before[i].id);
    EXPECT_EQ((*r)[i].d, before[i].d);
  }
  // A stored record comes back with its metric; a mean-L1 one is refused.
  auto got = (*index)->Get(items[9].id);
  ASSERT_TRUE(got.ok()) << got.status();
  EXPECT_EQ(got->descriptor.metric, DistanceMetric::kL2);
  std::vector<DescriptorRecord> l1 = Records(8, 1, DistanceMetric::kMeanL1);
  EXPECT_EQ((*index)->Upsert(l1).code(), absl::StatusCode::kFailedPrecondition);
  index->reset();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace radish::index
