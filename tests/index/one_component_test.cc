// An index of one-component records (G only, L empty: a baseline descriptor
// such as radish-d2/1): stored, normalised, pre-filtered and searched with
// d = d_g / M_g; the local component is refused.
#include <algorithm>
#include <filesystem>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "index/index.h"
#include "index/storage/memory_store.h"
#include "tests/index/test_descriptors.h"

namespace radish::index {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr size_t kSize = 64;
constexpr char kVersion[] = "radish-d2/1";
constexpr char kKey[] = "pairs=2^20,bins=1024,vertices=64,scale=mean,range=4";

// Clustered non-negative features, as real shape histograms are.
std::vector<DescriptorRecord> Records(uint64_t seed, size_t n) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u01(0, 1);
  std::normal_distribution<float> noise(0, 0.05f);
  std::vector<std::vector<float>> centres(8, std::vector<float>(kSize));
  for (auto& c : centres) {
    for (float& v : c) v = u01(rng);
  }
  std::vector<DescriptorRecord> out;
  for (size_t i = 0; i < n; ++i) {
    DescriptorRecord r;
    r.id = testing::IdOf(i);
    r.descriptor = {kVersion, kKey, centres[i % centres.size()], {}};
    for (float& v : r.descriptor.g) v = std::max(0.0f, v + noise(rng));
    out.push_back(std::move(r));
  }
  return out;
}

