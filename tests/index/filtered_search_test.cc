// Searches restricted to a set of ids (SearchOptions::only_ids): every
// result is in the set, and the ranking is the exact ranking among the
// set's items, through the pre-filter too (a 1 % set is scanned whole; a
// 50 % set is proposed for with twice the candidates), for plain, per-query
// and contextual ranking.
#include <algorithm>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "absl/container/flat_hash_set.h"
#include "gtest/gtest.h"
#include "index/index.h"
#include "index/index_testing.h"
#include "index/storage/memory_store.h"
#include "tests/index/test_descriptors.h"

namespace radish::index {
namespace {

using testing::DescriptorGenerator;

constexpr size_t kItems = 3000;

class FilteredSearchTest : public ::testing::Test {
 protected:
  void SetUp() override {
    IndexOptions o;
    o.backend.background_rebuild = false;
    o.backend.prefilter_min_items = 500;
    auto index = Index::Create(NewMemoryStore(), o);
    ASSERT_TRUE(index.ok()) << index.status();
    index_ = *std::move(index);
    DescriptorGenerator gen(5, 40, 0.05f);
    for (size_t b = 0; b < kItems; b += 500) {
      ASSERT_TRUE(index_->Upsert(gen.Records(b, 500)).ok());
    }
    IndexTesting::WaitForPrefilter(*index_);
    for (int i = 0; i < 20; ++i) queries_.push_back(gen.Next());
  }

  // A random `fraction` of the stored ids, and one id that is not stored.
  std::shared_ptr<const absl::flat_hash_set<std::string>> Subset(
      double fraction, uint32_t seed) const {
    std::mt19937 rng(seed);
    std::bernoulli_distribution in(fraction);
    auto set = std::make_shared<absl::flat_hash_set<std::string>>();
    for (size_t i = 0; i < kItems; ++i) {
      if (in(rng)) set->insert(testing::IdOf(i));
    }
    set->insert("not-stored");
    return set;
  }

  // The exact ranking of every item, cut to the set's first k.
  std::vector<SearchResult> Reference(
      const Descriptor& q, SearchOptions o,
      const absl::flat_hash_set<std::string>& set) const {
    const int k = o.k;
    o.k = static_cast<int>(kItems);
    o.exact = true;
    o.only_ids = nullptr;
    std::vector<SearchResult> all = *index_->Search(q, o);
    std::vector<SearchResult> kept;
    for (const SearchResult& r : all) {
      if (set.contains(r.id) && kept.size() < static_cast<size_t>(k)) {
        kept.push_back(r);
      }
    }
    return kept;
  }

  std::unique_ptr<Index> index_;
  std::vector<Descriptor> queries_;
};

void ExpectSame(const std::vector<SearchResult>& got,
                const std::vector<SearchResult>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].id, want[i].id) << "rank " << i;
    EXPECT_EQ(got[i].d, want[i].d) << "rank " << i;
  }
}

TEST_F(FilteredSearchTest, ExactAndSmallSetsRankExactlyAmongTheSet) {
  const auto one_percent = Subset(0.01, 1);
  for (const bool exact : {true, false}) {
    for (const Descriptor& q : queries_) {
      SearchOptions o{.k = 10, .exact = exact};
      o.only_ids = one_percent;
      auto got = index_->Search(q, o);
      ASSERT_TRUE(got.ok()) << got.status();
      ExpectSame(*got, Reference(q, o, *one_percent));
    }
  }
}

// The filtered exact scan goes over the set's rows (a small set) or over
// every row testing the filter late (most of the set): both rank as the
// unfiltered scan cut to the set, for every component and by id.
TEST_F(FilteredSearchTest, ExactScansOfEverySetSizeRankExactlyAmongTheSet) {
  for (const double fraction : {0.01, 0.3, 0.5, 0.9, 1.0}) {
    const auto set = Subset(fraction, 7);
    for (const Component c :
         {Component::kHybrid, Component::kGlobal, Component::kLocal}) {
      for (size_t i = 0; i < 5; ++i) {
        SearchOptions o{.k = 25, .component = c, .exact = true};
        o.only_ids = set;
        auto got = index_->Search(queries_[i], o);
        ASSERT_TRUE(got.ok()) << got.status();
        ExpectSame(*got, Reference(queries_[i], o, *set));
      }
    }
    SearchOptions o{.k = 25, .exact = true};
    o.only_ids = set;
    const std::string id = testing::IdOf(17);
    auto by_id = index_->SearchById(id, o);
    ASSERT_TRUE(by_id.ok()) << by_id.status();
    SearchOptions all = o;
    all.k = static_cast<int>(kItems);
    all.only_ids = nullptr;
    absl::StatusOr<std::vector<SearchResult>> every =
        index_->SearchById(id, all);
    ASSERT_TRUE(every.ok()) << every.status();
    std::vector<SearchResult> want;
    for (const SearchResult& r : *every) {
      if (set->contains(r.id) && want.size() < 25) want.push_back(r);
    }
    ExpectSame(*by_id, want);
  }
}

TEST_F(FilteredSearchTest, AHalfSetThroughThePrefilterKeepsRecall) {
  const auto half = Subset(0.5, 2);
  size_t found = 0, wanted = 0;
  for (const Descriptor& q : queries_) {
    SearchOptions o{.k = 10};
    o.only_ids = half;
    auto got = index_->Search(q, o);
    ASSERT_TRUE(got.ok()) << got.status();
    ASSERT_EQ(got->size(), 10u);
    const std::vector<SearchResult> want = Reference(q, o, *half);
    absl::flat_hash_set<std::string> want_ids;
    for (const SearchResult& r : want) want_ids.insert(r.id);
    for (const SearchResult& r : *got) {
      EXPECT_TRUE(half->contains(r.id)) << r.id;
      found += want_ids.contains(r.id);
    }
    wanted += want.size();
  }
  // The unfiltered pre-filter's floor on such data is 0.95 (prefilter
  // recall test); a filter must not lose much more.
  EXPECT_GE(static_cast<double>(found) / wanted, 0.9);
}

TEST_F(FilteredSearchTest, PerQueryAndContextualRankingRespectTheSet) {
  const auto set = Subset(0.2, 3);
  for (const Descriptor& q : queries_) {
    SearchOptions per_query{.k = 10, .normalisation = Normalisation::kPerQuery};
    per_query.only_ids = set;
    auto got = index_->Search(q, per_query);
    ASSERT_TRUE(got.ok()) << got.status();
    ExpectSame(*got, Reference(q, per_query, *set));

    SearchOptions contextual{.k = 10, .exact = true, .context_k = 5};
    contextual.only_ids = set;
    got = index_->Search(q, contextual);
    ASSERT_TRUE(got.ok()) << got.status();
    ExpectSame(*got, Reference(q, contextual, *set));
  }
}

TEST_F(FilteredSearchTest, AnEmptyOrUnknownSetFindsNothingAndByIdWorks) {
  SearchOptions o{.k = 5};
  o.only_ids = std::make_shared<absl::flat_hash_set<std::string>>(
      absl::flat_hash_set<std::string>{"not-stored"});
  auto got = index_->Search(queries_[0], o);
  ASSERT_TRUE(got.ok());
  EXPECT_TRUE(got->empty());
  // By id, the query item itself is a result only if the set holds it.
  o.only_ids = Subset(0.01, 4);
  auto by_id = index_->SearchById(testing::IdOf(7), o);
  ASSERT_TRUE(by_id.ok()) << by_id.status();
  for (const SearchResult& r : *by_id) EXPECT_TRUE(o.only_ids->contains(r.id));
}

}  // namespace
}  // namespace radish::index