double MeanL1Of(const std::vector<float>& a, const std::vector<float>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += std::abs(a[i] - b[i]);
  return s / a.size();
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

TEST(OneComponentIndex, NormalisersAndExactSearchEqualBruteForce) {
  auto index = MemoryIndex();
  const std::vector<DescriptorRecord> items = Records(1, 200);
  ASSERT_TRUE(index->Upsert(items).ok());
  double m_g = 0;
  for (size_t i = 0; i < items.size(); ++i) {
    for (size_t j = i + 1; j < items.size(); ++j) {
      m_g =
          std::max(m_g, MeanL1Of(items[i].descriptor.g, items[j].descriptor.g));
    }
  }
  const IndexStats stats = index->Stats();
  ASSERT_TRUE(stats.identity.has_value());
  EXPECT_EQ(stats.identity->l_size, 0u);
  EXPECT_EQ(stats.identity->g_size, kSize);
  EXPECT_NEAR(stats.normalisers.m_g, m_g, 1e-6 * m_g);
  EXPECT_EQ(stats.normalisers.m_l, 0);

  const Descriptor& q = items[7].descriptor;
  for (double w : {0.5, 0.8}) {  // no local share: the weight changes nothing
    SearchOptions so;
    so.k = static_cast<int>(items.size());
    so.exact = true;
    so.weight_local = w;
    absl::StatusOr<std::vector<SearchResult>> got = index->Search(q, so);
    ASSERT_TRUE(got.ok()) << got.status();
    std::vector<std::pair<double, std::string>> want;
    for (const auto& r : items) {
      want.push_back({MeanL1Of(q.g, r.descriptor.g) / m_g, r.id});
    }
    std::sort(want.begin(), want.end());
    ASSERT_EQ(got->size(), want.size());
    EXPECT_EQ((*got)[0].id, items[7].id);
    for (size_t i = 0; i < want.size(); ++i) {
      EXPECT_NEAR((*got)[i].d, want[i].first, 1e-5 * (1 + want[i].first)) << i;
      EXPECT_NEAR((*got)[i].d, (*got)[i].d_g / stats.normalisers.m_g, 1e-12);
      EXPECT_EQ((*got)[i].d_l, 0) << i;
      EXPECT_TRUE(std::isfinite((*got)[i].d)) << i;
    }
    // Ranks agree wherever the reference has no near-tie.
    for (size_t i = 0; i + 1 < want.size(); ++i) {
      if (want[i + 1].first - want[i].first > 1e-5) {
        EXPECT_EQ((*got)[i].id, want[i].second) << "rank " << i;
      }
    }
  }
  // The global component is d_g itself.
  absl::StatusOr<std::vector<SearchResult>> g =
      index->Search(q, {.k = 3, .component = Component::kGlobal});
  ASSERT_TRUE(g.ok()) << g.status();
  EXPECT_EQ((*g)[1].d, (*g)[1].d_g);
}

TEST(OneComponentIndex, TheLocalComponentIsRefused) {
  auto index = MemoryIndex();
  const std::vector<DescriptorRecord> items = Records(2, 20);
  ASSERT_TRUE(index->Upsert(items).ok());
  for (bool by_id : {false, true}) {
    SearchOptions so{.k = 3, .component = Component::kLocal};
    absl::StatusOr<std::vector<SearchResult>> r =
        by_id ? index->SearchById(items[0].id, so)
              : index->Search(items[0].descriptor, so);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(r.status().message(), HasSubstr("no local component"));
    EXPECT_THAT(r.status().message(), HasSubstr(kVersion));
  }
}

TEST(OneComponentIndex, OtherIdentitiesAndAnEmptyGAreRefused) {
  auto index = MemoryIndex();
  ASSERT_TRUE(index->Upsert(Records(3, 10)).ok());
  testing::DescriptorGenerator hybrid(4);
  DescriptorRecord h = hybrid.Record(100);
  absl::Status s = index->Upsert({h});
  EXPECT_EQ(s.code(), absl::StatusCode::kFailedPrecondition) << s;
  DescriptorRecord longer = Records(3, 1)[0];
  longer.id = "longer";
  longer.descriptor.g.push_back(0);
  EXPECT_EQ(index->Upsert({longer}).code(), absl::StatusCode::kInvalidArgument);
  DescriptorRecord empty = longer;
  empty.descriptor.g.clear();
  s = index->Upsert({empty});
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << s;
  EXPECT_THAT(s.message(), HasSubstr("G must be non-empty"));
  // A query with an L where the index has none.
  Descriptor q = Records(3, 1)[0].descriptor;
  q.l = {1, 2};
  EXPECT_FALSE(index->Search(q, {.k = 1}).ok());
}

TEST(OneComponentIndex, ThePrefilterProposesOverG) {
  auto index = MemoryIndex();
  const std::vector<DescriptorRecord> items = Records(5, 1000);
  ASSERT_TRUE(index->Upsert(items).ok());
  ASSERT_EQ(index->Stats().backend.prefilter_items, items.size());
  constexpr int kK = 10;
  double recall = 0;
  const int queries = 50;
  for (int i = 0; i < queries; ++i) {
    const std::string& id = items[i * 17].id;
    auto fast = index->SearchById(id, {.k = kK});
    auto exact = index->SearchById(id, {.k = kK, .exact = true});
    ASSERT_TRUE(fast.ok() && exact.ok()) << fast.status() << exact.status();
    ASSERT_EQ(fast->size(), static_cast<size_t>(kK));
    EXPECT_EQ((*fast)[0].id, id);
    std::set<std::string> want;
    for (const auto& r : *exact) want.insert(r.id);
    for (const auto& r : *fast) {
      recall += want.count(r.id) / double(kK * queries);
      EXPECT_TRUE(std::isfinite(r.d));
    }
  }
  // A broken (NaN-weighted) pre-filter proposes at random: recall ~ k / n.
  EXPECT_GT(recall, 0.9);
}

TEST(OneComponentIndex, ContextualRankingAndReopenWork) {
  const std::string dir =
      (fs::temp_directory_path() / absl::StrCat("radish-one-", ::getpid()))
          .string();
  fs::remove_all(dir);
  const std::vector<DescriptorRecord> items = Records(6, 120);
  std::vector<SearchResult> before;
  Normalisers m_before;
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
    m_before = (*index)->Stats().normalisers;
  }
  auto index = Index::Open(dir, Options());
  ASSERT_TRUE(index.ok()) << index.status();
  EXPECT_EQ((*index)->Stats().count, items.size());
  EXPECT_EQ((*index)->Stats().normalisers.m_g, m_before.m_g);
  auto r = (*index)->SearchById(items[3].id, so);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->size(), before.size());
  for (size_t i = 0; i < before.size(); ++i) {
    EXPECT_EQ((*r)[i].id, before[i].id);
    EXPECT_EQ((*r)[i].d, before[i].d);
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace radish::index
